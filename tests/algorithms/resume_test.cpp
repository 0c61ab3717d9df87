// Resume is bit-exact: a run interrupted at iteration k and resumed produces the metrics of the
// uninterrupted run with the same seed, every column but wall_seconds, digit for digit; for each
// update form, each multiplier rule, and episodes in progress at the checkpoint.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "algorithms/ppo_lagrangian.h"
#include "core/error.h"
#include "core/run_dir.h"
#include "solvers/minimizer.h"
#include "tests/algorithms/train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;
using test_util::ReadMetrics;
using test_util::TrainInto;

bool Available(const std::string& solver) { return solvers::CreateMinimizer(solver)->available(); }

// Small and quick, with episodes (horizon 200) cut by every iteration boundary (300 steps).
std::vector<std::string> SmallRun(std::vector<std::string> extra) {
  std::vector<std::string> overrides = {"env.num_envs=2",
                                        "env.steps_per_env=300",
                                        "run.iterations=6",
                                        "run.checkpoint_every_iterations=2",
                                        "policy.hidden_sizes=[16, 16]",
                                        "critic.hidden_sizes=[16, 16]",
                                        "update.actor.minibatch_size=100",
                                        "update.critic.minibatch_size=100"};
  overrides.insert(overrides.end(), extra.begin(), extra.end());
  return overrides;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void ExpectSameMetrics(const std::string& a_path, const std::string& b_path,
                       const std::string& what) {
  auto a = ReadMetrics(a_path);
  auto b = ReadMetrics(b_path);
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_TRUE(a.count("wall_seconds")) << what;
  a.erase("wall_seconds");
  b.erase("wall_seconds");
  for (const auto& [column, cells] : a) {
    ASSERT_TRUE(b.count(column)) << what << ": " << column;
    EXPECT_EQ(cells, b.at(column)) << what << ": column " << column;
  }
  EXPECT_EQ(a.at("iteration").size(), 6u) << what;
  // RLSF's own files: what was asked, and the learnt cost.
  const std::string a_dir = std::filesystem::path(a_path).parent_path().string();
  const std::string b_dir = std::filesystem::path(b_path).parent_path().string();
  for (const char* file : {"queries.csv", "cost_model.bin"}) {
    ASSERT_EQ(std::filesystem::exists(a_dir + "/" + file),
              std::filesystem::exists(b_dir + "/" + file))
        << what << ": " << file;
    if (!std::filesystem::exists(a_dir + "/" + file)) continue;
    EXPECT_EQ(ReadFile(a_dir + "/" + file), ReadFile(b_dir + "/" + file)) << what << ": " << file;
  }
}

struct ResumeCase {
  std::string name;
  std::string config;
  std::vector<std::string> overrides;
  std::string required_solver;  // skipped when not built in
};

// gtest prints a parameter by its bytes unless told otherwise.
void PrintTo(const ResumeCase& c, std::ostream* out) { *out << c.name; }

class ResumeTest : public ::testing::TestWithParam<ResumeCase> {};

TEST_P(ResumeTest, InterruptedAndResumedRunHasTheSameMetrics) {
  const ResumeCase& c = GetParam();
  if (!c.required_solver.empty() && !Available(c.required_solver)) {
    GTEST_SKIP() << c.required_solver << " is not built in";
  }
  const ConfiguredTrainer trainer = Configure(ConfigPath(c.config), SmallRun(c.overrides));

  const std::string whole = FreshFolder(c.name + "_whole");
  const SessionResult a = TrainInto(whole, trainer);
  ASSERT_TRUE(a.completed);

  // Interrupted after iteration 3 (between two checkpoints: the stop writes its own), resumed.
  const std::string split = FreshFolder(c.name + "_split");
  const SessionResult b1 = TrainInto(split, trainer, false, [](const IterationReport& r) {
    return r.iteration == 3 ? LoopControl::kStop : LoopControl::kContinue;
  });
  EXPECT_FALSE(b1.completed);
  EXPECT_TRUE(b1.stopped);
  EXPECT_EQ(b1.iteration, 3);
  EXPECT_EQ(ReadMetrics(split + "/metrics.csv").at("iteration").size(), 3u);
  const SessionResult b2 = TrainInto(split, trainer, true);
  EXPECT_TRUE(b2.completed);
  EXPECT_EQ(b2.start_iteration, 3);
  ExpectSameMetrics(whole + "/metrics.csv", split + "/metrics.csv", c.name + " (stop at 3)");

  // A crash after iteration 5 whose last checkpoint is 4: the resumed run drops row 5 and
  // writes it again, identically.
  const std::string crash = FreshFolder(c.name + "_crash");
  TrainInto(crash, trainer, false, [](const IterationReport& r) {
    return r.iteration == 5 ? LoopControl::kStop : LoopControl::kContinue;
  });
  const RunDirectory crash_dir = RunDirectory::OpenExisting(crash);
  std::filesystem::remove(crash_dir.CheckpointPath(5));
  ASSERT_EQ(crash_dir.LatestCheckpointIteration().value(), 4);
  std::ofstream(crash_dir.metrics_path(), std::ios::app) << "6,torn";  // a half-written row
  const SessionResult c2 = TrainInto(crash, trainer, true);
  EXPECT_EQ(c2.start_iteration, 4);
  ExpectSameMetrics(whole + "/metrics.csv", crash + "/metrics.csv", c.name + " (crash at 5)");

  for (const std::string& dir : {whole, split, crash}) std::filesystem::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(
    Forms, ResumeTest,
    ::testing::Values(
        ResumeCase{
            "ppo_minibatch_adam", "pendulum_ppo.yaml", {"env.name=pendulum_constrained"}, ""},
        ResumeCase{"lagrangian_ascent", "pendulum_constrained_ppo_lag.yaml", {}, ""},
        ResumeCase{"random_policy", "pendulum_constrained_ppo_lag.yaml", {"algorithm=random"}, ""},
        ResumeCase{"good_bad_simkc",
                   "pendulum_constrained_ppo_lag.yaml",
                   {"algorithm=simkc", "good_bad.min_good=-1100", "good_bad.max_bad=-1300",
                    "good_bad.start_bad_episodes=1", "good_bad.classifier.hidden_sizes=[8]",
                    "good_bad.classifier.steps=5", "good_bad.classifier.minibatch_size=64"},
                   ""},
        ResumeCase{"good_bad_sdm",
                   "pendulum_constrained_ppo_lag.yaml",
                   {"algorithm=sdm", "good_bad.start_bad_episodes=1",
                    "good_bad.classifier.hidden_sizes=[8]", "good_bad.classifier.steps=5",
                    "good_bad.classifier.minibatch_size=64"},
                   ""},
        ResumeCase{"lagrangian_pid_two_threads",
                   "pendulum_constrained_ppo_lag.yaml",
                   {"multiplier.rule=pid", "threads=2"},
                   ""},
        ResumeCase{"lagrangian_softplus_full_batch",
                   "pendulum_constrained_ppo_lag.yaml",
                   {"multiplier.rule=softplus-adam", "update.actor.minibatch_size=0",
                    "update.actor.epochs=20", "update.critic.minibatch_size=0",
                    "update.critic.epochs=20", "update.target_kl=0.01",
                    "update.entropy=sample-estimate", "update.entropy_coefficient=0.001"},
                   ""},
        ResumeCase{"lagrangian_lbfgs",
                   "pendulum_constrained_ppo_lag.yaml",
                   {"update.solver=nlopt-lbfgs", "update.solver_options.max_iterations=10"},
                   "nlopt-lbfgs"},
        ResumeCase{"lagrangian_trust_region_ipopt",
                   "pendulum_constrained_ppo_lag.yaml",
                   {"update.solver=ipopt", "update.solver_options.max_iterations=10"},
                   "ipopt"},
        // RLSF: buffers, SimHash counts, Adam's moments, evaluator streams and the
        // trajectories in progress are all in the checkpoint; queries.csv and the cost model
        // come out the same too.
        ResumeCase{"rlsf_novelty_adam",
                   "pendulum_constrained_rlsf.yaml",
                   {"classifier.steps=20", "classifier.minibatch_size=256"},
                   ""},
        ResumeCase{
            "rlsf_random_noisy_ensemble_two_threads",
            "pendulum_constrained_rlsf.yaml",
            {"classifier.steps=20", "classifier.minibatch_size=256", "queries.selector=random",
             "queries.schedule=decreasing", "queries.total_trajectories=6",
             "feedback.evaluator=noisy_oracle", "feedback.false_positive_rate=0.1",
             "feedback.false_negative_rate=0.1", "cost_model.ensemble_size=2", "threads=2"},
            ""},
        ResumeCase{
            "rlsf_adaptive_bonus",
            "pendulum_constrained_rlsf.yaml",
            {"classifier.steps=20", "classifier.minibatch_size=256",
             "constraint.adaptive_bonus.query_share=0.2", "constraint.adaptive_bonus.min_labels=1"},
            ""},
        // A guard so low that it trips at once: the switch is in the checkpoint.
        ResumeCase{"rlsf_collapse_guard",
                   "pendulum_constrained_rlsf.yaml",
                   {"classifier.steps=20", "classifier.minibatch_size=256",
                    "classifier.collapse_guard=0.01"},
                   ""},
        ResumeCase{"rlsf_disagreement_mle_lbfgs",
                   "pendulum_constrained_rlsf.yaml",
                   {"classifier.steps=10", "classifier.solver=nlopt-lbfgs", "classifier.loss=mle",
                    "queries.selector=disagreement", "queries.schedule=uniform",
                    "queries.total_trajectories=4", "cost_model.ensemble_size=2",
                    "cost_model.hidden_sizes=[8]"},
                   "nlopt-lbfgs"}),
    [](const ::testing::TestParamInfo<ResumeCase>& param_info) { return param_info.param.name; });

TEST(ResumeTest, CheckpointOfAnotherRunIsRefused) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"), SmallRun({"run.iterations=1"}));
  const std::string dir = FreshFolder("other_run");
  TrainInto(dir, trainer);
  const RunDirectory run_dir = RunDirectory::OpenExisting(dir);
  // Another algorithm.
  const ConfiguredTrainer ppo =
      Configure(ConfigPath("pendulum_ppo.yaml"), SmallRun({"env.name=pendulum_constrained"}));
  auto ppo_loop = ppo.trainer->MakeLoop();
  EXPECT_THROW(ReadCheckpointFile(run_dir.CheckpointPath(1), ppo_loop.get()), InputError);
  // Another number of envs.
  const ConfiguredTrainer wider = Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"),
                                            SmallRun({"run.iterations=1", "env.num_envs=3"}));
  auto wider_loop = wider.trainer->MakeLoop();
  EXPECT_THROW(ReadCheckpointFile(run_dir.CheckpointPath(1), wider_loop.get()), InputError);
  // A truncated file.
  const std::string path = run_dir.CheckpointPath(1);
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size / 2);
  auto loop = trainer.trainer->MakeLoop();
  EXPECT_THROW(ReadCheckpointFile(path, loop.get()), InputError);
  std::filesystem::remove_all(dir);
}

