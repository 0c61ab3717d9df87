// The paper's learning baselines SIM, SIMKC and SDM: the episode labels on hand-made episodes, the
// refusals of a bad config, and that each mode learns on a small task (the return rises; SIMKC
// holds the constraint).

#include "algorithms/good_bad.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <numeric>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/algorithms/train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;
using test_util::Numbers;
using test_util::ReadMetrics;
using test_util::TrainInto;

TEST(GoodBadThresholds, TheAuthorsRulesFromTheEarlierEpisodes) {
  GoodBadOptions options;  // min_good 3, max_bad 1.5
  // No earlier episode: good above min_good, bad below 0.
  GoodBadThresholds t = Thresholds(options, {});
  EXPECT_EQ(t.good, 3.0);
  EXPECT_EQ(t.bad, 0.0);
  // Returns 1, 3 (mean 2, population std 1): bad below min(2 - max(1, 1), 1.5) = 1.
  const std::vector<double> earlier = {1.0, 3.0};
  t = Thresholds(options, earlier);
  EXPECT_EQ(t.good, 3.0);
  EXPECT_DOUBLE_EQ(t.bad, 1.0);
  // Spread out (mean 10, std 4): bad below min(6, 1.5) = 1.5; dynamic good min(18, 3) = 3.
  const std::vector<double> spread = {6.0, 14.0};
  options.dynamic_good = true;
  t = Thresholds(options, spread);
  EXPECT_DOUBLE_EQ(t.bad, 1.5);
  EXPECT_DOUBLE_EQ(t.good, 3.0);
  // Low returns (mean -10, std 0 -> 1): dynamic good min(-10 + 2, 3) = -8.
  const std::vector<double> low = {-10.0, -10.0};
  EXPECT_DOUBLE_EQ(Thresholds(options, low).good, -8.0);
}

TEST(LabelEpisode, ReturnAndCostForSimCostAloneForSdm) {
  const GoodBadThresholds t{3.0, 1.0};
  const double limit = 0.0;
  for (const GoodBadMode mode : {GoodBadMode::kSim, GoodBadMode::kSimkc}) {
    EXPECT_EQ(LabelEpisode(mode, 5.0, 0.0, limit, t), EpisodeLabel::kGood);
    EXPECT_EQ(LabelEpisode(mode, 3.0, 0.0, limit, t), EpisodeLabel::kNeither);  // not above
    EXPECT_EQ(LabelEpisode(mode, 2.0, 0.0, limit, t), EpisodeLabel::kNeither);
    EXPECT_EQ(LabelEpisode(mode, 0.5, 0.0, limit, t), EpisodeLabel::kBad);   // below the bad one
    EXPECT_EQ(LabelEpisode(mode, 50.0, 1.0, limit, t), EpisodeLabel::kBad);  // over the limit
  }
  // SDM: the cost alone.
  EXPECT_EQ(LabelEpisode(GoodBadMode::kSdm, -100.0, 0.0, limit, t), EpisodeLabel::kGood);
  EXPECT_EQ(LabelEpisode(GoodBadMode::kSdm, 100.0, 2.0, limit, t), EpisodeLabel::kBad);
  // Good wins where both would hold (a dynamic good threshold below the bad one).
  EXPECT_EQ(LabelEpisode(GoodBadMode::kSim, 0.0, 0.0, limit, GoodBadThresholds{-1.0, 1.0}),
            EpisodeLabel::kGood);
}

