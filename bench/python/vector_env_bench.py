#!/usr/bin/env python3
"""Stepping a VectorEnv from Python against the same loop in C++, in one process.

For each case (task, num_envs, threads) the same actions are stepped `steps` times by a Python
loop over rlsf.VectorEnv.step and by a C++ loop over the same VectorEnv code
(rlsf._rlsf._cpp_step_seconds); the two alternate for `repeats` rounds. Prints JSON: per case the
median microseconds per vector step of each and their ratio (Python / C++), the medians of the
rounds' ratios too.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/vector_env_bench.py [--steps N] [--repeats R]
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

import rlsf
from rlsf import _rlsf


def python_seconds(task, num_envs, threads, seed, actions):
    venv = rlsf.VectorEnv(task, num_envs, threads=threads, seed=seed)
    step = venv.step
    start = time.perf_counter()
    for a in actions:
        step(a)
    return time.perf_counter() - start


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--cases", default="point_circle:8:1,point_circle:8:2,pendulum:8:1,pendulum:64:1")
    args = parser.parse_args()
    results = []
    for case in args.cases.split(","):
        task, num_envs, threads = case.split(":")
        num_envs, threads = int(num_envs), int(threads)
        spec = rlsf.task_spec(task)
        rng = np.random.default_rng(7)
        low, high = np.asarray(spec["action_low"]), np.asarray(spec["action_high"])
        actions = rng.uniform(low, high, size=(args.steps, num_envs, spec["action_dim"]))
        actions = np.ascontiguousarray(actions)
        per_step = [np.ascontiguousarray(a) for a in actions]
        py_us, cpp_us, ratios = [], [], []
        for _ in range(args.repeats):
            c = _rlsf._cpp_step_seconds(task, num_envs, threads, 1, actions)
            p = python_seconds(task, num_envs, threads, 1, per_step)
            cpp_us.append(c / args.steps * 1e6)
            py_us.append(p / args.steps * 1e6)
            ratios.append(p / c)
        results.append({
            "task": task, "num_envs": num_envs, "threads": threads, "steps": args.steps,
            "repeats": args.repeats,
            "cpp_us_per_step_median": statistics.median(cpp_us),
            "python_us_per_step_median": statistics.median(py_us),
            "ratio_of_medians": statistics.median(py_us) / statistics.median(cpp_us),
            "median_ratio": statistics.median(ratios),
        })
        print(f"{case}: python/c++ {results[-1]['median_ratio']:.3f}", file=sys.stderr)
    json.dump({"benchmark": "python_vector_env", "results": results}, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
