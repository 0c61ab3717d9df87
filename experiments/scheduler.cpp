#include "experiments/scheduler.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "core/run_dir.h"
#include "core/timer.h"
#include "experiments/run_state.h"

extern char** environ;

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

const char* const kLogHeader = "== ";  // starts the line the sweep writes into a log at a launch

std::atomic<bool> sweep_stop_requested{false};
extern "C" void OnSweepStopSignal(int) {
  sweep_stop_requested.store(true);
  static const char kMessage[] =
      "\nrlsf sweep: stopping the runs in progress (each writes a checkpoint; again to abort)\n";
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
}

struct sigaction previous_int {};
struct sigaction previous_term {};

bool Blank(const std::string& line) {
  for (char c : line) {
    if (!std::isspace(static_cast<unsigned char>(c))) return false;
  }
  return true;
}

std::string NowText() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::tm local{};
  localtime_r(&now, &local);
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &local);
  return text;
}

// `program args...` (args[0] its name) with stdin from /dev/null and stdout, stderr appended to
// `log_path`; SIGINT and SIGTERM at their default actions (train installs its own handlers).
pid_t Spawn(const std::string& program, const std::vector<std::string>& args,
            const std::string& log_path) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults, none;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int status = posix_spawn(&pid, program.c_str(), &files, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attributes);
  if (status != 0) {
    throw std::runtime_error(
        fmt::format("cannot start {}: {}", ShellLine(args), std::strerror(status)));
  }
  return pid;
}

// The program as a log shows it (the symlink /proc/self/exe resolved).
std::string ProgramPath(const std::string& program) {
  std::error_code error;
  const fs::path path = fs::read_symlink(program, error);
  return error ? program : path.string();
}

// The last `count` non-empty lines a run wrote into its log (not the sweep's header lines).
std::vector<std::string> LastLines(const std::string& path, std::size_t count) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!Blank(line) && line.rfind(kLogHeader, 0) != 0) lines.push_back(line);
  }
  if (lines.size() > count) lines.erase(lines.begin(), lines.end() - static_cast<long>(count));
  return lines;
}

class Scheduler {
 public:
  Scheduler(const RunContext& context, const Ranks& ranks)
      : context_(context),
        runs_(*context.runs),
        prefix_(ranks.Prefix()),
        outcomes_(runs_.size(), kNotRun) {}