// A checkpoint proves its integrity: each of its bytes flipped in turn is refused by its checksum
// with an error naming the file (ReadCheckpointBytes, what every reader of a checkpoint starts
// with); 900 of them also by the whole read into a loop (every byte of the first and last 256,
// and 400 spread over the rest); the run's own file still loads; a file of a newer format version
// is refused naming the version.
TEST(ResumeTest, AFlippedByteAnywhereInACheckpointIsRefused) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                SmallRun({"run.iterations=1", "classifier.steps=5", "env.steps_per_env=64"}));
  const std::string dir = FreshFolder("flipped_checkpoint");
  TrainInto(dir, trainer);
  const std::string path = RunDirectory::OpenExisting(dir).CheckpointPath(1);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  ASSERT_GT(bytes.size(), 1024u);
  std::vector<std::size_t> positions;
  for (std::size_t i = 0; i < 256; ++i) {
    positions.push_back(i);
    positions.push_back(bytes.size() - 1 - i);
  }
  for (std::size_t k = 0; k < 400; ++k) positions.push_back(256 + k * (bytes.size() - 512) / 400);
  const std::string flipped = dir + "/flipped.ckpt";
  int accepted = 0;
  std::ofstream(flipped, std::ios::binary | std::ios::trunc) << bytes;
  // One byte changed in place and put back (a truncating rewrite per byte makes ext4 flush).
  auto put = [&](std::size_t i, char c) {
    std::fstream file(flipped, std::ios::binary | std::ios::in | std::ios::out);
    file.seekp(static_cast<std::streamoff>(i));
    file.put(c);
  };
  for (std::size_t i = 0; i < bytes.size() && accepted <= 3; ++i) {
    put(i, static_cast<char>(bytes[i] ^ 0x5a));
    try {
      ReadCheckpointBytes(flipped);
      ++accepted;
      ADD_FAILURE() << "byte " << i << " of " << bytes.size() << " flipped: its checksum passed";
    } catch (const InputError& e) {
      if (std::string(e.what()).find(flipped) == std::string::npos) ADD_FAILURE() << e.what();
    }
    put(i, bytes[i]);
  }
  for (const std::size_t i : positions) {
    std::string copy = bytes;
    copy[i] = static_cast<char>(copy[i] ^ 0x5a);
    std::ofstream(flipped, std::ios::binary | std::ios::trunc) << copy;
    auto loop = trainer.trainer->MakeLoop();
    try {
      ReadCheckpointFile(flipped, loop.get());
      ++accepted;
      ADD_FAILURE() << "byte " << i << " of " << bytes.size() << " flipped: accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(flipped), std::string::npos) << e.what();
    }
    if (accepted > 3) break;
  }
  auto loop = trainer.trainer->MakeLoop();
  EXPECT_NO_THROW(ReadCheckpointFile(path, loop.get()));
  // A newer format version (the version follows the 8-byte length and the 15-byte tag).
  std::string newer = bytes;
  newer[8 + 15] = 9;
  std::ofstream(flipped, std::ios::binary | std::ios::trunc) << newer;
  try {
    ReadCheckpointFile(flipped, loop.get());
    ADD_FAILURE() << "a newer version was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("version"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Every file of a folder, by relative path, with its bytes.
std::map<std::string, std::string> Snapshot(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    files[std::filesystem::relative(entry.path(), dir).string()] = ReadFile(entry.path().string());
  }
  return files;
}

