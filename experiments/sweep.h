#pragma once
// `rlsf sweep`: a grid of `rlsf train` runs (experiments/sweep_spec.h), trained by child processes
// at most `jobs` at a time (experiments/scheduler.h), with --mpi shared among MPI ranks, resumable,
// and its results tables (experiments/results.h).
//
// The sweep folder:
//   sweep.json                        the config, grid, seeds and overrides, and the runs: a rerun
//                                     with anything else is refused
//   runs/<key>=<value>,.../seed_<s>/  the run folder of `rlsf train` (config.yaml, metrics.csv,
//                                     summary.json, checkpoints/)
//   runs/<key>=<value>,.../seed_<s>.log  its stdout and stderr (beside the run folder, which
//                                     `rlsf train` wants new), one header line a launch
//   results.csv, results.md           every run, and the means over seeds
//   .sweep.lock                       held by the sweep and the runs it started
// Rerunning the same request resumes the sweep: a run whose summary.json says "finished": true is
// kept, a run with a checkpoint continues bit for bit (`rlsf train --out RUN --resume`), any other
// run folder is removed and the run starts again. Every cell's configuration is resolved
// in-process before anything is written, so that a bad key or value fails at once. SIGINT or
// SIGTERM stops the runs in progress (each writes a checkpoint), writes the results and returns
// 130; a failed run is reported with its log and the others go on (1 at the end).

#include "experiments/sweep_spec.h"

namespace rlsf::experiments {

// Runs the sweep (or, with dry_run, lists its runs and their states on stdout, writing nothing);
// returns the exit status (0 all finished, 1 some failed or incomplete, 130 interrupted, 2 a
// refusal on another MPI rank). InputError for a refusal before anything is written.
int RunSweep(const SweepRequest& request);

}  // namespace rlsf::experiments
