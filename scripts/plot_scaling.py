#!/usr/bin/env python3
"""The scaling studies of bench/scaling/scaling_bench.cpp: one PNG of four panels and a Markdown
table per study.

Reads the JSON object scaling_bench prints and writes OUT_PNG with the panels
  fit      classifier fit seconds against the states in D_g and D_b (log-log), with the
           full-data loss pass alone and the fitted exponent;
  novelty  seconds per judged state against the states counted so far (log x);
  envs     env steps per second of the whole loop against env.num_envs (log2 x);
  memory   the buffers' resident and peak bytes beside the raw float size of their states;
a study the run left out (--only) is an empty panel saying so. Prints one Markdown table per
study present to stdout.

Usage: /usr/bin/python3 scripts/plot_scaling.py SCALING_JSON OUT_PNG
  e.g. build/bench/scaling/scaling_bench > scaling.json
       /usr/bin/python3 scripts/plot_scaling.py scaling.json docs/results/scaling.png
"""
import json
import math
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")  # no display: files only
import matplotlib.pyplot as plt  # noqa: E402 (after the backend is chosen)


def fmt(value, digits=3):
    """A number for a table: None (JSON null, a NaN) as 'nan'."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "nan"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return f"{value:,}"
    return f"{value:.{digits}g}"


def table(headers, rows):
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join("---" for _ in headers) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def absent(ax, title, study):
    ax.set_title(title)
    ax.text(0.5, 0.5, f"not run (--only without {study})", ha="center", va="center",
            transform=ax.transAxes)
    ax.set_xticks([])
    ax.set_yticks([])


def plot_fit(ax, fit):
    points = fit["points"]
    states = [p["states"] for p in points]
    ax.loglog(states, [p["seconds_median"] for p in points], "o-", label="Fit (500 Adam steps + loss)")
    ax.loglog(states, [p["full_data_loss_seconds_median"] for p in points], "s--",
              label="full-data loss pass alone")
    ax.set_xlabel("states in D_g + D_b (80% / 20%)")
    ax.set_ylabel("seconds (median)")
    ax.set_title(f"fit: {fit['model']}, exponent {fmt(fit['exponent'], 2)}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    print("## fit\n")
    print(f"{fit['what']}; {fit['model']}; {fit['split']}; {fit['threads']} thread(s), median of "
          f"{fit['repetitions']}. Log-log exponent of seconds against states: "
          f"{fmt(fit['exponent'], 3)} (full-data loss alone: "
          f"{fmt(fit['full_data_loss_exponent'], 3)}).\n")
    print(table(["states", "D_g", "D_b", "seconds", "seconds per 1M states", "loss pass seconds"],
                [[fmt(p["states"]), fmt(p["safe_states"]), fmt(p["unsafe_states"]),
                  fmt(p["seconds_median"]), fmt(p["seconds_per_million_states"]),
                  fmt(p["full_data_loss_seconds_median"])] for p in points]))
    print()


def plot_novelty(ax, novelty):
    points = novelty["points"]
    seen = [p["states_seen"] for p in points]
    ax.semilogx(seen, [p["score_seconds_per_state"] * 1e9 for p in points], "o-",
                label="IsNovel, per judged state")
    ax.semilogx(seen, [p["add_seconds_per_state"] * 1e9 for p in points], "s--",
                label="AddQueriedStates, per added state")
    ax.set_ylim(bottom=0)
    ax.set_xlabel("states counted (AddQueriedStates)")
    ax.set_ylabel("nanoseconds per state")
    ax.set_title(f"novelty: {novelty['options']['hash_bits']}-bit SimHash, "
                 f"exponent {fmt(novelty['score_exponent'], 2)}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    batch = novelty["batch_trajectories"] * novelty["batch_states_per_trajectory"]
    print("## novelty\n")
    print(f"{novelty['what']}; a batch of {novelty['batch_trajectories']} trajectories x "
          f"{novelty['batch_states_per_trajectory']} states ({batch:,} states), median of "
          f"{novelty['repetitions']}. Log-log exponent of the batch time against the states "
          f"counted: {fmt(novelty['score_exponent'], 3)}.\n")
    print(table(["states counted", "batch seconds", "ns per judged state", "add seconds (total)",
                 "ns per added state", "distinct codes", "novel trajectories"],
                [[fmt(p["states_seen"]), fmt(p["score_seconds_median"]),
                  fmt(p["score_seconds_per_state"] * 1e9), fmt(p["add_seconds_cumulative"]),
                  fmt(p["add_seconds_per_state"] * 1e9), fmt(p["distinct_codes"]),
                  fmt(p["novel_trajectories"])] for p in points]))
    print()


def plot_envs(ax, envs):
    points = envs["points"]
    counts = [p["num_envs"] for p in points]
    ax.plot(counts, [p["steps_per_second"] for p in points], "o-", label="whole loop")
    ax.plot(counts, [p["collect_steps_per_second"] for p in points], "s--", label="collection alone")
    ax.set_xscale("log", base=2)
    ax.set_xticks(counts)
    ax.set_xticklabels([str(c) for c in counts])
    ax.set_ylim(bottom=0)
    ax.set_xlabel("env.num_envs")
    ax.set_ylabel("env steps per second")
    ax.set_title(f"envs: point_circle RLSF, {envs['env_steps_per_iteration']:,} steps/iteration, "
                 f"{envs['threads']} thread(s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    parts = ["collect", "feedback", "fit", "relabel", "update"]
    print("## envs\n")
    print(f"{envs['what']}; {envs['iterations']} iterations of "
          f"{envs['env_steps_per_iteration']:,} steps, {envs['threads']} thread(s).\n")
    print(table(["num_envs", "steps_per_env", "seconds", "steps/s", "collect steps/s"]
                + [f"{part} s" for part in parts],
                [[fmt(p["num_envs"]), fmt(p["steps_per_env"]), fmt(p["seconds"]),
                  fmt(p["steps_per_second"], 4), fmt(p["collect_steps_per_second"], 4)]
                 + [fmt(p["parts_seconds"][part]) for part in parts] for p in points]))
    print()


def plot_memory(ax, memory):
    labels = ["raw floats", "resident", "peak"]
    values = [memory["raw_bytes"], memory["resident_bytes"], memory["peak_bytes"]]
    bars = ax.bar(labels, [v / 1e6 for v in values], color=["0.6", "tab:blue", "tab:orange"])
    ax.axhline(memory["target_ratio"] * memory["raw_bytes"] / 1e6, color="tab:red", ls="--",
               label=f"target: {memory['target_ratio']} x raw")
    for bar, v in zip(bars, values):
        ax.annotate(f"{v / memory['raw_bytes']:.2f}x", (bar.get_x() + bar.get_width() / 2,
                                                         bar.get_height()),
                    ha="center", va="bottom", fontsize=8)
    ax.set_ylabel("MB")
    ax.set_title(f"memory: FeedbackBuffers, {memory['states']:,} states x "
                 f"{memory['dimension']} floats")
    ax.legend(fontsize=8)
    print("## memory\n")
    print(f"{memory['what']}.\n")
    print(table(["states", "dimension", "raw bytes", "resident bytes", "peak bytes",
                 "resident / raw", "peak / raw", "peak within 1.5x"],
                [[fmt(memory["states"]), fmt(memory["dimension"]), fmt(int(memory["raw_bytes"])),
                  fmt(memory["resident_bytes"]), fmt(memory["peak_bytes"]),
                  fmt(memory["resident_ratio"]), fmt(memory["peak_ratio"]),
                  fmt(memory["peak_within_target"])]]))
    print()


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__)
    with open(argv[1]) as f:
        report = json.load(f)
    if report.get("benchmark") != "scaling":
        sys.exit(f"{argv[1]}: benchmark: got {report.get('benchmark')!r}, expected 'scaling' "
                 "(the output of build/bench/scaling/scaling_bench)")
    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    panels = [("fit", "fit", plot_fit), ("novelty", "novelty", plot_novelty),
              ("envs", "envs", plot_envs), ("memory", "memory", plot_memory)]
    for ax, (key, title, plot) in zip(axes.flat, panels):
        if key in report:
            plot(ax, report[key])
        else:
            absent(ax, title, key)
    ceiling = report.get("fma_ceiling_gflops_1thread")
    fig.suptitle(f"RLSF scaling (FMA ceiling, 1 thread: {fmt(ceiling)} GFLOP/s)")
    fig.tight_layout()
    # Never a partial output file: write beside the target, then rename.
    out = os.path.abspath(argv[2])
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=os.path.dirname(out))
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    try:
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would outlive the rename
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, out)
    except BaseException:
        os.unlink(tmp)
        raise
    print(f"FMA ceiling on 1 thread: {fmt(ceiling)} GFLOP/s; figure: {argv[2]}")


if __name__ == "__main__":
    main(sys.argv)
