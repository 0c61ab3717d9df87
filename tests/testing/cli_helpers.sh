# Sourced by the CLI test scripts: fail and json_check.
# fail MESSAGE: report and stop the test.
fail() { echo "cli_test: $*" >&2; exit 1; }

# json_check FILE PYTHON_EXPRESSION: the expression, over the parsed JSON `r`, must be true.
json_check() {
  python3 - "$1" "$2" <<'PY' || fail "$(basename "$1"): $2"
import json, sys
r = json.load(open(sys.argv[1]))
ok = eval(sys.argv[2])
print(sys.argv[2], "->", ok)
sys.exit(0 if ok else 1)
PY
}
