#!/usr/bin/env python3
"""The over-estimation's diagnosis table (docs/overestimation.md) from a sweep's run folders.

For each task and method given, over the finished seeds (summary.json "finished": true), the
means at four windows of 10 iterations (the first, a quarter, half way, the last) of the learnt
and the true episode cost and their ratio, the state-level false-positive and false-negative
rates, the share of the labelled segments that are unsafe, and the multiplier.

Usage: python3 scripts/overestimation_diagnosis.py SWEEP TASK METHOD [METHOD ...]
  e.g. python3 scripts/overestimation_diagnosis.py runs/overestimation half_cheetah_velocity \\
         rlsf rlsf_mle
"""
import csv
import glob
import json
import math
import os
import statistics
import sys


def finished_runs(sweep, task, method):
    runs = []
    for path in sorted(glob.glob(os.path.join(sweep, "runs", task, method, "seed_*"))):
        try:
            with open(os.path.join(path, "summary.json")) as f:
                if not json.load(f).get("finished"):
                    continue
            with open(os.path.join(path, "metrics.csv"), newline="") as f:
                runs.append(list(csv.DictReader(f)))
        except (OSError, ValueError):
            continue
    return runs


def mean(values):
    values = [v for v in values if math.isfinite(v)]
    return statistics.fmean(values) if values else float("nan")


def main(argv):
    if len(argv) < 4:
        sys.exit(__doc__)
    sweep, task, methods = argv[1], argv[2], argv[3:]
    print(f"{task}:\n")
    print("| method | iterations | learnt cost | true cost | ratio | false-positive rate | "
          "false-negative rate | unsafe segments | lambda |")
    print("|---|---|---|---|---|---|---|---|---|")
    for method in methods:
        runs = finished_runs(sweep, task, method)
        if not runs:
            print(f"| {method} | no finished run | | | | | | | |")
            continue
        n = min(len(r) for r in runs)
        for a, b in [(0, 10), (n // 4, n // 4 + 10), (n // 2, n // 2 + 10), (n - 10, n)]:
            def col(name):
                return mean([float(r[i][name]) for r in runs for i in range(a, b)
                             if r[i].get(name, "") not in ("", "nan")])
            learnt, true = col("inferred_cost"), col("true_cost")
            ratio = learnt / true if true > 0 else float("nan")
            print(f"| {method} ({len(runs)} seeds) | {a + 1}-{b} | {learnt:.2f} | {true:.2f} | "
                  f"{ratio:.2f} | {col('false_positive_rate'):.3f} | "
                  f"{col('false_negative_rate'):.3f} | {col('unsafe_segment_share'):.3f} | "
                  f"{col('lambda'):.2f} |")


if __name__ == "__main__":
    main(sys.argv)