  // Runs `mine` (indices into the runs); returns the outcomes by run index.
  std::vector<int> Run(const std::vector<std::size_t>& mine) {
    total_ = mine.size();
    std::vector<std::size_t> pending = mine;
    while (!pending.empty() || !running_.empty()) {
      if (sweep_stop_requested.load() && !forwarded_) {
        // Each run writes a checkpoint and exits 130; the runs not started stay as they are.
        for (const Running& r : running_) ::kill(r.pid, SIGTERM);
        forwarded_ = true;
      }
      if (forwarded_) pending.clear();
      // In order, the first runs whose references have finished; a run whose reference failed
      // fails too.
      for (auto it = pending.begin();
           it != pending.end() && running_.size() < static_cast<std::size_t>(context_.jobs);) {
        std::string blocked_by;
        if (Waiting(*it, pending, &blocked_by)) {
          ++it;
          continue;
        }
        if (blocked_by.empty()) {
          Start(*it);
        } else {
          Fail(*it, "it needs " + blocked_by + ", which did not finish");
        }
        it = pending.erase(it);
      }
      if (!ReapFinished() && !running_.empty()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    return outcomes_;
  }

 private:
  struct Running {
    std::size_t run;
    pid_t pid;
    Stopwatch clock;
  };

  // The run of `cell` and `seed`.
  std::size_t RunOf(std::size_t cell, std::uint64_t seed) const {
    for (std::size_t q = 0; q < runs_.size(); ++q) {
      if (runs_[q].cell == cell && runs_[q].seed == seed) return q;
    }
    return runs_.size();
  }

  // True while a run that `r` refers to is pending or running; otherwise `blocked_by` names the
  // first one that neither finished nor will (empty: `r` can start).
  bool Waiting(std::size_t r, const std::vector<std::size_t>& pending, std::string* blocked_by) {
    const SweepSpec& spec = *context_.spec;
    const std::vector<Cell>& cells = *context_.cells;
    const Cell& cell = cells[runs_[r].cell];
    for (const std::string& name : CellNeeds(spec, cell)) {
      const std::size_t q = RunOf(ReferencedCell(spec, cells, cell, name), runs_[r].seed);
      if (q < runs_.size() && Classify(RunPath(q)) == RunState::kDone) continue;
      const bool queued = std::find(pending.begin(), pending.end(), q) != pending.end();
      const bool running = std::any_of(running_.begin(), running_.end(),
                                       [q](const Running& x) { return x.run == q; });
      if (queued || running) return true;
      *blocked_by = q < runs_.size() ? runs_[q].name : name;
      return false;
    }
    return false;
  }

  std::string Counts() const {
    return fmt::format("[{}/{} done, {} running, {} failed]", finished_, total_, running_.size(),
                       failed_);
  }
  std::string RunPath(std::size_t r) const { return context_.out + "/" + runs_[r].name; }

  // A run that cannot be started (a folder that cannot be removed or created, no process) fails
  // alone; the others go on.
  void Start(std::size_t r) {
    try {
      Launch(r);
    } catch (const std::exception& e) {
      Fail(r, e.what());
    }
  }

  void Launch(std::size_t r) {
    const RunSpec& run = runs_[r];
    const std::string run_path = RunPath(r);
    const RunState state = Classify(run_path);
    std::string what = "new run";
    if (state == RunState::kRestart) {
      fs::remove_all(run_path);
      what = "restart: no checkpoint to resume from";
    } else if (state == RunState::kResume) {
      what = fmt::format("resume from iteration {}",
                         *RunDirectory::OpenExisting(run_path, "run").LatestCheckpointIteration());
    }
    fs::create_directories(fs::path(run_path).parent_path());
    const Cell& cell = (*context_.cells)[run.cell];
    const References references =
        FolderReferences(*context_.spec, *context_.cells, cell, run.seed, context_.out);
    const std::vector<std::string> args = TrainArguments(
        *context_.spec, cell, run.seed, run_path, state == RunState::kResume, "rlsf", &references);
    {
      std::ofstream log(run_path + ".log", std::ios::app);
      std::vector<std::string> shown = args;
      shown[0] = ProgramPath(context_.program);
      log << kLogHeader << NowText() << " rlsf sweep: " << what << ": " << ShellLine(shown) << "\n";
    }
    running_.push_back({r, Spawn(context_.program, args, run_path + ".log"), Stopwatch()});
    fmt::print(stderr, "{}started {} ({}) {}\n", prefix_, run.name, what, Counts());
  }

  // True when some run ended.
  bool ReapFinished() {
    bool reaped = false;
    for (std::size_t i = 0; i < running_.size();) {
      int status = 0;
      const pid_t pid = ::waitpid(running_[i].pid, &status, WNOHANG);
      if (pid == 0 || (pid < 0 && errno == EINTR)) {
        ++i;
        continue;
      }
      const Running done = running_[i];
      running_.erase(running_.begin() + static_cast<long>(i));
      if (pid < 0) {
        Fail(done.run, std::string("lost track of its process: ") + std::strerror(errno));
      } else {
        Ended(done, status);
      }
      reaped = true;
    }
    return reaped;
  }

  void Ended(const Running& done, int status) {
    const RunSpec& run = runs_[done.run];
    const bool exited = WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -1;
    if (exited && code == 0 && FinishedSummary(RunPath(done.run))) {
      outcomes_[done.run] = kOk;
      ++finished_;
      fmt::print(stderr, "{}finished {}: ok in {:.1f} s {}\n", prefix_, run.name,
                 done.clock.ElapsedSeconds(), Counts());
      return;
    }
    const std::string how =
        exited ? fmt::format("exit status {}", code) : fmt::format("signal {}", WTERMSIG(status));
    if ((forwarded_ || sweep_stop_requested.load()) && (code == 130 || !exited)) {
      outcomes_[done.run] = kInterrupted;
      fmt::print(stderr, "{}stopped {} ({}) {}\n", prefix_, run.name, how, Counts());
      return;
    }
    Fail(done.run, how);
  }

  void Fail(std::size_t r, const std::string& how) {
    outcomes_[r] = kFailed;
    ++finished_;
    ++failed_;
    const std::string log = RunPath(r) + ".log";
    std::string report = fmt::format("{}FAILED {} ({}) {}\n  log: {}, last lines:\n", prefix_,
                                     runs_[r].name, how, Counts(), log);
    for (const std::string& line : LastLines(log, 5)) report += "    " + line + "\n";
    fmt::print(stderr, "{}", report);
  }

  const RunContext& context_;
  const std::vector<RunSpec>& runs_;
  const std::string prefix_;
  std::vector<int> outcomes_;
  std::vector<Running> running_;
  std::size_t total_ = 0, finished_ = 0, failed_ = 0;
  bool forwarded_ = false;
};

}  // namespace

StopSignals::StopSignals() {
  sweep_stop_requested.store(false);
  struct sigaction action {};
  action.sa_handler = OnSweepStopSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &action, &previous_int);
  sigaction(SIGTERM, &action, &previous_term);
}

StopSignals::~StopSignals() {
  sigaction(SIGINT, &previous_int, nullptr);
  sigaction(SIGTERM, &previous_term, nullptr);
}

bool StopRequested() { return sweep_stop_requested.load(); }

std::vector<int> RunScheduled(const RunContext& context, const Ranks& ranks,
                              const std::vector<std::size_t>& mine) {
  return Scheduler(context, ranks).Run(mine);
}

}  // namespace rlsf::experiments
