#include "experiments/sweep.h"

#include <fmt/format.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>

#include "core/error.h"
#include "core/io.h"
#include "core/thread_pool.h"
#include "experiments/paper_table.h"
#include "experiments/ranks.h"
#include "experiments/results.h"
#include "experiments/run_state.h"
#include "experiments/scheduler.h"

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

struct Prepared {
  SweepSpec spec;
  std::vector<Cell> cells;
  std::vector<RunSpec> runs;
  std::vector<RunState> states;  // on rank 0
};

// What the scheduler and the results writers work on.
RunContext ContextOf(const Prepared& p, const SweepRequest& request) {
  return RunContext{&p.spec,
                    &p.cells,
                    &p.runs,
                    request.out,
                    request.jobs,
                    request.trainer_program,
                    request.earlier_results};
}

// Everything that can refuse the sweep, before anything is written; then (not for --dry-run) the
// folder, its lock and sweep.json.
void Prepare(const SweepRequest& request, bool root, Prepared* p, std::optional<SweepLock>* lock) {
  p->spec = BuildSpec(request);
  p->cells = Cells(p->spec);
  p->runs = Runs(p->spec, p->cells);
  ValidateCells(p->spec, p->cells);
  if (!request.earlier_results.empty()) {
    if (p->spec.table != "paper") {
      throw InputError("--earlier-results", request.earlier_results,
                       "a sweep with `table: paper` (this one writes the grid table)");
    }
    ReadPaperTableCsv(request.earlier_results);  // refused now, before anything is written
  }
  if (!root) return;
  const std::string& out = request.out;
  const OrderedJson given = SpecJson(p->spec, p->cells, p->runs);
  std::error_code error;
  const bool exists = fs::exists(out, error);
  if (exists && !fs::is_directory(out, error)) {
    throw InputError("--out", out, "a folder for the sweep (it is a file)");
  }
  const bool resumed = exists && fs::exists(out + "/sweep.json", error);
  if (request.report && !exists) {
    throw InputError("--out", out, "the folder of a sweep (--report reads its runs)");
  }
  if (exists && !resumed && !fs::is_empty(out, error) && !request.report) {
    throw InputError("--out", out,
                     "a new folder, or the folder of this sweep (with sweep.json); it holds other "
                     "files (nothing was changed)");
  }
  if (resumed) {
    try {
      VerifyFileChecksum(out + "/sweep.json", {kSweepConfigFormat});
      CheckSameSweep(out, ReadJsonFile(out + "/sweep.json"), given);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(out + "/sweep.json", "unexpected content",
                       std::string("the file rlsf sweep wrote (") + e.what() + ")");
    }
  }
  if (!request.dry_run && !request.report) {
    if (!exists) {
      fs::create_directories(out, error);
      if (error)
        throw InputError("--out", out, "a folder that can be created (" + error.message() + ")");
    }
    lock->emplace(out);
  }
  for (const RunSpec& run : p->runs) {
    CheckRunConfig(p->spec, p->cells, p->cells[run.cell], run, out);
    p->states.push_back(Classify(out + "/" + run.name));
  }
  if (!request.dry_run && !request.report && !resumed) {
    WriteFileWithChecksum(out + "/sweep.json", kSweepConfigFormat,
                          [&](std::ostream& o) { o << given.dump(2) << "\n"; });
  }
}

// Run i belongs to rank i % R; in a sweep whose experiments refer to each other, the runs of seed
// s to rank s % R, so that a run and what it refers to share a rank.
int RankOf(const Prepared& p, std::size_t run, int ranks) {
  bool references = false;
  for (const Cell& cell : p.cells) references = references || !CellNeeds(p.spec, cell).empty();
  const std::size_t key = references ? static_cast<std::size_t>(p.runs[run].seed) : run;
  return static_cast<int>(key % static_cast<std::size_t>(ranks));
}

void PrintPlan(const Prepared& p, const SweepRequest& request) {
  for (std::size_t r = 0; r < p.runs.size(); ++r) {
    const RunSpec& run = p.runs[r];
    const std::string run_path = request.out + "/" + run.name;
    std::string command;
    if (p.states[r] != RunState::kDone) {
      command = ShellLine(TrainArguments(p.spec, p.cells[run.cell], run.seed, run_path,
                                         p.states[r] == RunState::kResume));
    }
    fmt::print("{}  {}  {}\n", run.name, StateName(p.states[r]), command);
  }
}

}  // namespace

