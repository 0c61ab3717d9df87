#pragma once
// What every training loop offers, and the session that runs one in a run directory.
//
// A TrainingLoop runs iterations and reports each through an IterationCallback (continue / stop);
// it can write and read a checkpoint of everything it holds at an iteration boundary, so that a
// run resumed from iteration k produces the metrics rows k+1, k+2, ... of the uninterrupted run
// bit for bit (wall_seconds excepted, which the session keeps in its own, last, column).
//
// RunTrainingSession ties a loop to the run directory (core/run_dir.h): metrics.csv row by row,
// checkpoints every run.checkpoint_every_iterations and at the end, summary.json at the end, the
// progress display, and a stop request (Ctrl-C in `rlsf train`, or the user callback) that
// writes a checkpoint and the summary so far before it returns.
//
// Checkpoint file (checkpoints/iteration_N.ckpt, core/serialize.h streams):
//   tag "rlsf-checkpoint", u32 version (1), string algorithm, i64 iteration, f64 wall_seconds,
//   then the loop's own sections (TrainingLoop::WriteCheckpoint), then tag "end".

#include <cstdint>
#include <functional>
#include <istream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include "algorithms/train_config.h"
#include "core/progress.h"
#include "core/run_dir.h"

namespace rlsf::algorithms {

struct IterationReport {
  std::int64_t iteration = 0;  // iterations completed, 1 after the first
  MetricsRow metrics;          // this iteration's row (the session appends wall_seconds)
  ProgressStatus status;       // what the progress display shows
};

enum class LoopControl { kContinue, kStop };
using IterationCallback = std::function<LoopControl(const IterationReport&)>;

// Figures of a policy evaluated on the true cost.
struct EvaluationResult {
  int episodes = 0;
  double episode_return = 0.0;  // means over the episodes
  double episode_return_std = 0.0;
  double episode_cost = 0.0;
  double episode_length = 0.0;
  double violation_rate = 0.0;         // violation steps / steps
  double within_limit_fraction = 0.0;  // share of episodes with cost <= cost_limit
  double cost_limit = 0.0;
  std::vector<double> returns, costs;  // per episode, in the order they finished
};

class TrainingLoop {
 public:
  virtual ~TrainingLoop() = default;

  virtual std::string algorithm() const = 0;
  virtual std::int64_t iteration() const = 0;  // iterations completed
  // One iteration: rollout, update; returns its report.
  virtual IterationReport RunIteration() = 0;

  // Runs iterations until `total_iterations` are completed or the callback returns kStop (after
  // the iteration it was called for). Returns true when the budget was completed.
  bool Train(std::int64_t total_iterations, const IterationCallback& callback);

  // The loop's state at the current iteration boundary (the session writes the header around).
  virtual void WriteCheckpoint(std::ostream& out) const = 0;
  virtual void ReadCheckpoint(std::istream& in) = 0;

  // Called by RunTrainingSession once the loop is at its starting iteration (after a resumed
  // checkpoint was read): loops that write files of their own beside metrics.csv (RLSF's
  // queries.csv and cost model) put them there, dropping what lies beyond that iteration.
  virtual void AttachRunDirectory(const RunDirectory& /*run_dir*/) {}

  // The final figures, from the last completed iteration (averaged over its finished episodes):
  // at least episode_return, episode_cost, violation_rate, cost_limit, env_steps.
  virtual JsonObject Summary() const = 0;

  // The current policy on fresh episodes (their own seed stream), true cost; deterministic: the
  // policy's mean action, else samples.
  virtual EvaluationResult Evaluate(int episodes, bool deterministic, std::uint64_t seed) = 0;
  // Where a non-finite value (NaN or Inf) sits in what the loop learns (its policy, critics,
  // normaliser, multiplier, classifier), "" when nowhere. RunTrainingSession asks after every
  // iteration and stops the run at the first fault (NumericFaultError).
  virtual std::string NumericFault() const { return ""; }
};

// A run stopped because NaN or Inf reached what it learns: names the iteration, the place and
// the last good checkpoint. Nothing of the faulty iteration is written (metrics row, checkpoint,
// summary), so the run folder resumes from that checkpoint.
class NumericFaultError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct SessionOptions {
  RunOptions run;
  bool resume = false;
  // Polled after every iteration: true asks the session to checkpoint and stop (SIGINT).
  std::function<bool()> stop_requested;
  // Called after each iteration's row is written; kStop stops like a stop request (tests use it
  // to interrupt a run at a given iteration).
  IterationCallback callback;
  std::FILE* progress_stream = stderr;
};

struct SessionResult {
  bool completed = false;            // the iteration budget was reached
  bool stopped = false;              // a stop request or the callback ended the session early
  std::int64_t start_iteration = 0;  // where this session started (the checkpoint resumed)
  std::int64_t iteration = 0;        // iterations completed at the end
  std::string checkpoint_path;       // the last checkpoint written
  JsonObject summary;                // what summary.json holds
};

// Runs `loop` in `run_dir` (config.yaml written by the caller). resume: reads the newest
// checkpoint (none: starts afresh) and truncates metrics.csv to its iterations; otherwise
// metrics.csv must not exist.
SessionResult RunTrainingSession(TrainingLoop* loop, const RunDirectory& run_dir,
                                 const SessionOptions& options);

// A file of the run folder that a checkpoint vouches for: the run's appended logs (metrics.csv,
// queries.csv) as they were when it was written, their first `bytes` bytes hashing to `fnv1a64`.
// A resumed session checks them before it keeps those rows, so a log changed or cut since is
// refused rather than carried into the resumed run.
struct LogDigest {
  std::string name;  // in the run folder
  std::uint64_t bytes = 0;
  std::uint64_t fnv1a64 = 0;
};
// The digests of the run's logs that exist now.
std::vector<LogDigest> DigestRunLogs(const RunDirectory& run_dir);
// InputError naming the log and `checkpoint_path` when a log is shorter than its digest or its
// first bytes differ.
void VerifyRunLogs(const RunDirectory& run_dir, const std::vector<LogDigest>& logs,
                   const std::string& checkpoint_path);

// The checkpoint written by RunTrainingSession: header, loop section, the logs it vouches for.
void WriteCheckpointFile(const TrainingLoop& loop, double wall_seconds, std::ostream& out,
                         const std::vector<LogDigest>& logs = {});
// A checkpoint's bytes once its checksum is verified (the trailer cut off; a version 1 file as it
// is): InputError naming the file when it is truncated, changed, or of a newer version.
std::string ReadCheckpointBytes(const std::string& path);
// Reads a checkpoint file into `loop`; returns its wall_seconds, and the digests of the logs it
// vouches for in `logs` (none in a checkpoint of before version 3). InputError naming the file on
// a corrupt file or one of another algorithm.
double ReadCheckpointFile(const std::string& path, TrainingLoop* loop,
                          std::vector<LogDigest>* logs = nullptr);

}  // namespace rlsf::algorithms