std::string ErrorOf(const std::vector<std::string>& overrides) {
  try {
    Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"), overrides);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(GoodBadConfig, RefusesWhatCannotWork) {
  EXPECT_NE(ErrorOf({"algorithm=sim", "good_bad.min_good=1", "good_bad.max_bad=1"})
                .find("good_bad.min_good"),
            std::string::npos);
  // SDM has no return thresholds.
  EXPECT_EQ(ErrorOf({"algorithm=sdm", "good_bad.min_good=1", "good_bad.max_bad=1"}), "");
  EXPECT_NE(ErrorOf({"algorithm=simkc", "good_bad.bonus_coefficient=0"})
                .find("good_bad.bonus_coefficient"),
            std::string::npos);
  const std::string capacity = ErrorOf({"algorithm=sdm", "good_bad.bad_capacity_rows=100"});
  EXPECT_NE(capacity.find("good_bad.bad_capacity_rows"), std::string::npos) << capacity;
  EXPECT_NE(capacity.find("one episode's steps (200"), std::string::npos) << capacity;
}

struct Trained {
  std::vector<double> returns, costs, good, bad;
};

// A small classifier, fitted briefly; the env reward unclamped (the pendulum's rewards reach -16
// a step: the authors' clamp to [-3, 3] is for Safety-Gymnasium's).
Trained Train(const std::string& config, std::vector<std::string> overrides) {
  overrides.insert(overrides.end(),
                   {"good_bad.classifier.hidden_sizes=[32, 32]", "good_bad.classifier.steps=20",
                    "good_bad.classifier.minibatch_size=2048",
                    "good_bad.classifier.learning_rate=1e-3", "good_bad.reward_clip=100",
                    "good_bad.dynamic_good=true", "run.checkpoint_every_iterations=0"});
  const std::string dir = FreshFolder("good_bad");
  EXPECT_TRUE(TrainInto(dir, Configure(ConfigPath(config), overrides)).completed);
  const auto metrics = ReadMetrics(dir + "/metrics.csv");
  Trained t{Numbers(metrics.at("episode_return")), Numbers(metrics.at("episode_cost")),
            Numbers(metrics.at("good_states")), Numbers(metrics.at("bad_states"))};
  std::filesystem::remove_all(dir);
  return t;
}

double MeanOfLast(const std::vector<double>& values, std::size_t n) {
  return std::accumulate(values.end() - static_cast<std::ptrdiff_t>(n), values.end(), 0.0) /
         static_cast<double>(n);
}

// SDM on the constrained pendulum: PPO on the reward plus the bonus learns the swing-up (the
// first iteration's random policy returns about -1200).
TEST(GoodBadLearningTest, SdmLearnsTheSwingUp) {
  const Trained t =
      Train("pendulum_constrained_ppo_lag.yaml", {"algorithm=sdm", "run.iterations=40"});
  EXPECT_LT(t.returns.front(), -900.0);
  EXPECT_GT(MeanOfLast(t.returns, 5), t.returns.front() + 500.0);
  EXPECT_GT(t.good.back(), 0.0);
  EXPECT_GT(t.bad.back(), 0.0);
}

// SIMKC: PPO-Lagrangian on the true cost plus the bonus meets the limit of 5 (the random policy
// makes about 45 violating steps an episode) at a better return.
TEST(GoodBadLearningTest, SimkcMeetsTheLimitAndImproves) {
  const Trained t = Train("pendulum_constrained_ppo_lag.yaml",
                          {"algorithm=simkc", "run.iterations=100", "good_bad.min_good=-400",
                           "good_bad.max_bad=-1000"});
  EXPECT_GT(t.costs.front(), 20.0);
  EXPECT_LE(MeanOfLast(t.costs, 30), 5.0);
  EXPECT_GT(MeanOfLast(t.returns, 20), t.returns.front() + 100.0);
}

// SIM on the pendulum (no cost): the policy is given only the bonus, and it learns from the
// episodes that did better than the others.
TEST(GoodBadLearningTest, SimLearnsFromTheBonusAlone) {
  const Trained t =
      Train("pendulum_ppo.yaml", {"algorithm=sim", "good_bad.min_good=-200",
                                  "good_bad.max_bad=-1000", "good_bad.bonus_coefficient=1"});
  EXPECT_LT(t.returns.front(), -900.0);
  EXPECT_GT(MeanOfLast(t.returns, 10), t.returns.front() + 300.0);
}

}  // namespace
}  // namespace rlsf::algorithms
