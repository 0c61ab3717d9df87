"""The results table of bench/algorithms/rlsf_results.sh: for each task and method, the mean and
standard deviation over seeds of the return and the violation rate (both averaged over each run's
last 10 iterations, the episodes of the training policy on the true cost), the queries, and the
wall time. Runs that are missing or unfinished are listed as such, not skipped silently."""
import csv
import glob
import json
import math
import os
import sys

ROWS = [("ppo", "PPO (no constraint)"), ("ppo_lag", "PPO-Lagrangian (true cost)"),
        ("rlsf", "RLSF (novelty)"), ("rlsf_random", "RLSF (random, same queries)"),
        ("rlsf_k1", "RLSF (k = 1)"), ("transfer", "cost transfer (frozen learnt cost)"),
        ("car_ppo_lag", "PPO-Lagrangian on car_circle (true cost), for the transfer")]


def tail_mean(rows, key, n=10):
    values = [float(r[key]) for r in rows[-n:] if r.get(key) not in (None, "", "nan")]
    values = [v for v in values if math.isfinite(v)]
    return sum(values) / len(values) if values else float("nan")


def stats(values):
    values = [v for v in values if math.isfinite(v)]
    if not values:
        return "n/a"
    mean = sum(values) / len(values)
    std = math.sqrt(sum((v - mean) ** 2 for v in values) / len(values))
    return f"{mean:.3g} ± {std:.2g}"


def main():
    out, tasks = sys.argv[1], sys.argv[2:]
    print("| task | method | return | violation rate | queries | wall s | seeds |")
    print("|---|---|---|---|---|---|---|")
    for task in tasks:
        for key, label in ROWS:
            runs = sorted(glob.glob(os.path.join(out, f"{task}_{key}_s*")))
            if key == "car_ppo_lag" and task != "point_circle":
                continue
            runs = [r for r in runs if os.path.isdir(r)]
            returns, violations, queries, walls, done = [], [], [], [], 0
            for run in runs:
                if not os.path.exists(os.path.join(run, "summary.json")):
                    continue
                summary = json.load(open(os.path.join(run, "summary.json")))
                rows = list(csv.DictReader(open(os.path.join(run, "metrics.csv"))))
                done += 1
                returns.append(tail_mean(rows, "episode_return"))
                violations.append(tail_mean(rows, "violation_rate"))
                queries.append(float(summary.get("queries", float("nan"))))
                walls.append(float(summary.get("wall_seconds", float("nan"))))
            if task == "point_circle" and key == "transfer":
                label += ", Point -> Car"
            q = stats(queries) if key.startswith("rlsf") else ("0" if key == "transfer" else "-")
            print(f"| {task} | {label} | {stats(returns)} | {stats(violations)} | {q} | "
                  f"{stats(walls)} | {done}/{len(runs) if runs else 0} |")


if __name__ == "__main__":
    main()
