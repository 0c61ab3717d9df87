#!/usr/bin/env bash
# Collects oracle feedback on point_circle and pendulum_constrained with a random policy, fits the
# reference MLP (28/3 -> 64 -> 64 -> 1) with every solver, and prints a Markdown table of
# state-level accuracy against the true cost and the two losses (Prop. 1: surrogate >= exact).
# Usage: bench/cost_learning/fit_accuracy.sh [BUILD_DIR] [SEGMENT_LENGTH]
set -euo pipefail
build=${1:-build}
k=${2:-1}
rlsf="$build/rlsf"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$rlsf" collect --env point_circle --policy random --episodes 20 --segment-length "$k" --seed 1 \
  --out "$work/point_circle.csv" >&2
"$rlsf" collect --env pendulum_constrained --policy random --episodes 30 --segment-length "$k" \
  --seed 1 --out "$work/pendulum_constrained.csv" >&2
echo "| task | k | solver | accuracy | false negative rate | surrogate loss | exact loss | sur >= exact | termination | seconds |"
echo "|---|---|---|---|---|---|---|---|---|---|"
for task in point_circle pendulum_constrained; do
  for solver in adam ceres-lbfgs nlopt-lbfgs ipopt; do
    "$rlsf" fit-cost --feedback "$work/$task.csv" --model mlp --loss surrogate --solver "$solver" \
      --out "$work/$task-$solver.model" --json > "$work/r.json"
    python3 - "$work/r.json" "$task" "$k" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); s = r["solver_summary"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | {r['solver']} | {r['accuracy']:.4f} | {r['false_negative_rate']:.3f} | "
      f"{r['surrogate_loss']:.2f} | {r['mle_loss']:.2f} | {'yes' if r['surrogate_loss'] >= r['mle_loss'] else 'NO'} | "
      f"{s['termination']} | {s['wall_seconds']:.1f} |")
PY
  done
done
