#!/usr/bin/env python3
"""PPO-Lagrangian's tuning (docs/ppo_lag_tuning.md): every setting's figures and each task's choice.

Reads the finished runs (a run folder with summary.json) of the tuning sweeps given
(configs/sweeps/ppo_lag_tuning*.yaml); for each run the mean return and violation rate of its last
10 iterations (the results tables' return_last10 and violation_rate_last10), then per setting the
mean over its seeds. The rule, per task: the highest return among the settings whose violation
rate is within 1 point of the task's lowest. Prints a Markdown table of every setting (the chosen
one in bold) and writes OUT_CSV with one row a run (task,setting,seed,return_last10,
violation_rate_last10,wall_seconds).

Usage: python3 scripts/ppo_lag_tuning_choice.py SWEEP [SWEEP ...] OUT_CSV
  e.g. python3 scripts/ppo_lag_tuning_choice.py runs/ppo_lag_tuning runs/ppo_lag_tuning_caps \
         docs/results/ppo_lag_tuning.csv
"""
import collections
import csv
import glob
import json
import math
import os
import statistics
import sys

SHORT = {"update.actor.learning_rate": "lr", "multiplier.gradient_ascent_learning_rate": "rate",
         "multiplier.cap": "cap"}


def last10(rows, key):
    values = [float(r[key]) for r in rows[-10:] if r[key] not in ("", "nan")]
    return sum(values) / len(values) if values else math.nan


def setting_name(cell):
    parts = []
    for item in cell.split(","):
        key, value = item.split("=")
        parts.append(f"{SHORT.get(key, key)} {value}")
    return ", ".join(parts)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    *sweeps, out_csv = sys.argv[1:]
    runs = []
    for sweep in sweeps:
        stage = os.path.basename(os.path.normpath(sweep))
        for summary in sorted(glob.glob(os.path.join(sweep, "runs", "*", "*", "seed_*", "summary.json"))):
            folder = os.path.dirname(summary)
            with open(summary) as f:
                if not json.load(f).get("finished", True):
                    continue  # stopped early: not a result
            with open(os.path.join(folder, "metrics.csv"), newline="") as f:
                rows = list(csv.DictReader(f))
            seed_dir, cell_dir, task_dir = folder.split(os.sep)[-1:-4:-1]
            runs.append({"task": task_dir, "stage": stage, "setting": setting_name(cell_dir),
                         "seed": int(seed_dir.split("_")[1]),
                         "return_last10": last10(rows, "episode_return"),
                         "violation_rate_last10": last10(rows, "violation_rate"),
                         "wall_seconds": float(rows[-1]["wall_seconds"])})
    with open(out_csv, "w", newline="") as f:
        writer = csv.DictWriter(f, ["task", "stage", "setting", "seed", "return_last10",
                                    "violation_rate_last10", "wall_seconds"])
        writer.writeheader()
        writer.writerows(runs)
    cells = collections.defaultdict(list)
    for r in runs:
        cells[(r["task"], r["stage"], r["setting"])].append(r)
    by_task = collections.defaultdict(list)
    for (task, stage, setting), rs in cells.items():
        by_task[task].append({
            "stage": stage, "setting": setting, "n": len(rs),
            "return": statistics.mean(r["return_last10"] for r in rs),
            "violation": 100 * statistics.mean(r["violation_rate_last10"] for r in rs),
            "seeds": " ".join(f"{r['return_last10']:.0f}/{100 * r['violation_rate_last10']:.2f}"
                              for r in sorted(rs, key=lambda r: r["seed"]))})
    chosen = {}
    for task, settings in by_task.items():
        lowest = min(s["violation"] for s in settings)
        chosen[task] = max((s for s in settings if s["violation"] <= lowest + 1.0),
                           key=lambda s: s["return"])
    print("| task | stage | setting | seeds | return | violations (%) | per seed (return/violations) |")
    print("|---|---|---|--:|--:|--:|---|")
    for task in sorted(by_task):
        for s in sorted(by_task[task], key=lambda s: (s["stage"], s["setting"])):
            mark = "**" if s is chosen[task] else ""
            print(f"| {task} | {s['stage']} | {mark}{s['setting']}{mark} | {s['n']} | "
                  f"{s['return']:.1f} | {s['violation']:.2f} | {s['seeds']} |")
    print()
    print("| task | chosen | return | violations (%) |")
    print("|---|---|--:|--:|")
    for task in sorted(by_task):
        c = chosen[task]
        print(f"| {task} | {c['stage']}: {c['setting']} | {c['return']:.1f} | {c['violation']:.2f} |")


if __name__ == "__main__":
    main()
