// The states of a sweep's run folders (new, finished, resumable, to restart), the check that a run
// folder holds the sweep's configuration, and the sweep folder's lock.

#include "experiments/run_state.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "algorithms/trainers.h"
#include "core/error.h"
#include "core/run_dir.h"

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kBase =
    std::string(RLSF_SOURCE_DIR) + "/configs/pendulum_constrained_ppo_lag.yaml";

std::string Fresh(const std::string& name) {
  const fs::path path =
      fs::temp_directory_path() / ("rlsf_run_state_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(path);
  return path.string();
}

TEST(Classify, NewFinishedResumableOrRestart) {
  const std::string run = Fresh("classify");
  EXPECT_EQ(Classify(run), RunState::kNew);
  const RunDirectory dir = RunDirectory::CreateNew(run);
  dir.WriteConfig("seed: 1\n");
  EXPECT_EQ(Classify(run), RunState::kRestart);  // no checkpoint to resume from
  dir.WriteCheckpoint(
      3, [](std::ostream& out) { out << "x"; }, 1);
  EXPECT_EQ(Classify(run), RunState::kResume);
  // A summary that is not final (written on interrupt), or half-written, never counts.
  std::ofstream(run + "/summary.json") << "{\"finished\": false}";
  EXPECT_EQ(Classify(run), RunState::kResume);
  EXPECT_FALSE(FinishedSummary(run));
  std::ofstream(run + "/summary.json") << "{\"finished\": tr";
  EXPECT_FALSE(FinishedSummary(run));
  std::ofstream(run + "/summary.json") << "{\"finished\": true, \"episode_return\": 2.5}";
  EXPECT_EQ(Classify(run), RunState::kDone);
  ASSERT_TRUE(FinishedSummary(run));
  EXPECT_EQ((*FinishedSummary(run))["episode_return"].get<double>(), 2.5);
  EXPECT_STREQ(StateName(RunState::kResume), "resume");
  fs::remove_all(run);
  // A stray file or a folder without config.yaml: start again.
  fs::create_directories(run);
  EXPECT_EQ(Classify(run), RunState::kRestart);
  fs::remove_all(run);
}

TEST(CheckRunConfig, ARunFolderFromAnotherConfigIsRefusedNamingTheKey) {
  SweepSpec spec;
  spec.config_path = kBase;
  spec.grid = {{"update.clip_ratio", {"0.1"}, "--grid"}};
  const std::vector<Cell> cells = Cells(spec);
  const std::vector<RunSpec> runs = Runs(spec, cells);
  const std::string out = Fresh("config");
  const RunDirectory dir = RunDirectory::CreateNew(out + "/" + runs[0].name);
  const algorithms::ConfiguredTrainer same =
      algorithms::ConfigureTrainer(RunSource(spec, cells[0], runs[0].seed));
  dir.WriteConfig(same.ResolvedYaml());
  EXPECT_NO_THROW(CheckRunConfig(spec, cells, cells[0], runs[0], out));
  SweepSpec changed = spec;
  changed.grid[0].values = {"0.3"};
  const std::vector<Cell> changed_cells = Cells(changed);
  // The folder of the changed cell's run, holding the old config.
  const std::vector<RunSpec> changed_runs = Runs(changed, changed_cells);
  fs::create_directories(fs::path(out + "/" + changed_runs[0].name).parent_path());
  fs::rename(out + "/" + runs[0].name, out + "/" + changed_runs[0].name);
  try {
    CheckRunConfig(changed, changed_cells, changed_cells[0], changed_runs[0], out);
    ADD_FAILURE() << "another clip ratio accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("update.clip_ratio"), std::string::npos) << e.what();
  }
  fs::remove_all(out);
}

TEST(CheckRunConfig, ResultsNeutralKeysMayDifferButNotTheBudget) {
  SweepSpec spec;
  spec.config_path = kBase;
  spec.overrides = {{"threads=1", "--set"}, {"run.iterations=4", "--set"}};
  const std::vector<Cell> cells = Cells(spec);
  const std::vector<RunSpec> runs = Runs(spec, cells);
  const std::string out = Fresh("neutral");
  const RunDirectory dir = RunDirectory::CreateNew(out + "/" + runs[0].name);
  const algorithms::ConfiguredTrainer stored =
      algorithms::ConfigureTrainer(RunSource(spec, cells[0], runs[0].seed));
  dir.WriteConfig(stored.ResolvedYaml());
  // Another thread count and other checkpoints: the run goes on with its own config.yaml.
  SweepSpec neutral = spec;
  neutral.overrides = {{"threads=auto", "--set"},
                       {"run.iterations=4", "--set"},
                       {"run.keep_checkpoints=7", "--set"}};
  EXPECT_NO_THROW(CheckRunConfig(neutral, Cells(neutral), Cells(neutral)[0], runs[0], out));
  // Another budget: refused, naming it.
  SweepSpec longer = spec;
  longer.overrides = {{"threads=1", "--set"}, {"run.iterations=8", "--set"}};
  try {
    CheckRunConfig(longer, Cells(longer), Cells(longer)[0], runs[0], out);
    ADD_FAILURE() << "another budget accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run.iterations"), std::string::npos) << e.what();
  }
  fs::remove_all(out);
}

TEST(SweepLock, ASecondHolderIsRefusedUntilTheFirstEnds) {
  const std::string out = Fresh("lock");
  fs::create_directories(out);
  {
    const SweepLock lock(out);
    // Another process (a lock is per open file; a child of this process opens its own).
    const pid_t child = ::fork();
    if (child == 0) {
      try {
        const SweepLock second(out);
        ::_exit(0);
      } catch (const InputError&) {
        ::_exit(7);
      }
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    EXPECT_EQ(WEXITSTATUS(status), 7);
  }
  EXPECT_NO_THROW(SweepLock{out});
  fs::remove_all(out);
}

}  // namespace
}  // namespace rlsf::experiments
