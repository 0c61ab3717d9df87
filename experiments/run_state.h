#pragma once
// The state of a sweep's run folders: which runs are finished, which can resume from a checkpoint,
// which must start again; the check that a run folder holds the configuration this sweep gives it;
// and the lock that keeps a second sweep out of a sweep folder.

#include <optional>
#include <string>

#include "experiments/sweep_spec.h"

namespace rlsf::experiments {

enum class RunState { kDone, kResume, kRestart, kNew };

// A JSON file; InputError naming it when unreadable or not JSON.
OrderedJson ReadJsonFile(const std::string& path);

// summary.json of a finished run (its "finished" is true), or nothing (absent, unfinished,
// unreadable: a half-written run is never counted).
std::optional<OrderedJson> FinishedSummary(const std::string& run_path);

// kDone: finished; kResume: a run folder with a checkpoint; kRestart: any other folder (removed
// before the run starts again); kNew: nothing there.
RunState Classify(const std::string& run_path);
const char* StateName(RunState state);

// The references of `cell`'s run of `seed` in the sweep folder `out`: the run folders of the
// experiments it names (absolute), and numbers of their summary.json (InputError when that run has
// not finished or its summary has no such number).
References FolderReferences(const SweepSpec& spec, const std::vector<Cell>& cells, const Cell& cell,
                            std::uint64_t seed, const std::string& out);

// The configuration a run folder holds must be the one this sweep would give it (the base config
// file may have changed since the sweep started): InputError naming the keys that differ.
void CheckRunConfig(const SweepSpec& spec, const std::vector<Cell>& cells, const Cell& cell,
                    const RunSpec& run, const std::string& out);

// Held by the sweep and inherited by the runs it starts (no close-on-exec), so that a second
// sweep into the same folder is refused while either is still at work (an OS lock: it dies with
// its processes).
class SweepLock {
 public:
  explicit SweepLock(const std::string& out);
  ~SweepLock();
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace rlsf::experiments
