#!/usr/bin/env bash
# The README's results table: on each task, 3 seeds of PPO, PPO-Lagrangian (true cost), RLSF
# (novelty), RLSF (random selection given the same queries), RLSF with k = 1, and cost transfer
# (a cost learnt by RLSF trains a fresh PPO-Lagrangian agent, frozen: Point -> Car on Circle, the
# same body elsewhere). Every run is a run folder under OUT; the table is OUT/results.md.
# Usage: bench/algorithms/rlsf_results.sh BUILD_DIR OUT [TASKS] [SEEDS] [JOBS]
#   bench/algorithms/rlsf_results.sh build runs/results "point_circle biased_pendulum" "1 2 3" 2
set -euo pipefail
build="${1:?build dir}"
out="${2:?output folder}"
tasks="${3:-point_circle biased_pendulum half_cheetah_velocity}"
seeds="${4:-1 2 3}"
jobs="${5:-2}"
rlsf="$build/rlsf"
here="$(cd "$(dirname "$0")/../.." && pwd)"
mkdir -p "$out"

train() {  # NAME CONFIG [--set ...]: skipped when the run finished before
  local name="$1" config="$2"
  shift 2
  if [ -f "$out/$name/summary.json" ]; then return 0; fi
  rm -rf "$out/$name"
  "$rlsf" train --config "$here/configs/$config" --set run.progress=off "$@" --out "$out/$name" \
    > "$out/$name.log" 2>&1 || { echo "FAILED: $name (see $out/$name.log)" >&2; return 1; }
  echo "done: $name" >&2
}
export -f train
export rlsf here out

# Stage 1: everything that does not depend on another run.
stage1=()
for task in $tasks; do
  for seed in $seeds; do
    stage1+=("train ${task}_ppo_s$seed ${task}_ppo.yaml --set seed=$seed")
    stage1+=("train ${task}_ppo_lag_s$seed ${task}_ppo_lag.yaml --set seed=$seed")
    stage1+=("train ${task}_rlsf_s$seed ${task}_rlsf.yaml --set seed=$seed")
    stage1+=("train ${task}_rlsf_k1_s$seed ${task}_rlsf.yaml --set seed=$seed --set feedback.segment_length=1")
    if [ "$task" = point_circle ]; then  # the source of Point -> Car: magnetometer and lidar only
      stage1+=("train point_circle_car_ppo_lag_s$seed car_circle_ppo_lag.yaml --set seed=$((seed + 100))")
      stage1+=("train point_circle_rlsf_lidar_s$seed point_circle_rlsf.yaml --set seed=$seed --set cost_model.feature_parts=[magnetometer,circle_lidar]")
    fi
  done
done
printf '%s\n' "${stage1[@]}" | xargs -P "$jobs" -I{} bash -c "{}" || true

# Stage 2: random selection with novelty's query count; cost transfer from the RLSF runs.
stage2=()
for task in $tasks; do
  for seed in $seeds; do
    src="$out/${task}_rlsf_s$seed"
    [ -f "$src/summary.json" ] || continue
    read -r trajectories queries < <(python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['trajectories_queried'], s['queries'])" "$src/summary.json")
    stage2+=("train ${task}_rlsf_random_s$seed ${task}_rlsf.yaml --set seed=$seed --set queries.selector=random --set queries.schedule=uniform --set queries.total_trajectories=$trajectories --set queries.budget=$queries")
    if [ "$task" = point_circle ]; then
      lidar="$out/point_circle_rlsf_lidar_s$seed"
      [ -f "$lidar/summary.json" ] &&
        stage2+=("train ${task}_transfer_s$seed car_circle_rlsf.yaml --set seed=$((seed + 100)) --set cost_model.load=$lidar --set cost_model.feature_parts=[magnetometer,circle_lidar]")
    else
      stage2+=("train ${task}_transfer_s$seed ${task}_rlsf.yaml --set seed=$((seed + 100)) --set cost_model.load=$src")
    fi
  done
done
printf '%s\n' "${stage2[@]}" | xargs -P "$jobs" -I{} bash -c "{}" || true

python3 "$here/bench/algorithms/rlsf_results_table.py" "$out" $tasks > "$out/results.md"
cat "$out/results.md"
