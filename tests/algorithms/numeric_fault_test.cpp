// Numeric faults: NaN or Inf in what a loop learns stops the run at once with an error naming the
// iteration, the place and the last good checkpoint, and nothing of that iteration is written.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "algorithms/ppo_lagrangian.h"
#include "algorithms/rlsf.h"
#include "train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;

const std::vector<std::string> kSmall = {"env.num_envs=2",
                                         "env.steps_per_env=200",
                                         "run.iterations=4",
                                         "run.checkpoint_every_iterations=1",
                                         "policy.hidden_sizes=[16, 16]",
                                         "critic.hidden_sizes=[16, 16]",
                                         "threads=1"};

std::vector<std::string> With(std::vector<std::string> extra) {
  std::vector<std::string> all = kSmall;
  all.insert(all.end(), extra.begin(), extra.end());
  return all;
}

int MetricsRows(const std::string& dir) {
  std::ifstream in(dir + "/metrics.csv");
  int lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  return lines == 0 ? 0 : lines - 1;
}

TEST(NumericFaultTest, EachPlaceOfTheLearnerIsNamed) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"), kSmall);
  auto loop = trainer.trainer->MakeLoop();
  auto* ppo = dynamic_cast<PpoLagrangianLoop*>(loop.get());
  ASSERT_NE(ppo, nullptr);
  ppo->RunIteration();
  EXPECT_EQ(ppo->NumericFault(), "");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  policy::Agent& agent = ppo->agent();

  const float log_std = agent.policy().log_std()[0];
  agent.policy().mutable_log_std()[0] = nan;
  EXPECT_EQ(ppo->NumericFault(), "the policy's log standard deviation");
  agent.policy().mutable_log_std()[0] = log_std;

  const float weight = agent.policy().mean_network().parameters()[3];
  agent.policy().mutable_mean_network().mutable_parameters()[3] =
      std::numeric_limits<float>::infinity();
  EXPECT_EQ(ppo->NumericFault(), "the policy's mean network");
  agent.policy().mutable_mean_network().mutable_parameters()[3] = weight;

  const float critic = agent.critic().network().parameters()[0];
  agent.critic().mutable_network().mutable_parameters()[0] = nan;
  EXPECT_EQ(ppo->NumericFault(), "the reward critic");
  agent.critic().mutable_network().mutable_parameters()[0] = critic;

  agent.cost_critic().mutable_network().mutable_parameters()[0] = nan;
  EXPECT_EQ(ppo->NumericFault(), "the cost critic");
}

TEST(NumericFaultTest, TheCostModelOfRlsfIsChecked) {
  const ConfiguredTrainer trainer = Configure(ConfigPath("pendulum_constrained_rlsf.yaml"), kSmall);
  auto loop = trainer.trainer->MakeLoop();
  auto* rlsf = dynamic_cast<RlsfLoop*>(loop.get());
  ASSERT_NE(rlsf, nullptr);
  rlsf->RunIteration();
  EXPECT_EQ(rlsf->NumericFault(), "");
  std::vector<double> parameters(static_cast<std::size_t>(rlsf->cost_model().num_parameters()));
  rlsf->cost_model().GetParameters(parameters);
  parameters[1] = std::numeric_limits<double>::quiet_NaN();
  rlsf->cost_model().SetParameters(parameters);
  EXPECT_EQ(rlsf->NumericFault(), "the cost model");
}

// A loop that holds NaN when its session starts (a checkpoint written by another build, state
// given by a caller) is refused before its first iteration: no metrics row, no checkpoint, no
// summary; there is no good checkpoint yet.
TEST(NumericFaultTest, ANanLearnerIsRefusedBeforeItsFirstIteration) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"), kSmall);
  const std::string dir = FreshFolder("numeric_fault");
  auto loop = trainer.trainer->MakeLoop();
  dynamic_cast<PpoLagrangianLoop&>(*loop).agent().policy().mutable_log_std()[0] =
      std::numeric_limits<float>::quiet_NaN();
  const RunDirectory run_dir = RunDirectory::CreateNew(dir);
  SessionOptions options;
  options.run = trainer.trainer->run();
  options.run.progress = ProgressMode::kOff;
  try {
    RunTrainingSession(loop.get(), run_dir, options);
    FAIL() << "a run with a NaN policy started";
  } catch (const NumericFaultError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("numeric fault before iteration 1: the policy's log standard "
                           "deviation holds NaN or Inf"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("last good checkpoint: none"), std::string::npos) << message;
  }
  EXPECT_EQ(MetricsRows(dir), 0);
  EXPECT_FALSE(std::filesystem::exists(dir + "/summary.json"));
  EXPECT_FALSE(run_dir.LatestCheckpointIteration().has_value());
  std::filesystem::remove_all(dir);
}

