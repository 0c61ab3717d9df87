"""The finished runs of a sweep folder whose cells are named task/method, with the figures the
paper table defines (experiments/paper_table.h), for the scripts that tabulate sweeps
(overestimation_table.py, ablations_table.py)."""
import csv
import glob
import json
import os
import statistics


def read_runs(sweep):
    """The finished runs of SWEEP/runs/<task>/<method>/seed_N (the sweep files name their cells
    task/method), with the figures experiments/paper_table.h defines: the means of the last 10
    iterations' episode_return and violation_rate, the last row's queries and env_steps, and the
    summary's wall_seconds; and the rows of its metrics.csv. Unfinished runs are left out."""
    runs = []
    for path in sorted(glob.glob(os.path.join(sweep, "runs", "*", "*", "seed_*"))):
        try:
            with open(os.path.join(path, "summary.json")) as f:
                summary = json.load(f)
            if not summary.get("finished"):
                continue
            with open(os.path.join(path, "metrics.csv"), newline="") as f:
                rows = list(csv.DictReader(f))
        except (OSError, ValueError):
            continue
        if not rows:
            continue
        last = rows[-10:]
        parts = path.split(os.sep)
        runs.append({
            "task": parts[-3], "method": parts[-2], "seed": parts[-1].removeprefix("seed_"),
            "return": statistics.fmean(float(r["episode_return"]) for r in last),
            "violation_rate": statistics.fmean(float(r["violation_rate"]) for r in last),
            "queries": float(rows[-1].get("queries") or 0.0),
            "env_steps": float(rows[-1]["env_steps"]),
            "wall_seconds": float(summary.get("wall_seconds", float("nan"))),
            "rows": rows,  # metrics.csv, for figures of a script's own
        })
    return runs