int RunSweep(const SweepRequest& request) {
  const Ranks ranks(request.mpi);
  Prepared p;
  std::optional<SweepLock> lock;
  // A refusal on any rank stops every rank; each rank with an error reports it unless rank 0
  // reports one too (the same one, as a rule: every rank resolves the same files).
  std::exception_ptr refusal;
  try {
    Prepare(request, ranks.root(), &p, &lock);
  } catch (const std::exception&) {
    refusal = std::current_exception();
  }
  std::vector<int> refused(static_cast<std::size_t>(ranks.size()), 0);
  refused[static_cast<std::size_t>(ranks.rank())] = refusal ? 1 : 0;
  ranks.MaxInPlace(&refused);
  if (std::find(refused.begin(), refused.end(), 1) != refused.end()) {
    if (refusal && (ranks.root() || refused[0] == 0)) std::rethrow_exception(refusal);
    return 2;
  }
  if (request.dry_run) {
    if (ranks.root()) PrintPlan(p, request);
    return 0;
  }
  if (request.report) {
    if (!ranks.root()) return 0;
    const RunContext context = ContextOf(p, request);
    const ResultCounts counts =
        WriteResults(context, std::vector<int>(p.runs.size(), static_cast<int>(kNotRun)));
    fmt::print(
        "sweep: report of {} runs: {} finished, {} not (yet); results in {}/results.csv and "
        "{}/results.md\n",
        p.runs.size(), counts.ok, counts.incomplete + counts.failed, request.out, request.out);
    return 0;
  }

  const StopSignals signals;
  std::signal(SIGCHLD, SIG_DFL);  // an inherited SIG_IGN would reap the runs before waitpid
  // `threads: auto` in a run means the cores divided among the jobs (unless the caller says).
  if (std::getenv(ThreadPool::kAutoThreadsVariable) == nullptr) {
    const int share = std::max(1, ThreadPool::DefaultThreadCount() / std::max(1, request.jobs));
    ::setenv(ThreadPool::kAutoThreadsVariable, std::to_string(share).c_str(), 1);
  }
  RunContext context = ContextOf(p, request);
  if (ranks.root()) {
    const auto count = [&](RunState s) { return std::count(p.states.begin(), p.states.end(), s); };
    fmt::print(stderr,
               "sweep: {} runs ({} cells x {} seeds) in {}: {} finished already, {} to resume, {} "
               "to restart, {} new; {} at a time{}, threads: auto = {} each\n",
               p.runs.size(), p.cells.size(), p.spec.seeds, request.out, count(RunState::kDone),
               count(RunState::kResume), count(RunState::kRestart), count(RunState::kNew),
               request.jobs,
               ranks.size() > 1 ? fmt::format(" on each of {} ranks", ranks.size()) : "",
               ThreadPool::AutoThreadCount());
  }
  std::vector<int> outcomes(p.runs.size(), kNotRun);
  int interrupted = 0;
  try {
    // The runs finished already are skipped.
    std::vector<std::size_t> mine;
    for (std::size_t r = 0; r < p.runs.size(); ++r) {
      if (RankOf(p, r, ranks.size()) != ranks.rank()) continue;
      if (Classify(request.out + "/" + p.runs[r].name) != RunState::kDone) mine.push_back(r);
    }
    outcomes = RunScheduled(context, ranks, mine);
  } catch (const std::exception& e) {
    // Never leave the other ranks waiting below: this rank's unfinished runs count as failed.
    fmt::print(stderr, "{}failed: {}\n", ranks.Prefix(), e.what());
    for (std::size_t r = 0; r < p.runs.size(); ++r) {
      if (outcomes[r] == kNotRun && RankOf(p, r, ranks.size()) == ranks.rank()) {
        outcomes[r] = kFailed;
      }
    }
  }
  interrupted = StopRequested() ? 1 : 0;
  outcomes.push_back(interrupted);
  ranks.MaxInPlace(&outcomes);
  interrupted = outcomes.back();
  outcomes.pop_back();

  int code = 0;
  if (ranks.root()) {
    try {
      const ResultCounts counts = WriteResults(context, outcomes);
      fmt::print(
          "sweep: {} runs: {} ok, {} failed, {} incomplete; results in {}/results.csv and "
          "{}/results.md\n",
          p.runs.size(), counts.ok, counts.failed, counts.incomplete, request.out, request.out);
      for (const std::string& run : counts.failed_runs) {
        fmt::print(stderr, "sweep: failed: {}/{} (log {}/{}.log)\n", request.out, run, request.out,
                   run);
      }
      if (interrupted) {
        fmt::print(stderr, "sweep: interrupted; rerun the same command to continue\n");
        code = 130;
      } else if (counts.failed > 0 || counts.incomplete > 0) {
        code = 1;
      }
    } catch (const std::exception& e) {
      fmt::print(stderr, "rlsf: failed: writing the results: {}\n", e.what());
      code = 1;
    }
  }
  return ranks.Broadcast(code);
}

}  // namespace rlsf::experiments
