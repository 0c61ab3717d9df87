#!/bin/bash
# train_cli_test.sh RLSF SOURCE_DIR
# rlsf train / rlsf eval end to end: a run's files, refusals with their messages, Ctrl-C (SIGINT)
# writes a checkpoint and exits 130, --resume continues bit for bit (every metrics column but
# wall_seconds equals the uninterrupted run's), eval reads the saved policy.
set -u
rlsf=$1
source_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
failures=0
fail() {
  echo "FAIL: $*" >&2
  failures=$((failures + 1))
}

lag="$source_dir/configs/pendulum_constrained_ppo_lag.yaml"
small=(--set env.num_envs=2 --set env.steps_per_env=256 --set "policy.hidden_sizes=[16, 16]"
       --set "critic.hidden_sizes=[16, 16]" --set run.checkpoint_every_iterations=4)

# A short run: every file of the run folder.
"$rlsf" train --config "$lag" "${small[@]}" --set run.iterations=3 --out "$work/a" \
  >"$work/a.out" 2>"$work/a.err" || fail "a short run failed: $(cat "$work/a.err")"
for f in config.yaml metrics.csv summary.json checkpoints/iteration_00000003.ckpt; do
  [ -e "$work/a/$f" ] || fail "missing $f"
done
grep -q "^iter 3/3 " "$work/a.err" || fail "no plain progress lines on a non-terminal"
python3 - "$work/a" <<'EOF' || fail "run files"
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/metrics.csv")))
assert len(rows) == 3, rows
for column in ["iteration", "env_steps", "episode_return", "episode_cost", "violation_rate",
               "lambda", "wall_seconds"]:
    assert column in rows[0], column
assert list(rows[0])[-1] == "wall_seconds"
s = json.load(open(d + "/summary.json"))
for key in ["episode_return", "episode_cost", "violation_rate", "cost_limit", "env_steps",
            "wall_seconds"]:
    assert key in s, key
assert s["env_steps"] == 3 * 2 * 256 and s["cost_limit"] == 5 and s["finished"] is True
assert s["episode_return"] == float(rows[-1]["episode_return"])
EOF

# An existing --out without --resume is refused, and nothing is overwritten.
before=$(md5sum "$work/a/metrics.csv")
"$rlsf" train --config "$lag" "${small[@]}" --out "$work/a" >"$work/b.out" 2>&1
status=$?
[ $status -eq 2 ] || fail "existing --out: exit status $status, expected 2"
grep -q -- "--out: got '$work/a'.*--resume" "$work/b.out" || fail "existing --out: $(cat "$work/b.out")"
[ "$(md5sum "$work/a/metrics.csv")" = "$before" ] || fail "existing --out: metrics.csv changed"

# Bad keys and values: named, with what was expected; no folder is created.
"$rlsf" train --config "$lag" --set update.clip_ration=0.1 --out "$work/c" >"$work/c.out" 2>&1
grep -q "unknown key 'update.clip_ration' (did you mean 'update.clip_ratio'?)" "$work/c.out" ||
  fail "unknown key: $(cat "$work/c.out")"
"$rlsf" train --config "$lag" --set advantages.gamma=2 --out "$work/c" >"$work/c.out" 2>&1
grep -q "advantages.gamma: got '2', expected a number in \[0, 1\]" "$work/c.out" ||
  fail "out of range: $(cat "$work/c.out")"
[ ! -e "$work/c" ] || fail "a refused config left a folder behind"

# --list-keys and --dry-run.
"$rlsf" train --config "$lag" --list-keys | grep -q "^multiplier.cap = 20.0" || fail "--list-keys"
"$rlsf" train --config "$lag" --dry-run | grep -q "cost_limit: 5.0" || fail "--dry-run"

# Ctrl-C: a checkpoint, a summary marked unfinished, exit status 130.
"$rlsf" train --config "$lag" "${small[@]}" --set run.iterations=100000 --out "$work/d" \
  >"$work/d.out" 2>"$work/d.err" &
