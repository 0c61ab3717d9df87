// algorithm: random, the floor of the paper table's normalised return: uniform actions in the
// task's bounds, every finished episode reported, nothing learnt.

#include "algorithms/random_policy.h"

#include <gtest/gtest.h>

#include "tests/algorithms/train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;

TEST(RandomPolicyLoop, ReportsTheUniformPolicysEpisodes) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_ppo.yaml"),
                {"algorithm=random", "env.num_envs=4", "env.steps_per_env=1000"});
  auto loop = trainer.trainer->MakeLoop();
  EXPECT_EQ(loop->algorithm(), "random");
  const IterationReport first = loop->RunIteration();
  // Pendulum episodes last 200 steps: 4 slots x 1000 steps end 20 of them.
  EXPECT_EQ(first.metrics.Get("episodes"), 20.0);
  EXPECT_EQ(first.metrics.Get("episode_length"), 200.0);
  EXPECT_EQ(first.metrics.Get("env_steps"), 4000.0);
  // Gymnasium's Pendulum-v1 under uniform torques scores about -1200 an episode; a swing-up
  // policy -150, hanging still from a random start about -1100 to -1300 with no spread in torque.
  const double random_return = first.metrics.Get("episode_return");
  EXPECT_LT(random_return, -900.0);
  EXPECT_GT(random_return, -1600.0);
  // Each iteration draws new actions: the second rollout differs, and nothing improves.
  const IterationReport second = loop->RunIteration();
  EXPECT_NE(second.metrics.Get("episode_return"), random_return);
  EXPECT_LT(second.metrics.Get("episode_return"), -900.0);
  const EvaluationResult eval = loop->Evaluate(8, true, 5);
  EXPECT_EQ(eval.episodes, 8);
  EXPECT_LT(eval.episode_return, -900.0);
  EXPECT_EQ(loop->Summary().Dump().find("\"algorithm\": \"random\"") != std::string::npos, true);
}

}  // namespace
}  // namespace rlsf::algorithms
