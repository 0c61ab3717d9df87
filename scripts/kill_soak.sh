#!/usr/bin/env bash
# Kill -9 soak: a short RLSF training is killed with SIGKILL at a random moment N times, resumed
# each time (`rlsf train --resume`), then run to its end; its metrics.csv (wall time aside),
# queries.csv and learnt cost model must equal an uninterrupted run's, byte for byte.
#
#   scripts/kill_soak.sh N [BINARY] [WORK_DIR]      (defaults: 50, build/rlsf, a fresh temp folder)
#
# The training: pendulum_constrained's RLSF config, 16 iterations of 2 x 500 steps, a checkpoint
# every iteration, one thread. Prints one line per kill and a verdict; exits 1 on any difference or
# on a run that cannot be resumed.
set -euo pipefail
kills=${1:-50}
binary=${2:-build/rlsf}
source "$(dirname "$0")/soak_common.sh" "$@"
config=$here/configs/pendulum_constrained_rlsf.yaml
sets=(--set run.iterations=16 --set env.num_envs=2 --set env.steps_per_env=500
      --set run.checkpoint_every_iterations=1 --set threads=1 --set run.progress=off)

"$binary" train --config "$config" "${sets[@]}" --out "$work/reference" > /dev/null
start=$(date +%s.%N)
"$binary" train --config "$config" "${sets[@]}" --out "$work/timing" > /dev/null
seconds=$(python3 -c "import time; print(max(0.2, time.time() - $start))")
echo "kill_soak: an uninterrupted run takes ${seconds}s; $kills kills at random moments"

rows_on_disk() {  # metrics rows of the soaked run so far
  if [ -f "$run/metrics.csv" ]; then echo $(($(wc -l < "$run/metrics.csv") - 1)); else echo 0; fi
}

run=$work/soaked
killed=0
for ((k = 1; k <= kills; ++k)); do
  # A moment within what is left of the run (its share of the 16 iterations not yet on disk).
  done_rows=$(rows_on_disk)
  delay=$(python3 -c "import random; print(round(random.uniform(0.0, $seconds * (16 - $done_rows) / 16 + 0.1), 3))")
  if [ -e "$run/config.yaml" ]; then
    "$binary" train --out "$run" --resume > "$work/last.log" 2>&1 &
  else
    rm -rf "$run"
    "$binary" train --config "$config" "${sets[@]}" --out "$run" > "$work/last.log" 2>&1 &
  fi
  pid=$!
  sleep "$delay"
  if kill -9 "$pid" 2> /dev/null; then
    killed=$((killed + 1))
    wait "$pid" 2> /dev/null || true
    echo "kill $k: SIGKILL after ${delay}s ($(rows_on_disk) metrics rows on disk)"
  else
    wait "$pid" || { echo "kill $k: the resumed run failed:"; cat "$work/last.log"; exit 1; }
    echo "kill $k: the run had finished before ${delay}s; starting again from scratch"
    rm -rf "$run"
  fi
done
if [ -e "$run/config.yaml" ]; then
  "$binary" train --out "$run" --resume > "$work/last.log" 2>&1 ||
    { echo "kill_soak: the last resume failed:"; cat "$work/last.log"; exit 1; }
else
  "$binary" train --config "$config" "${sets[@]}" --out "$run" > /dev/null
fi

status=0
for f in queries.csv cost_model.bin; do
  cmp -s "$work/reference/$f" "$run/$f" || { echo "kill_soak: $f differs"; status=1; }
done
diff <(strip_wall "$work/reference/metrics.csv") <(strip_wall "$run/metrics.csv") > /dev/null ||
  { echo "kill_soak: metrics.csv differs"; status=1; }
if [ $status -eq 0 ]; then
  echo "kill_soak: $killed of $kills kills landed mid-run; the final run equals the uninterrupted one"
fi
exit $status
