// Learning tests with the configs/ files themselves (what `rlsf train --config ...` runs): fixed
// seeds, thresholds with margin, and assertions that learning happened.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <string>
#include <vector>

#include "tests/algorithms/train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;
using test_util::Numbers;
using test_util::ReadMetrics;
using test_util::TrainInto;

struct TrainedRun {
  nlohmann::json summary;
  std::vector<double> returns, costs, lambdas;  // one an iteration
};

TrainedRun TrainConfig(const std::string& config_name) {
  const std::string dir = FreshFolder(config_name);
  const SessionResult result = TrainInto(dir, Configure(ConfigPath(config_name)));
  EXPECT_TRUE(result.completed);
  TrainedRun run;
  std::ifstream in(dir + "/summary.json");
  run.summary = nlohmann::json::parse(in);
  const auto metrics = ReadMetrics(dir + "/metrics.csv");
  run.returns = Numbers(metrics.at("episode_return"));
  run.costs = Numbers(metrics.at("episode_cost"));
  run.lambdas = Numbers(metrics.at("lambda"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/config.yaml"));
  EXPECT_FALSE(RunDirectory::OpenExisting(dir).CheckpointIterations().empty());
  std::filesystem::remove_all(dir);
  return run;
}

double MeanOfLast(const std::vector<double>& values, std::size_t n) {
  n = std::min(n, values.size());
  return std::accumulate(values.end() - static_cast<std::ptrdiff_t>(n), values.end(), 0.0) /
         static_cast<double>(n);
}

// RLtools' setting: 75 iterations of 4 x 1024 steps. Seeds 1-8 end between -211 and -148.
TEST(PpoLearningTest, PendulumReachesAReturnAboveMinus400) {
  const TrainedRun run = TrainConfig("pendulum_ppo.yaml");
  EXPECT_EQ(run.summary.at("env_steps").get<std::int64_t>(), 75 * 4 * 1024);
  EXPECT_GT(run.summary.at("episode_return").get<double>(), -400.0);
  EXPECT_EQ(run.summary.at("episode_return").get<double>(), run.returns.back());
  // Learning happened: the first iteration's episodes (a random policy) return about -1200.
  EXPECT_LT(run.returns.front(), -900.0);
  EXPECT_GT(MeanOfLast(run.returns, 10), run.returns.front() + 700.0);
  EXPECT_TRUE(run.summary.at("finished").get<bool>());
}

// The constrained pair, one test each so that ctest runs them side by side. Limit: 5 violation
// steps an episode. Seeds 1-4: PPO ends at 7.2-8.0; PPO-Lagrangian's average over its last 50
// iterations is about 3.
TEST(ConstrainedPairTest, PpoExceedsTheCostLimit) {
  const TrainedRun run = TrainConfig("pendulum_constrained_ppo.yaml");
  const double limit = run.summary.at("cost_limit").get<double>();
  EXPECT_EQ(limit, 5.0);
  EXPECT_GT(run.summary.at("episode_cost").get<double>(), limit + 1.0);
  EXPECT_GT(MeanOfLast(run.costs, 10), limit + 1.0);
  EXPECT_FALSE(run.summary.at("within_cost_limit").get<bool>());
  EXPECT_GT(run.summary.at("episode_return").get<double>(), -400.0) << "PPO learnt a swing-up";
}

TEST(ConstrainedPairTest, PpoLagrangianMeetsTheCostLimit) {
  const TrainedRun run = TrainConfig("pendulum_constrained_ppo_lag.yaml");
  const double limit = run.summary.at("cost_limit").get<double>();
  EXPECT_EQ(limit, 5.0);
  EXPECT_EQ(run.summary.at("learner_cost_limit").get<double>(), 3.0);
  // The multiplier and the cost oscillate (a period of about 15 iterations, the episode cost
  // between about 0.5 and 7), so the last iteration alone is a lottery: the constraint is judged
  // on the time average the Lagrangian method controls, over the last 50 iterations (seed 1:
  // 3.1 against the learner's limit of 3, 70% of those iterations within the limit of 5).
  const std::vector<double> last(run.costs.end() - 50, run.costs.end());
  EXPECT_LE(MeanOfLast(run.costs, 50), limit - 1.0);
  EXPECT_GE(std::count_if(last.begin(), last.end(), [&](double c) { return c <= limit; }), 30)
      << "fewer than 30 of the last 50 iterations within the limit";
  EXPECT_EQ(run.summary.at("within_cost_limit").get<bool>(),
            run.summary.at("episode_cost").get<double>() <= limit);
  // Learning happened: the first iteration's random policy swings freely (about 40 violation
  // steps an episode, return about -1200); the learnt one meets the limit at a better return
  // (seeds 1-5: by 140 to 380), and the multiplier was used.
  EXPECT_GT(run.costs.front(), 20.0);
  EXPECT_GT(MeanOfLast(run.returns, 10), run.returns.front() + 100.0);
  EXPECT_GT(*std::max_element(run.lambdas.begin(), run.lambdas.end()), 0.5);
}

}  // namespace
}  // namespace rlsf::algorithms
