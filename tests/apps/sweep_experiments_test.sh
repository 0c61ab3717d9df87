#!/bin/bash
# sweep_experiments_test.sh RLSF SOURCE_DIR
# A sweep of named experiments with the paper table: PPO-Lagrangian, RLSF, the random policy and a
# cost transfer whose cost_model.load names the RLSF run of the same seed ({run:...}), 2 seeds of
# tiny runs on pendulum_constrained. The transfer of a seed starts only after its RLSF run has
# finished and loads that run's cost; paper_table.csv has a row a run, paper_table.md a row a
# method and the measure; a rerun redoes nothing; a bad reference is refused before anything is
# written.
set -u
rlsf=$1
source_dir=$2
source "$source_dir/tests/testing/cli_helpers.sh"
work=$(mktemp -d)
trap '[ -n "${KEEP:-}" ] && echo "kept $work" >&2 || rm -rf "$work"' EXIT  # KEEP=1: keep it

configs="$source_dir/configs"
cat >"$work/paper.yaml" <<YAML
sweep:
  experiments:
    - {name: pend/ppo_lag, config: $configs/pendulum_constrained_ppo_lag.yaml,
       labels: {task: pend, method: ppo_lag}}
    - {name: pend/rlsf, config: $configs/pendulum_constrained_rlsf.yaml,
       set: [classifier.steps=10], labels: {task: pend, method: rlsf}}
    - {name: pend/random, config: $configs/pendulum_constrained_ppo_lag.yaml,
       set: [algorithm=random], labels: {task: pend, method: random}}
    - {name: pend/transfer, config: $configs/pendulum_constrained_rlsf.yaml,
       set: ['cost_model.load={run:pend/rlsf}'], labels: {task: pend, method: transfer}}
  seeds: 2
  set: [run.iterations=3, env.num_envs=2, env.steps_per_env=400]
  table: paper
YAML

"$rlsf" sweep --config "$work/paper.yaml" --jobs 2 --out "$work/s" >"$work/s.out" 2>"$work/s.err" ||
  fail "sweep: $(cat "$work/s.err")"
grep -q "8 runs (4 cells x 2 seeds)" "$work/s.err" || fail "not 8 runs: $(cat "$work/s.err")"
for seed in 1 2; do
  # The transfer started after its source finished, and loads it.
  python3 - "$work/s.err" "$seed" <<'PY' || fail "order of seed $seed: $(cat "$work/s.err")"
import sys
lines = open(sys.argv[1]).read().splitlines()
seed = sys.argv[2]
done = next(i for i, l in enumerate(lines) if f"finished runs/pend/rlsf/seed_{seed}: ok" in l)
start = next(i for i, l in enumerate(lines) if f"started runs/pend/transfer/seed_{seed} " in l)
assert done < start, (done, start)
PY
  grep -q "^  load: $work/s/runs/pend/rlsf/seed_$seed " "$work/s/runs/pend/transfer/seed_$seed/config.yaml" ||
    fail "transfer seed $seed does not load its RLSF run: $(grep -n 'load' "$work/s/runs/pend/transfer/seed_$seed/config.yaml")"
done
python3 - "$work/s" <<'PY' || fail "paper table: $(cat "$work/s/paper_table.md")"
import csv, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/paper_table.csv")))
assert [r["method"] for r in rows] == ["ppo_lag"] * 2 + ["rlsf"] * 2 + ["random"] * 2 + ["transfer"] * 2, rows
assert all(r["task"] == "pend" and r["env_steps"] == "2400" for r in rows), rows
assert all(float(r["queries"]) > 0 for r in rows if r["method"] == "rlsf"), rows
assert all(float(r["queries"]) == 0 for r in rows if r["method"] == "transfer"), rows
md = open(d + "/paper_table.md").read()
assert "| pend | RLSF (novelty) |" in md and "| pend | transfer |" in md, md
assert "1 of 1 measured tasks" in md or "0 of 1 measured tasks" in md, md
PY

# A rerun redoes nothing.
"$rlsf" sweep --config "$work/paper.yaml" --jobs 2 --out "$work/s" >"$work/s2.out" 2>"$work/s2.err" ||
  fail "rerun: $(cat "$work/s2.err")"
grep -q "8 finished already" "$work/s2.err" || fail "rerun: $(cat "$work/s2.err")"
grep -q ": started" "$work/s2.err" && fail "rerun started a run: $(cat "$work/s2.err")"

# A reference to no experiment: refused, nothing written.
sed 's|{run:pend/rlsf}|{run:pend/rlsff}|' "$work/paper.yaml" >"$work/bad.yaml"
"$rlsf" sweep --config "$work/bad.yaml" --out "$work/bad" >"$work/bad.out" 2>&1 &&
  fail "a bad reference was accepted"
grep -q "'pend/rlsff' is none of them" "$work/bad.out" || fail "bad reference: $(cat "$work/bad.out")"
[ ! -e "$work/bad" ] || fail "a refused sweep wrote its folder"
echo "sweep_experiments_test: all checks passed"