pid=$!
for _ in $(seq 1 300); do
  rows=$( (wc -l <"$work/d/metrics.csv") 2>/dev/null || echo 0)
  [ "$rows" -ge 6 ] && break
  sleep 0.1
done
kill -INT $pid
wait $pid
status=$?
[ $status -eq 130 ] || fail "SIGINT: exit status $status, expected 130 ($(cat "$work/d.err"))"
grep -q "interrupted after iteration" "$work/d.out" || fail "SIGINT: $(cat "$work/d.out")"
done_iterations=$(($(wc -l <"$work/d/metrics.csv") - 1))
[ -e "$work/d/checkpoints/$(printf 'iteration_%08d.ckpt' $done_iterations)" ] ||
  fail "SIGINT: no checkpoint at iteration $done_iterations: $(ls "$work/d/checkpoints")"
grep -q '"finished": false' "$work/d/summary.json" || fail "SIGINT: summary not marked unfinished"

# --resume to a few iterations more equals the uninterrupted run of that length.
total=$((done_iterations + 3))
"$rlsf" train --out "$work/d" --resume --set run.iterations=$total >"$work/e.out" 2>&1 ||
  fail "resume: $(cat "$work/e.out")"
"$rlsf" train --config "$lag" "${small[@]}" --set run.iterations=$total --out "$work/f" \
  >/dev/null 2>&1 || fail "uninterrupted run"
python3 - "$work/d/metrics.csv" "$work/f/metrics.csv" $total <<'EOF' || fail "resume is not bit-exact"
import csv, sys
a = list(csv.reader(open(sys.argv[1])))
b = list(csv.reader(open(sys.argv[2])))
assert len(a) == len(b) == int(sys.argv[3]) + 1, (len(a), len(b))
wall = a[0].index("wall_seconds")
strip = lambda rows: [r[:wall] + r[wall + 1:] for r in rows]
assert strip(a) == strip(b), "metrics differ"
EOF
# --resume refuses other values of the run's keys.
"$rlsf" train --out "$work/d" --resume --set seed=5 >"$work/g.out" 2>&1 &&
  fail "resume accepted --set seed"
grep -q "only a key a resumed run may change" "$work/g.out" || fail "resume --set: $(cat "$work/g.out")"
sed 's/^seed: 1$/seed: 9/' "$lag" >"$work/seed9.yaml"
"$rlsf" train --config "$work/seed9.yaml" "${small[@]}" --out "$work/d" --resume >"$work/g.out" 2>&1 &&
  fail "resume accepted another --config"
grep -q "other values of seed" "$work/g.out" || fail "resume --config: $(cat "$work/g.out")"
# The same --config as the run's is accepted.
"$rlsf" train --config "$lag" "${small[@]}" --out "$work/d" --resume >"$work/g.out" 2>&1 ||
  fail "resume with the run's own --config: $(cat "$work/g.out")"

# eval: the saved policy on the true cost.
"$rlsf" eval --run "$work/f" --episodes 6 --json >"$work/h.json" || fail "eval"
python3 - "$work/h.json" <<'EOF' || fail "eval JSON"
import json, sys
r = json.load(open(sys.argv[1]))
assert r["episodes"] == 6 and len(r["returns"]) == 6 and len(r["costs"]) == 6
assert r["cost_limit"] == 5 and r["policy"] == "deterministic"
assert 0 <= r["within_limit_fraction"] <= 1 and r["episode_length"] == 200
EOF
"$rlsf" eval --run "$work/f" --episodes 2 | grep -q "episode cost" || fail "eval text"
"$rlsf" eval --run "$work/nothing" --episodes 2 >"$work/i.out" 2>&1 && fail "eval of no run"
grep -q -- "--run" "$work/i.out" || fail "eval of no run: $(cat "$work/i.out")"

if [ $failures -ne 0 ]; then
  echo "$failures check(s) failed" >&2
  exit 1
fi
echo "train_cli_test: all checks passed"
