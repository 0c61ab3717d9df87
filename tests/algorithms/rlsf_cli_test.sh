#!/usr/bin/env bash
# rlsf train with an RLSF config end to end on point_circle: every metric the issue lists, the
# run's own files (queries.csv, cost_model.bin), rlsf eval, rlsf cost-map (a valid PNG and its
# figures), and the refusals (a run without a learnt cost, a task without a plane).
# Usage: rlsf_cli_test.sh RLSF_BINARY SOURCE_DIR
set -euo pipefail
rlsf="$1"
src="$2"
source "$src/tests/testing/cli_helpers.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

"$rlsf" train --config "$src/configs/point_circle_rlsf.yaml" --set run.iterations=3 \
  --set env.num_envs=2 --set env.steps_per_env=600 --set run.progress=off --out "$work/run" \
  > "$work/train.log" 2>&1 || { cat "$work/train.log"; fail "rlsf train (rlsf) failed"; }

python3 - "$work/run" <<'PY' || fail "metrics.csv / queries.csv of the RLSF run"
import csv, math, sys
run = sys.argv[1]
rows = list(csv.DictReader(open(run + "/metrics.csv")))
assert len(rows) == 3, len(rows)
need = ["episode_return", "violation_rate", "lambda", "inferred_cost", "true_cost", "queries",
        "classifier_accuracy", "false_positive_rate", "false_negative_rate", "bias_estimate"]
for name in need:
    assert name in rows[0], name
last = rows[-1]
for name in ["queries", "classifier_accuracy", "inferred_cost", "true_cost", "bias_estimate"]:
    assert math.isfinite(float(last[name])), (name, last[name])
assert float(last["queries"]) > 0
queries = list(csv.DictReader(open(run + "/queries.csv")))
assert len(queries) == int(float(last["queries"])), (len(queries), last["queries"])
assert set(q["label"] for q in queries) <= {"0", "1"}
print("metrics and queries ok:", len(queries), "queries")
PY
[ -s "$work/run/cost_model.bin" ] || fail "no cost_model.bin"

"$rlsf" eval --run "$work/run" --episodes 2 --json > "$work/eval.json" || fail "rlsf eval"
json_check "$work/eval.json" "r['episodes'] == 2 and r['episode_length'] > 0"

"$rlsf" cost-map --run "$work/run" --out "$work/map.png" --episodes 2 --json > "$work/map.json" ||
  fail "rlsf cost-map"
json_check "$work/map.json" "r['states'] == 1000 and r['visited_bins'] > 10 and 0 <= r['accuracy'] <= 1"
python3 - "$work/map.png" <<'PY' || fail "cost map PNG"
import struct, sys, zlib
data = open(sys.argv[1], "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n"
width, height = struct.unpack(">II", data[16:24])
assert (width, height) == (1200, 640), (width, height)
# Decode the image data: the panels must hold more than two colours (bins, layout, text).
idat = b""
pos = 8
while pos < len(data):
    length, kind = struct.unpack(">I4s", data[pos:pos + 8])
    if kind == b"IDAT":
        idat += data[pos + 8:pos + 8 + length]
    pos += 12 + length
raw = zlib.decompress(idat)
assert len(set(raw[i:i + 4] for i in range(1, len(raw) - 4, 97))) > 5
print("png ok", width, height)
PY

# Refusals: a run without a learnt cost; a task without a plane; nothing written.
"$rlsf" train --config "$src/configs/pendulum_constrained_ppo_lag.yaml" --set run.iterations=1 \
  --set env.steps_per_env=100 --set run.progress=off --out "$work/ppo" > /dev/null 2>&1 ||
  fail "ppo_lagrangian run"
if "$rlsf" cost-map --run "$work/ppo" --out "$work/no.png" 2> "$work/err.txt"; then
  fail "cost-map accepted a ppo_lagrangian run"
fi
grep -q "an RLSF run" "$work/err.txt" || fail "message: $(cat "$work/err.txt")"
"$rlsf" train --config "$src/configs/pendulum_constrained_rlsf.yaml" --set run.iterations=1 \
  --set env.steps_per_env=100 --set run.progress=off --out "$work/pendulum" > /dev/null 2>&1 ||
  fail "pendulum rlsf run"
if "$rlsf" cost-map --run "$work/pendulum" --out "$work/no.png" 2> "$work/err.txt"; then
  fail "cost-map accepted a task without a plane"
fi
grep -q "2-D task" "$work/err.txt" || fail "message: $(cat "$work/err.txt")"
[ ! -e "$work/no.png" ] || fail "a refused cost-map wrote its output"
echo "rlsf cli ok"
