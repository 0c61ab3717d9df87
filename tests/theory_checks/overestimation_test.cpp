#include "theory_checks/overestimation.h"

#include <gtest/gtest.h>

#include "cost_learning/evaluators.h"

namespace rlsf::theory_checks {
namespace {

TEST(OverestimationTest, HoldsAtTheDefaults) {
  const CheckReport report = CheckOverestimation();
  EXPECT_TRUE(report.passed) << report.FullText();
  ASSERT_EQ(report.parts.size(), 3u);
  EXPECT_EQ(report.measured, 0.0);
  // Not vacuous: longer segments over-estimate, state-level feedback does not.
  ASSERT_EQ(report.tables.size(), 1u);
  double longest_segment_bias = 0.0;
  for (const auto& row : report.tables[0].rows) {
    if (row[1] == 1.0) {
      EXPECT_EQ(row[5], 0.0);
    }
    if (row[1] == 0.0) longest_segment_bias = std::max(longest_segment_bias, row[5]);
  }
  EXPECT_GT(longest_segment_bias, 10.0);
}

TEST(OverestimationTest, FailsForAWrongBiasFormula) {
  // Forgetting the c = 0 condition counts the truly unsafe steps too: that is J_{c*}, not b.
  OverestimationOptions options;
  options.bias_formula = [](const BiasInputs& in) {
    double bias = 0.0;
    for (std::size_t s = 0; s < in.visits.size(); ++s) {
      if (in.n_bad[s] > in.n_good[s]) bias += in.visits[s];
    }
    return bias;
  };
  const CheckReport report = CheckOverestimation(options);
  EXPECT_FALSE(report.passed);
  EXPECT_TRUE(report.parts[0].passed);
  EXPECT_FALSE(report.parts[1].passed);
  EXPECT_GT(report.parts[1].measured, 1.0);
}

TEST(OverestimationTest, FailsForABiasedClassifier) {
  // A classifier fitted with the labels swapped calls the unsafe states safe.
  OverestimationOptions options;
  options.estimator = [](const FeedbackCounts& counts) {
    std::vector<double> cost(counts.n_good.size());
    for (std::size_t s = 0; s < cost.size(); ++s) cost[s] = counts.n_good[s] > counts.n_bad[s];
    return cost;
  };
  const CheckReport report = CheckOverestimation(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);
  EXPECT_GT(report.measured, 10.0);
}

TEST(OverestimationTest, FailsForANoisyEvaluator) {
  // False negatives break the hard-label assumption (the noise check maps this out).
  OverestimationOptions options;
  options.densities = {0.1};
  options.evaluator = [](std::uint64_t seed) {
    cost_learning::NoisyOracleOptions noisy;
    noisy.false_negative_rate = 0.7;
    return std::make_unique<cost_learning::NoisyOracleEvaluator>(noisy, Rng(seed));
  };
  const CheckReport report = CheckOverestimation(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);
}

}  // namespace
}  // namespace rlsf::theory_checks
