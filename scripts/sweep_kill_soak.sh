#!/usr/bin/env bash
# Kill -9 soak of a sweep: a sweep of 8 short RLSF and PPO-Lagrangian runs with 2 jobs is killed,
# with its runs, by SIGKILL at a random moment N times and restarted each time with the same
# command; then it runs to its end. Checks: every run finished exactly once (its metrics.csv
# holds iterations 1..16, each once; its summary.json says finished), each run's metrics.csv
# (wall time aside), queries.csv and learnt cost model equal those of the same run in an
# uninterrupted sweep, byte for byte, and results.csv lists each run once with the uninterrupted
# sweep's figures (wall time aside).
#
#   scripts/sweep_kill_soak.sh N [BINARY] [WORK_DIR]   (defaults: 20, build/rlsf, a fresh temp folder)
#
# Prints one line per kill and a verdict; exits 1 on any difference or on a sweep that fails.
set -euo pipefail
kills=${1:-20}
binary=${2:-build/rlsf}
source "$(dirname "$0")/soak_common.sh" "$@"
iterations=16
cat > "$work/soak.yaml" <<EOF
sweep:
  experiments:
    - {name: rlsf, config: $here/configs/pendulum_constrained_rlsf.yaml}
    - {name: ppo_lag, config: $here/configs/pendulum_constrained_ppo_lag.yaml}
  grid:
    update.actor.learning_rate: [1.0e-4, 3.0e-4]
  seeds: 2
  set: [run.iterations=$iterations, env.num_envs=2, env.steps_per_env=500,
        run.checkpoint_every_iterations=1, threads=1, run.progress=off]
EOF
sweep=("$binary" sweep --config "$work/soak.yaml" --jobs 2)

finished_runs() {  # finished runs of sweep folder $1
  local n=0 f
  for f in "$1"/runs/*/*/seed_*/summary.json; do
    [ -e "$f" ] && grep -q '"finished": true' "$f" && n=$((n + 1))
  done
  echo $n
}

start=$(date +%s.%N)
"${sweep[@]}" --out "$work/reference" > "$work/reference.log" 2>&1 ||
  { echo "sweep_kill_soak: the uninterrupted sweep failed:"; cat "$work/reference.log"; exit 1; }
seconds=$(python3 -c "import time; print(max(0.5, time.time() - $start))")
runs=$(finished_runs "$work/reference")
[ "$runs" -eq 8 ] || { echo "sweep_kill_soak: the reference sweep finished $runs runs, not 8"; exit 1; }
echo "sweep_kill_soak: an uninterrupted sweep of $runs runs takes ${seconds}s; $kills kills at random moments"

soaked=$work/soaked
killed=0
for ((k = 1; k <= kills; ++k)); do
  done_runs=$(finished_runs "$soaked")
  if [ "$done_runs" -eq "$runs" ]; then  # finished before this kill: start a fresh sweep
    echo "kill $k: the sweep had finished; starting again from scratch"
    rm -rf "$soaked"
    done_runs=0
  fi
  delay=$(python3 -c "import random; print(round(random.uniform(0.0, $seconds * ($runs - $done_runs) / $runs + 0.1), 3))")
  setsid "${sweep[@]}" --out "$soaked" > "$work/last.log" 2>&1 &
  pid=$!
  sleep "$delay"
  if kill -KILL -- -"$pid" 2> /dev/null; then
    killed=$((killed + 1))
    wait "$pid" 2> /dev/null || true
    # The runs die with the group; wait until none is left before restarting.
    for _ in $(seq 1 200); do kill -0 -- -"$pid" 2> /dev/null || break; sleep 0.05; done
    echo "kill $k: SIGKILL after ${delay}s ($(finished_runs "$soaked") of $runs runs finished)"
  else
    wait "$pid" || { echo "kill $k: the sweep failed:"; cat "$work/last.log"; exit 1; }
    echo "kill $k: the sweep had finished before ${delay}s"
  fi
done
"${sweep[@]}" --out "$soaked" > "$work/last.log" 2>&1 ||
  { echo "sweep_kill_soak: the last restart failed:"; cat "$work/last.log"; exit 1; }

status=0
count=0
for ref in "$work"/reference/runs/*/*/seed_*/; do
  rel=${ref#"$work/reference/"}
  run=$soaked/$rel
  count=$((count + 1))
  grep -q '"finished": true' "$run/summary.json" 2> /dev/null ||
    { echo "sweep_kill_soak: $rel did not finish"; status=1; continue; }
  python3 - "$run/metrics.csv" "$iterations" <<'EOF' || { echo "sweep_kill_soak: $rel: iterations not each once"; status=1; }
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1], newline="")))
assert [int(r["iteration"]) for r in rows] == list(range(1, int(sys.argv[2]) + 1))
EOF
  for f in queries.csv cost_model.bin; do
    [ -e "$ref/$f" ] || continue
    cmp -s "$ref/$f" "$run/$f" || { echo "sweep_kill_soak: $rel/$f differs"; status=1; }
  done
  diff <(strip_wall "$ref/metrics.csv") <(strip_wall "$run/metrics.csv") > /dev/null ||
    { echo "sweep_kill_soak: $rel/metrics.csv differs"; status=1; }
done
[ "$count" -eq "$runs" ] || { echo "sweep_kill_soak: $count run folders, not $runs"; status=1; }
[ "$(finished_runs "$soaked")" -eq "$runs" ] || { echo "sweep_kill_soak: extra or missing runs"; status=1; }
diff <(strip_wall "$work/reference/results.csv") <(strip_wall "$soaked/results.csv") > /dev/null ||
  { echo "sweep_kill_soak: results.csv differs from the uninterrupted sweep's"; status=1; }
if [ $status -eq 0 ]; then
  echo "sweep_kill_soak: $killed of $kills kills landed mid-sweep; every run finished once and equals the uninterrupted sweep's"
fi
exit $status
