#!/usr/bin/env bash
# `rlsf theory` end to end: every check at its defaults (the seven that must hold pass, the noise
# check reports and does not count), one check by name, JSON and Markdown reports written
# atomically, and bad input (an unknown check is an error naming the flag; nothing is written).
# Usage: cli_test.sh RLSF_BINARY
set -euo pipefail
rlsf=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
source "$(dirname "${BASH_SOURCE[0]}")/../testing/cli_helpers.sh"

# All eight checks at their defaults; exit 0 although the noise check reports 'broken'.
start=$(date +%s)
"$rlsf" theory --json --out "$work/report.md" > "$work/all.json" || fail "rlsf theory exited $?"
echo "rlsf theory --json: $(( $(date +%s) - start )) s"
json_check "$work/all.json" "len(r) == 8"
json_check "$work/all.json" "[c['name'] for c in r] == ['surrogate_bound', 'optimal_classifier', 'overestimation', 'feasibility', 'gradient_degeneracy', 'threshold_bonus', 'adaptive_bonus', 'noise_and_soft_labels']"
json_check "$work/all.json" "all(c['passed'] for c in r if c['must_hold'])"
json_check "$work/all.json" "[c['name'] for c in r if not c['must_hold']] == ['noise_and_soft_labels'] and not r[-1]['passed']"
json_check "$work/all.json" "all(set(c) >= {'name', 'passed', 'measured', 'bound', 'tolerance', 'details', 'parts', 'tables', 'values'} for c in r)"
json_check "$work/all.json" "all(isinstance(c['measured'], float) and isinstance(c['bound'], float) and c['details'] for c in r)"
grep -q '^| surrogate_bound | yes | pass |' "$work/report.md" || fail "markdown summary row"
grep -q '^## noise_and_soft_labels' "$work/report.md" || fail "markdown section"

# One check by name, the text table, the same numbers for the same seed.
"$rlsf" theory --check surrogate_bound --seed 3 > "$work/one.txt"
grep -Eq '^surrogate_bound +yes +pass ' "$work/one.txt" || fail "text table: $(cat "$work/one.txt")"
grep -q '1 of 1 must-hold checks passed' "$work/one.txt" || fail "footer"
"$rlsf" theory --check surrogate_bound --seed 3 --json --out "$work/a.json" > /dev/null
"$rlsf" theory --check surrogate_bound --seed 3 --json --out "$work/b.json" > /dev/null
cmp -s <(python3 -c "import json,sys; r=json.load(open(sys.argv[1])); [c.pop('wall_seconds') for c in r]; print(r)" "$work/a.json") \
       <(python3 -c "import json,sys; r=json.load(open(sys.argv[1])); [c.pop('wall_seconds') for c in r]; print(r)" "$work/b.json") ||
  fail "same seed, different reports"

# The noise check alone: a measurement, exit status 0.
"$rlsf" theory --check noise_and_soft_labels > "$work/noise.txt" || fail "noise check changed the exit status"
grep -q 'broken' "$work/noise.txt" || fail "noise check verdict"

# Bad input: exit 2, the flag and the nearest name in the message, no file written.
set +e
"$rlsf" theory --check surogate_bound --out "$work/none.md" > "$work/out.txt" 2> "$work/err.txt"
status=$?
set -e
[ "$status" -eq 2 ] || fail "unknown check: exit $status"
grep -q -- "--check" "$work/err.txt" || fail "message names the flag: $(cat "$work/err.txt")"
grep -q "surrogate_bound?" "$work/err.txt" || fail "message suggests the name: $(cat "$work/err.txt")"
[ ! -e "$work/none.md" ] || fail "a report was written on bad input"
echo "cli_test: ok"