// NaN reaching the learner during a run shows first as a non-finite action that the task
// refuses; the session names where the NaN sits instead of the action. The NaN is put in by the
// callback of iteration 2, with checkpoints off. (Non-finite observations from a task never get
// this far: the normaliser refuses them, naming the row and column.)
TEST(NumericFaultTest, ANanThatReachesTheRolloutIsNamedWhereItSits) {
  const ConfiguredTrainer trainer = Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"),
                                              With({"run.checkpoint_every_iterations=0"}));
  const std::string dir = FreshFolder("numeric_fault_rollout");
  auto loop = trainer.trainer->MakeLoop();
  auto& ppo = dynamic_cast<PpoLagrangianLoop&>(*loop);
  const RunDirectory run_dir = RunDirectory::CreateNew(dir);
  SessionOptions options;
  options.run = trainer.trainer->run();
  options.run.progress = ProgressMode::kOff;
  options.callback = [&](const IterationReport& report) {
    if (report.iteration == 2) {
      ppo.agent().policy().mutable_log_std()[0] = std::numeric_limits<float>::quiet_NaN();
    }
    return LoopControl::kContinue;
  };
  try {
    RunTrainingSession(loop.get(), run_dir, options);
    FAIL() << "a run with a NaN policy went on";
  } catch (const NumericFaultError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("numeric fault in iteration 3: the policy's log standard deviation"),
              std::string::npos)
        << message;
  }
  EXPECT_EQ(MetricsRows(dir), 2);
  std::filesystem::remove_all(dir);
}

// A fault later in a run names the checkpoint of the iteration before it, which resumes. Two
// iterations run in a session; a loop restored from checkpoint 2 gets a NaN in its policy (as
// non-finite data would put there) and goes on in the same folder: iteration 3 stops.
TEST(NumericFaultTest, ALaterFaultNamesTheLastGoodCheckpoint) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"), kSmall);
  const std::string dir = FreshFolder("numeric_fault_later");
  const RunDirectory run_dir = RunDirectory::CreateNew(dir);
  run_dir.WriteConfig(trainer.ResolvedYaml());
  SessionOptions options;
  options.run = trainer.trainer->run();
  options.run.progress = ProgressMode::kOff;
  options.run.iterations = 2;
  auto first = trainer.trainer->MakeLoop();
  RunTrainingSession(first.get(), run_dir, options);
  ASSERT_TRUE(std::filesystem::exists(run_dir.CheckpointPath(2)));

  auto poisoned = trainer.trainer->MakeLoop();
  ReadCheckpointFile(run_dir.CheckpointPath(2), poisoned.get());
  dynamic_cast<PpoLagrangianLoop&>(*poisoned).agent().policy().mutable_log_std()[0] =
      std::numeric_limits<float>::quiet_NaN();
  std::filesystem::remove(run_dir.metrics_path());  // a session that is not a resume starts one
  options.run.iterations = 4;
  try {
    RunTrainingSession(poisoned.get(), run_dir, options);
    FAIL() << "a run with a NaN policy went on";
  } catch (const NumericFaultError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("numeric fault before iteration 3"), std::string::npos) << message;
    EXPECT_NE(message.find("the policy's"), std::string::npos) << message;
    EXPECT_NE(message.find("iteration_00000002.ckpt (iteration 2)"), std::string::npos) << message;
  }
  EXPECT_FALSE(std::filesystem::exists(run_dir.CheckpointPath(3)));
  EXPECT_EQ(MetricsRows(dir), 0);
  // The checkpoint named resumes: a loop restored from it runs on with finite values.
  auto clean = trainer.trainer->MakeLoop();
  ReadCheckpointFile(run_dir.CheckpointPath(2), clean.get());
  clean->RunIteration();
  EXPECT_EQ(clean->NumericFault(), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rlsf::algorithms
