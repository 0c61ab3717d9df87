#!/usr/bin/env python3
"""The over-estimation comparison (docs/overestimation.md) from a finished sweep.

Reads the finished runs of each sweep folder given (configs/sweeps/overestimation.yaml,
overestimation_remedies.yaml and overestimation_more.yaml; the figures of
experiments/paper_table.h, read from the run folders so that a sweep still running counts what it
has finished), picks for each
task the oracle's fixed threshold bonus from the grid (methods fixed_delta_*: the highest mean
normalised return among the deltas whose mean violation rate is within 1 point of
PPO-Lagrangian's, else the lowest violation rate; the true cost is in view, which a user with real
feedback does not have), writes OUT_CSV with one row a run
(task,method,seed,return,violation_rate,queries,env_steps; the picked delta's runs as
fixed_delta_best, the other deltas under their own names) and prints the Markdown table of
normalised return, violation rate, queries and wall time, mean ± std over the seeds, with the
issue's target for each remedy.

With --reference REF_SWEEP (a paper-table folder), the plain RLSF, PPO-Lagrangian and random
runs of REF_SWEEP's tasks that the other sweeps also hold are read from it (the same configs and
seeds: configs/sweeps/overestimation_paper.yaml leaves them to the paper table).

Usage: python3 scripts/overestimation_table.py [--reference REF_SWEEP] SWEEP [SWEEP ...] OUT_CSV
  e.g. python3 scripts/overestimation_table.py runs/overestimation runs/overestimation_remedies \
         runs/overestimation_more docs/results/overestimation.csv
       python3 scripts/overestimation_table.py --reference runs/paper_table \
         runs/overestimation_paper docs/results/overestimation_paper.csv
"""
import csv
import math
import os
import statistics
import sys
import tempfile

from sweep_runs import read_runs

REMEDIES = [
    "adaptive_bonus", "adaptive_bonus_ratio", "rlsf_mle", "safety_prior", "collapse_guard",
    "adaptive_bonus_guard", "adaptive_rollout", "adaptive_rollout_guard",
]


def mean_std(values):
    """Mean and sample standard deviation; nan when a value is not finite (a missing reference)."""
    if not values or not all(math.isfinite(v) for v in values):
        return float("nan"), float("nan")
    return statistics.fmean(values), (statistics.stdev(values) if len(values) > 1 else 0.0)


def figure(value, digits=3):
    if value is None or math.isnan(value):
        return "-"
    return f"{value:.{digits}g}"


