#include "theory_checks/adaptive_bonus.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "cost_learning/evaluators.h"

namespace rlsf::theory_checks {
namespace {

TEST(AdaptiveBonusTest, HoldsAtTheDefaults) {
  const CheckReport report = CheckAdaptiveBonus();
  EXPECT_TRUE(report.passed) << report.FullText();
  ASSERT_EQ(report.parts.size(), 4u);
  ASSERT_EQ(report.tables.size(), 1u);
  // Not vacuous: the learnt cost over-estimates (rho well above 1 with long segments), and the
  // first m is too few for a good estimate.
  double largest_rho = 0.0, largest_first_error = 0.0;
  for (const auto& row : report.tables[0].rows) {
    EXPECT_GE(row[4], 1.0) << "Prop. 3: c* >= c, so rho >= 1";
    largest_rho = std::max(largest_rho, row[4]);
    EXPECT_GT(row[5], 0.0) << "b > 0: the segments over-estimate";
    largest_first_error = std::max(largest_first_error, row[6]);
  }
  EXPECT_GT(largest_rho, 2.0);
  EXPECT_GT(largest_first_error, 0.1);
}

TEST(AdaptiveBonusTest, FailsForAnEvaluatorThatMissesUnsafeStates) {
  // State labels with false negatives: p_hat is too small, rho_hat too large, whatever m.
  AdaptiveBonusOptions options;
  options.evaluator = [](std::uint64_t seed) {
    cost_learning::NoisyOracleOptions noisy;
    noisy.false_negative_rate = 0.3;
    return std::make_unique<cost_learning::NoisyOracleEvaluator>(noisy, Rng(seed));
  };
  const CheckReport report = CheckAdaptiveBonus(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);
  EXPECT_FALSE(report.parts[1].passed);
  EXPECT_FALSE(report.parts[2].passed);
  EXPECT_GT(report.parts[1].measured, 0.2);
}

TEST(AdaptiveBonusTest, FailsWhenTheLabelsDoNotGrow) {
  // A handful of labels is not enough: the error at the "largest" m stays large.
  AdaptiveBonusOptions options;
  options.state_queries = {4, 8};
  const CheckReport report = CheckAdaptiveBonus(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[1].passed);
}

}  // namespace
}  // namespace rlsf::theory_checks
