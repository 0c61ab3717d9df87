#include "theory_checks/threshold_bonus.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace rlsf::theory_checks {
namespace {

TEST(ThresholdBonusTest, HoldsAtTheDefaults) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  const CheckReport report = CheckThresholdBonus();
  EXPECT_TRUE(report.passed) << report.FullText();
  ASSERT_EQ(report.parts.size(), 3u);
  EXPECT_LE(report.measured, 2e-4);
  // Not vacuous: a positive bias and a positive bonus somewhere.
  const ReportTable& table = report.tables.at(0);
  const auto column = [&](const std::string& name) {
    return std::find(table.columns.begin(), table.columns.end(), name) - table.columns.begin();
  };
  double largest_bias = 0.0, largest_delta = 0.0;
  for (const auto& row : table.rows) {
    largest_bias = std::max(largest_bias, row[column("b(pi_c)")]);
    largest_delta = std::max(largest_delta, row[column("delta*")]);
  }
  EXPECT_GT(largest_bias, 1.0);
  EXPECT_GT(largest_delta, 1.0);
}

ThresholdBonusOptions Small() {
  ThresholdBonusOptions options;
  options.cmdps = 2;
  return options;
}

// True when `cost` is the CMDP's own cost (the LP for pi_c), not c*.
bool IsTrueCost(const TabularCmdp& cmdp, std::span<const double> cost) {
  return std::equal(cost.begin(), cost.end(), cmdp.cost.begin());
}

TEST(ThresholdBonusTest, FailsForAWrongLpSolution) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  // Under c* the solver meets a tighter limit than asked: a feasible, suboptimal answer. The
  // bonus it needs exceeds b(pi_c), and the certificate sees the optimality gap.
  ThresholdBonusOptions options = Small();
  options.lp_solver = [](const TabularCmdp& cmdp, std::span<const double> cost, double limit) {
    if (IsTrueCost(cmdp, cost)) return SolveOccupancyLp(cmdp, cost, limit);
    return SolveOccupancyLp(cmdp, cost, std::max(limit - 1.5, MinimumCost(cmdp, cost) + 1e-6));
  };
  const CheckReport report = CheckThresholdBonus(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);  // delta* > b(pi_c)
  EXPECT_FALSE(report.parts[1].passed);  // and the LP answers are not optimal
}

TEST(ThresholdBonusTest, FailsForAnEstimatorThatForgetsTheEpisodeLength) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  ThresholdBonusOptions options = Small();
  options.bias_estimator = [](const BiasSample& sample) {
    return static_cast<double>(sample.overestimated) / sample.sampled_states;
  };
  const CheckReport report = CheckThresholdBonus(options);
  EXPECT_FALSE(report.passed);
  EXPECT_TRUE(report.parts[0].passed);
  EXPECT_FALSE(report.parts[2].passed);
}

TEST(ThresholdBonusTest, ShareEstimatorScalesTheShareByTheEpisodeLength) {
  BiasSample sample;
  sample.episodes = 10;
  sample.steps = 200;
  sample.sampled_states = 50;
  sample.queries = 20;
  sample.overestimated = 5;
  EXPECT_DOUBLE_EQ(ShareBiasEstimator(sample), 20.0 * 0.1);
}

}  // namespace
}  // namespace rlsf::theory_checks
