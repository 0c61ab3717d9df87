#pragma once
// Running a sweep's runs: each one a child process of the trainer program (`rlsf train`), at most
// `jobs` at a time, every start and end reported on stderr; a run that fails is reported with the
// last lines of its log and the others go on. The first SIGINT or SIGTERM (StopSignals) forwards
// a SIGTERM to the runs in progress, each of which writes a checkpoint and exits 130; the runs not
// started stay as they are, so that rerunning the sweep resumes it.

#include <string>
#include <vector>

#include "experiments/ranks.h"
#include "experiments/sweep_spec.h"

namespace rlsf::experiments {

// Outcomes of this invocation; ranks combine them with a maximum, so the order matters.
enum Outcome : int { kNotRun = 0, kOk = 1, kInterrupted = 2, kFailed = 3 };

// While alive: the first SIGINT / SIGTERM asks the sweep to stop (StopRequested()), a second ends
// the process (the handler resets itself).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
};
bool StopRequested();

struct RunContext {
  const SweepSpec* spec = nullptr;
  const std::vector<Cell>* cells = nullptr;
  const std::vector<RunSpec>* runs = nullptr;
  std::string out;
  int jobs = 1;
  std::string program = "/proc/self/exe";  // the trainer (SweepRequest::trainer_program)
  std::string earlier_results;             // SweepRequest::earlier_results
};

// Runs `mine` (indices into *context.runs); returns the outcomes by run index (kNotRun for the
// others).
std::vector<int> RunScheduled(const RunContext& context, const Ranks& ranks,
                              const std::vector<std::size_t>& mine);

}  // namespace rlsf::experiments