// The run state a resume reads besides the checkpoint proves its integrity too: a byte changed in
// the rows of metrics.csv or queries.csv that the checkpoint vouches for, a log cut short, or a
// changed config.yaml is refused with an error naming the file, and nothing in the folder changes;
// rows after the checkpoint (a crash's torn line) are still dropped as before.
TEST(ResumeTest, ARunsLogsOrConfigChangedSinceItsCheckpointAreRefused) {
  const ConfiguredTrainer trainer = Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                              SmallRun({"run.iterations=4", "classifier.steps=5"}));
  const std::string dir = FreshFolder("changed_logs");
  TrainInto(dir, trainer, false, [](const IterationReport& r) {
    return r.iteration == 3 ? LoopControl::kStop : LoopControl::kContinue;
  });
  const std::map<std::string, std::string> before = Snapshot(dir);
  ASSERT_TRUE(before.count("metrics.csv") && before.count("queries.csv"));
  ASSERT_GT(std::count(before.at("queries.csv").begin(), before.at("queries.csv").end(), '\n'), 1)
      << "no query row to change";
  auto refused = [&](const std::string& file, const std::string& content, const std::string& what) {
    std::ofstream(dir + "/" + file, std::ios::binary | std::ios::trunc) << content;
    std::map<std::string, std::string> damaged = Snapshot(dir);
    try {
      TrainInto(dir, trainer, true);
      ADD_FAILURE() << file << " " << what << ": resumed";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(dir + "/" + file), std::string::npos) << e.what();
    }
    EXPECT_EQ(Snapshot(dir), damaged) << file << " " << what << ": the folder changed";
    std::ofstream(dir + "/" + file, std::ios::binary | std::ios::trunc) << before.at(file);
  };
  for (const std::string file : {"metrics.csv", "queries.csv", "config.yaml"}) {
    const std::string& content = before.at(file);
    for (const std::size_t at : {std::size_t{0}, content.size() / 3, content.size() - 2}) {
      std::string flipped = content;
      flipped[at] = static_cast<char>(flipped[at] ^ 0x04);
      refused(file, flipped, "byte " + std::to_string(at) + " flipped");
    }
    if (file != "config.yaml") refused(file, content.substr(0, content.size() / 2), "cut");
  }
  // Restored, it resumes; a torn row after the checkpoint's is dropped as always.
  std::ofstream(dir + "/metrics.csv", std::ios::app) << "4,torn";
  const SessionResult resumed = TrainInto(dir, trainer, true);
  EXPECT_TRUE(resumed.completed);
  EXPECT_EQ(resumed.start_iteration, 3);
  EXPECT_EQ(ReadMetrics(dir + "/metrics.csv").at("iteration").size(), 4u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rlsf::algorithms