def main(argv):
    args = argv[1:]
    reference = None
    if args[:1] == ["--reference"]:
        if len(args) < 2:
            sys.exit("--reference needs a sweep folder\n" + __doc__)
        reference, args = args[1], args[2:]
    if len(args) < 2:
        sys.exit(__doc__)
    sweeps, out_csv = args[:-1], args[-1]
    runs = []
    for sweep in sweeps:
        found = read_runs(sweep)
        if not found:
            print(f"{sweep}: no finished run, left out", file=sys.stderr)
        runs.extend(found)
    if not runs:
        sys.exit("no finished run in " + ", ".join(sweeps))
    if reference is not None:
        tasks_here = {r["task"] for r in runs}
        held = {(r["task"], r["method"]) for r in runs}
        found = [r for r in read_runs(reference)
                 if r["task"] in tasks_here and r["method"] in ("rlsf", "ppo_lag", "random")
                 and (r["task"], r["method"]) not in held]
        if not found:
            sys.exit(f"--reference {reference}: no finished rlsf, ppo_lag or random run of "
                     + ", ".join(sorted(tasks_here)))
        runs.extend(found)
    for r in runs:
        for key in ("return", "violation_rate", "queries", "env_steps", "wall_seconds"):
            r[key] = float(r[key])

    tasks = list(dict.fromkeys(r["task"] for r in runs))
    by = {}
    for r in runs:
        by.setdefault((r["task"], r["method"]), []).append(r)

    def mean(task, method, key):
        return mean_std([r[key] for r in by.get((task, method), [])])[0]

    def normalised(task, value):
        lo, hi = mean(task, "random", "return"), mean(task, "ppo_lag", "return")
        return (value - lo) / (hi - lo) if hi != lo else float("nan")

    picks = {}
    for task in tasks:
        deltas = [m for (t, m) in by if t == task and m.startswith("fixed_delta_")]
        ppo_v = mean(task, "ppo_lag", "violation_rate")
        within = [m for m in deltas if mean(task, m, "violation_rate") <= ppo_v + 0.01]
        if within:
            picks[task] = max(within, key=lambda m: mean(task, m, "return"))
        elif deltas:
            picks[task] = min(deltas, key=lambda m: mean(task, m, "violation_rate"))

    rows = []
    for r in runs:
        method = r["method"]
        if picks.get(r["task"]) == method:
            method = "fixed_delta_best"
        rows.append([r["task"], method, r["seed"], repr(r["return"]), repr(r["violation_rate"]),
                     f"{r['queries']:.0f}", f"{r['env_steps']:.0f}"])
    os.makedirs(os.path.dirname(os.path.abspath(out_csv)), exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(out_csv)), suffix=".tmp")
    with os.fdopen(fd, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow(["task", "method", "seed", "return", "violation_rate", "queries", "env_steps"])
        w.writerows(rows)
    os.replace(tmp, out_csv)

    order = ["rlsf", "fixed_delta_best"] + REMEDIES + ["ppo_lag", "random"]
    print("| task | method | normalised return | violation rate | queries | wall s | seeds |")
    print("|---|---|---|---|---|---|---|")
    verdicts = {m: [] for m in REMEDIES}
    for task in tasks:
        for method in order:
            source_method = picks.get(task) if method == "fixed_delta_best" else method
            group = by.get((task, source_method), [])
            if not group:
                continue
            nr = mean_std([normalised(task, r["return"]) for r in group])
            v = mean_std([r["violation_rate"] for r in group])
            q = mean_std([r["queries"] for r in group])
            w = mean_std([r["wall_seconds"] for r in group])
            label = method
            if method == "fixed_delta_best":
                label = f"fixed delta, oracle's pick ({source_method.removeprefix('fixed_delta_').replace('p', '.')})"
            queries = "-" if method in ("ppo_lag", "random") else f"{figure(q[0])} ± {figure(q[1], 2)}"
            print(f"| {task} | {label} | {figure(nr[0])} ± {figure(nr[1], 2)} | {v[0]:.4f} ± {v[1]:.4f} | "
                  f"{queries} | {figure(w[0])} | {len(group)} |")
        ppo_v = mean(task, "ppo_lag", "violation_rate")
        rlsf_q = mean(task, "rlsf", "queries")
        best = picks.get(task)
        for m in REMEDIES:
            if (task, m) not in by:
                continue
            nr = normalised(task, mean(task, m, "return"))
            v = mean(task, m, "violation_rate")
            q = mean(task, m, "queries")
            best_nr = normalised(task, mean(task, best, "return")) if best else float("nan")
            best_v = mean(task, best, "violation_rate") if best else float("nan")
            # Beats the oracle's delta: a higher normalised return within the violation bar, or
            # (where neither meets the bar) fewer violations.
            beats = (nr > best_nr and v <= ppo_v + 0.01) or (v < best_v and best_v > ppo_v + 0.01)
            verdicts[m].append((task, nr >= 0.9, v <= ppo_v + 0.01, q <= 1.1 * rlsf_q, beats))
    print()
    for m, items in verdicts.items():
        if not items:
            continue
        meets = [t for (t, a, b, c, _) in items if a and b and c]
        beats = [t for (t, *_, d) in items if d]
        print(f"{m}: meets the target (normalised return >= 0.9, violation within 1 point of "
              f"PPO-Lagrangian, queries <= 1.1x plain RLSF's) on {len(meets)} of {len(items)} "
              f"tasks ({', '.join(meets) or 'none'}); beats the oracle's fixed delta on "
              f"{len(beats)} ({', '.join(beats) or 'none'}).")
        for (t, a, b, c, d) in items:
            print(f"  {t}: return >= 0.9: {a}; violation within 1 point: {b}; "
                  f"queries <= 1.1x: {c}; beats the oracle's delta: {d}")


if __name__ == "__main__":
    main(sys.argv)
