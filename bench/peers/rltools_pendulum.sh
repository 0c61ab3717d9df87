#!/bin/bash
# Side by side with RLtools (issue "Both cores by default ...", item 5): its PPO Pendulum example
# (src/rl/environments/pendulum/ppo/cpu/training.cpp, BENCHMARK mode: 4 envs x 1,024 steps, 2 x 64
# networks, 300,000 steps -> 74 + 1 iterations = 307,200 steps) built with the flags its README
# gives (-Ofast = -O3 -ffast-math, -march=native, OpenBLAS) and its nn operations' BLAS path
# included (rl_tools/nn/operations_cpu_mux.h: without it the example never calls BLAS), against
# build/bench/algorithms/ppo_pendulum_bench on the same settings (configs/pendulum_ppo.yaml), run
# alternately ROUNDS times (5) in one run on one pinned core (CORE, 1), one thread each.
#
# Time: RLtools' own "Time:" line (from its loop's init to its last step, ms resolution) against our
# bench's wall_seconds (from the loop's construction to the end of its last update). Return: the
# mean over 1,000 deterministic evaluation episodes of the final policy, for both (RLtools' example
# evaluates 1,000; ours is told --evaluation-episodes 1000). RLtools' example fixes its seed (0):
# its 5 runs train the same policy and differ in time only; ours take seeds 1 to 5.
#
#   bench/peers/rltools_pendulum.sh RLTOOLS_DIR [BUILD_DIR]
# RLTOOLS_DIR: a checkout of github.com/rl-tools/rl-tools; BUILD_DIR: our build (default build).
# Prints one JSON object. Not part of CI (it needs a checkout of RLtools).
set -euo pipefail

if [ $# -lt 1 ] || [ $# -gt 2 ]; then
  echo "usage: $0 RLTOOLS_DIR [BUILD_DIR]" >&2
  exit 2
fi
rltools=$(cd "$1" 2>/dev/null && pwd) || { echo "$0: RLTOOLS_DIR: got '$1', expected a folder (a checkout of rl-tools/rl-tools)" >&2; exit 2; }
example="$rltools/src/rl/environments/pendulum/ppo/cpu/training.cpp"
for f in "$rltools/include/rl_tools/nn/operations_cpu_mux.h" "$example"; do
  [ -f "$f" ] || { echo "$0: RLTOOLS_DIR: '$rltools' has no ${f#$rltools/} (expected a checkout of rl-tools/rl-tools)" >&2; exit 2; }
done
here=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "${2:-$here/build}" 2>/dev/null && pwd) || { echo "$0: BUILD_DIR: got '${2:-$here/build}', expected our build folder" >&2; exit 2; }
ours="$build/bench/algorithms/ppo_pendulum_bench"
[ -x "$ours" ] || { echo "$0: BUILD_DIR: '$build' has no bench/algorithms/ppo_pendulum_bench (configure with -DRLSF_BUILD_BENCHMARKS=ON and build it)" >&2; exit 2; }
rounds=${ROUNDS:-5}
core=${CORE:-1}
python=/usr/bin/python3

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
flags=(-std=c++17 -O3 -ffast-math -march=native -DNDEBUG -DBENCHMARK -DRL_TOOLS_DISABLE_TENSORBOARD
       -DRL_TOOLS_BACKEND_ENABLE_OPENBLAS -I"$rltools/include" -I/usr/include/x86_64-linux-gnu/openblas-pthread)
# The nn operations' BLAS path, included the way RLtools' own BLAS examples do (src/nn/mnist,
# src/rl/environments/acrobot): after cpu_mux.h and the Adam instance, before the example.
cat > "$work/example.cpp" <<CPP
#include <rl_tools/operations/cpu_mux.h>
#include <rl_tools/nn/optimizers/adam/instance/operations_generic.h>
#include <rl_tools/nn/operations_cpu_mux.h>
#include "$example"
CPP
echo "building RLtools' example: g++ ${flags[*]} example.cpp -lopenblas" >&2
g++ "${flags[@]}" "$work/example.cpp" -o "$work/rltools_ppo_pendulum" -lopenblas
nm -C "$work/rltools_ppo_pendulum" | grep -q cblas_sgemm ||
  { echo "$0: RLtools' example was built without BLAS (no cblas_sgemm in it)" >&2; exit 1; }

export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1
for ((r = 1; r <= rounds; ++r)); do
  # Alternate which goes first, so that neither always runs on a cache the other warmed.
  for side in $( ((r % 2)) && echo "rltools ours" || echo "ours rltools"); do
    echo "round $r/$rounds: $side" >&2
    if [ "$side" = rltools ]; then
      (cd "$work" && taskset -c "$core" ./rltools_ppo_pendulum) > "$work/rltools_$r.txt" 2>&1
    else
      taskset -c "$core" "$ours" --runs 1 --seed-base "$r" --evaluation-episodes 1000 \
        > "$work/ours_$r.json"
    fi
  done
done

rltools_commit=$(git -C "$rltools" rev-parse --short HEAD 2>/dev/null || echo unknown)
"$python" - "$work" "$rounds" "$rltools" "$rltools_commit" "$core" <<'PY'
import json, re, statistics, sys, datetime, platform
work, rounds, rltools, commit, core = sys.argv[1], int(sys.argv[2]), sys.argv[3], sys.argv[4], sys.argv[5]
def summary(values):
    return {"min": min(values), "median": statistics.median(values), "max": max(values)}
theirs_t, theirs_r, ours_t, ours_r = [], [], [], []
for r in range(1, rounds + 1):
    text = open(f"{work}/rltools_{r}.txt").read()
    t = re.findall(r"Time: ([0-9.eE+-]+)s", text)
    ret = re.findall(r"Final return: ([0-9.eE+-]+)", text)
    if not t or not ret:
        sys.exit(f"rltools_pendulum.sh: RLtools' output of round {r} has no 'Time:' or 'Final return:' line:\n{text[-2000:]}")
    theirs_t.append(float(t[-1])); theirs_r.append(float(ret[-1]))
    run = json.load(open(f"{work}/ours_{r}.json"))["runs"][0]
    ours_t.append(run["wall_seconds"]); ours_r.append(run["deterministic_evaluation_return"])
model = "unknown"
try:
    model = next(l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name"))
except Exception:
    pass
out = {
    "benchmark": "rltools_pendulum_side_by_side",
    "date": datetime.date.today().isoformat(),
    "cpu": model, "core": int(core), "rounds": rounds,
    "rltools": {"dir": rltools, "commit": commit, "seconds": theirs_t, "returns": theirs_r,
                "time": summary(theirs_t), "return": summary(theirs_r)},
    "ours": {"seconds": ours_t, "returns": ours_r, "time": summary(ours_t), "return": summary(ours_r)},
}
ratio = out["ours"]["time"]["median"] / out["rltools"]["time"]["median"]
out["median_time_ratio_ours_over_rltools"] = ratio
out["target"] = {"max_time_ratio": 0.6, "return": "ours >= RLtools' (medians)"}
out["meets_target"] = ratio <= 0.6 and out["ours"]["return"]["median"] >= out["rltools"]["return"]["median"]
print(json.dumps(out, indent=2))
PY
