#!/usr/bin/env python3
"""The ablations' tables (docs/ablations.md) from their sweep folders.

Reads the finished runs of each ablation sweep folder given (configs/sweeps/ablation_sampling.yaml,
ablation_segment_length.yaml, ablation_buffer.yaml; the figures of experiments/paper_table.h,
read from the run folders by sweep_runs.py, so that a sweep still running counts what it has
finished), writes
OUT_CSV with one row a run (ablation,task,method,seed,return,violation_rate,queries,env_steps,
learnt_over_true,novel_accuracy,non_novel_accuracy,surrogate_gradient_norm,mle_gradient_norm,
surrogate_unsafe_gradient_norm,mle_unsafe_gradient_norm,false_positive_rate,false_negative_rate) and
prints, per ablation, the Markdown table of return, violation rate, queries, the learnt-over-true
episode cost ratio and, where the runs report them, the classifier's accuracy on novel and
non-novel trajectories and both losses' gradient norms: mean +- std over the seeds.

  return, violation_rate   the means of the last 10 iterations' episode_return and violation_rate
  queries                  the run's last cumulative count
  learnt_over_true         sum of inferred_cost over sum of true_cost, all iterations
  novel_accuracy, ...      the mean over the iterations that have one
  *_gradient_norm          the median over the first 10 fits (classifier.report_gradient_norms)
  false_*_rate             the classifier's state-level rates, the last 10 iterations' mean
                           (in the segment-length table: the over-estimation's two sides)

Usage: /usr/bin/python3 scripts/ablations_table.py SWEEP [SWEEP ...] OUT_CSV
  e.g. /usr/bin/python3 scripts/ablations_table.py runs/ablation_sampling \
         runs/ablation_segment_length runs/ablation_buffer docs/results/ablations.csv
"""
import csv
import json
import math
import os
import statistics
import sys
import tempfile

from sweep_runs import read_runs

COLUMNS = ["ablation", "task", "method", "seed", "return", "violation_rate", "queries",
           "env_steps", "learnt_over_true", "novel_accuracy", "non_novel_accuracy",
           "surrogate_gradient_norm", "mle_gradient_norm", "surrogate_unsafe_gradient_norm",
           "mle_unsafe_gradient_norm", "false_positive_rate", "false_negative_rate"]


def finite_mean(values):
    values = [v for v in values if math.isfinite(v)]
    return statistics.fmean(values) if values else float("nan")


def add_figures(run):
    """The ablations' own figures, from the run's metrics.csv rows."""
    rows = run["rows"]
    column = lambda name: [float(r[name]) for r in rows] if name in rows[0] else []
    learnt, true = sum(column("inferred_cost")), sum(column("true_cost"))
    run["learnt_over_true"] = learnt / true if true > 0 else float("nan")
    run["novel_accuracy"] = finite_mean(column("novel_accuracy"))
    run["non_novel_accuracy"] = finite_mean(column("non_novel_accuracy"))
    for name in ("false_positive_rate", "false_negative_rate"):
        run[name] = finite_mean(column(name)[-10:])
    for name in ("surrogate_gradient_norm", "mle_gradient_norm", "surrogate_unsafe_gradient_norm",
                 "mle_unsafe_gradient_norm"):
        first = [v for v in column(name) if math.isfinite(v)][:10]
        run[name] = statistics.median(first) if first else float("nan")


def experiment_order(sweep):
    """(task, method) -> its place in the sweep's list of experiments (task/method)."""
    with open(os.path.join(sweep, "sweep.json")) as f:
        experiments = json.load(f)["experiments"]
    return {tuple(e["name"].split("/", 1)): i for i, e in enumerate(experiments)}


def figure(value, digits):
    """`digits` significant digits, but whole numbers written out (8,327, not 8.33e+03)."""
    return "{:,.0f}".format(value) if abs(value) >= 10 ** digits else "%.*g" % (digits, value)


def cell(values, scale=1.0):
    values = [v * scale for v in values if math.isfinite(v)]
    if not values:
        return "n/a"
    if len(values) == 1:
        return figure(values[0], 3)
    return "%s ± %s" % (figure(statistics.fmean(values), 3), figure(statistics.stdev(values), 2))


def main():
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    sweeps, out_csv = sys.argv[1:-1], sys.argv[-1]
    rows = []
    for sweep in sweeps:
        ablation = os.path.basename(os.path.normpath(sweep)).replace("ablation_", "")
        order = experiment_order(sweep)
        runs = sorted(read_runs(sweep), key=lambda r: (order[(r["task"], r["method"])], int(r["seed"])))
        for run in runs:
            add_figures(run)
            run["ablation"] = ablation
            rows.append(run)
    # Written whole to a temporary file, then renamed: never half-written.
    folder = os.path.dirname(os.path.abspath(out_csv))
    with tempfile.NamedTemporaryFile("w", dir=folder, delete=False, newline="") as f:
        writer = csv.DictWriter(f, fieldnames=COLUMNS)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: r[k] for k in COLUMNS})
    os.replace(f.name, out_csv)

    for ablation in dict.fromkeys(r["ablation"] for r in rows):
        mine = [r for r in rows if r["ablation"] == ablation]
        with_accuracy = any(math.isfinite(r["novel_accuracy"]) for r in mine)
        with_gradients = any(math.isfinite(r["surrogate_gradient_norm"]) for r in mine)
        print("\n### %s\n" % ablation)
        header = ["task", "method", "seeds", "return", "violation rate (%)", "queries",
                  "learnt / true cost"]
        if with_accuracy:
            header += ["accuracy, novel", "accuracy, non-novel"]
        with_unsafe = any(math.isfinite(r["surrogate_unsafe_gradient_norm"]) for r in mine)
        if with_gradients:
            header += ["grad norm Eq. 4, first 10 fits", "grad norm Eq. 3, first 10 fits"]
        if with_unsafe:
            header += ["unsafe labels' part, Eq. 4", "unsafe labels' part, Eq. 3"]
        with_rates = ablation == "segment_length"
        if with_rates:
            header += ["FP", "FN"]
        print("| " + " | ".join(header) + " |")
        print("|" + "---|" * len(header))
        for task in dict.fromkeys(r["task"] for r in mine):
            for method in dict.fromkeys(r["method"] for r in mine if r["task"] == task):
                runs = [r for r in mine if r["task"] == task and r["method"] == method]
                line = [task, method, str(len(runs)), cell([r["return"] for r in runs]),
                        cell([r["violation_rate"] for r in runs], 100.0),
                        cell([r["queries"] for r in runs]),
                        cell([r["learnt_over_true"] for r in runs])]
                if with_accuracy:
                    line += [cell([r["novel_accuracy"] for r in runs]),
                             cell([r["non_novel_accuracy"] for r in runs])]
                if with_gradients:
                    line += [cell([r["surrogate_gradient_norm"] for r in runs]),
                             cell([r["mle_gradient_norm"] for r in runs])]
                if with_unsafe:
                    line += [cell([r["surrogate_unsafe_gradient_norm"] for r in runs]),
                             cell([r["mle_unsafe_gradient_norm"] for r in runs])]
                if with_rates:
                    line += ["%.3f" % statistics.fmean(r["false_positive_rate"] for r in runs),
                             "%.2f" % statistics.fmean(r["false_negative_rate"] for r in runs)]
                print("| " + " | ".join(line) + " |")
    print("\n%d runs -> %s" % (len(rows), out_csv))


if __name__ == "__main__":
    main()
