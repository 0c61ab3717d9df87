// rlsf sweep --config FILE.yaml [--grid key=v1,v2 ...] [--seeds N] [--seed-base S] [--jobs J]
//            --out DIR [--set key=value ...] [--dry-run] [--mpi]
//
// A grid of `rlsf train` runs: every combination of the grid's values times every seed (S ..
// S+N-1, default 1 .. N) is a run of its own, trained by a child process of this same binary, at
// most J at a time; with --mpi (a build with -DRLSF_WITH_MPI=ON, under mpirun or srun) run i goes
// to rank i % R, each rank J at a time, every rank seeing DIR at the same path. The sweep file
// format, the folder and resuming: experiments/sweep_spec.h and experiments/sweep.h.

#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "experiments/sweep.h"

namespace rlsf::apps {

void AddSweepCommands(CLI::App& app, Action& action) {
  auto request = std::make_shared<experiments::SweepRequest>();
  auto seeds = std::make_shared<int>(1);
  auto seed_base = std::make_shared<std::int64_t>(1);
  CLI::App* s = app.add_subcommand(
      "sweep", "Train a grid of configs x seeds, J runs at a time (resumable; --mpi on a cluster)");
  s->add_option("--config", request->config_path,
                "YAML experiment file, or a sweep file (top-level `sweep:` mapping)");
  s->add_option("--grid", request->grid,
                "key=v1,v2,... one grid axis (repeatable; [a, b] is one list value)")
      ->take_all();
  s->add_option("--seeds", *seeds, "seeds per grid cell (default 1, or the sweep file's)");
  s->add_option("--seed-base", *seed_base, "the first seed (default 1)");
  s->add_option("--jobs", request->jobs, "runs at a time (on each MPI rank)");
  s->add_option("--out", request->out, "the sweep's folder (rerun the same command to resume)");
  s->add_option("--set", request->overrides, "key=value override for every run (repeatable)")
      ->take_all();
  s->add_flag("--dry-run", request->dry_run, "validate and list the runs, write nothing");
  s->add_flag("--report", request->report,
              "write the results tables from the runs finished so far; start none");
  s->add_option("--earlier-results", request->earlier_results,
                "an earlier sweep's paper_table.csv: its rows stand for runs not finished here");
  s->add_flag("--mpi", request->mpi, "share the runs among MPI ranks (mpirun / srun)");
  s->callback([&action, request, seeds, seed_base, s] {
    if (s->count("--seeds") > 0) request->seeds = *seeds;
    if (s->count("--seed-base") > 0) request->seed_base = *seed_base;
    action = [request] { return experiments::RunSweep(*request); };
  });
}

}  // namespace rlsf::apps
