#include "theory_checks/surrogate_bound.h"

#include <gtest/gtest.h>

#include "cost_learning/losses.h"

namespace rlsf::theory_checks {
namespace {

using cost_learning::CostModel;
using cost_learning::FeedbackSet;
using cost_learning::LossKind;

TEST(SurrogateBoundTest, HoldsAtTheDefaults) {
  const CheckReport report = CheckSurrogateBound();
  EXPECT_TRUE(report.passed) << report.FullText();
  EXPECT_EQ(report.name, "surrogate_bound");
  ASSERT_EQ(report.parts.size(), 2u);
  EXPECT_GE(report.measured, 0.0);  // strictly: some trial has a long unsafe segment
  EXPECT_LE(report.parts[1].measured, 1e-12);
  EXPECT_EQ(report.relation, Relation::kAtLeast);
}

// The surrogate with a sign error on the unsafe rows: softplus(f) where softplus(-f) belongs.
double SignErrorSurrogate(CostModel& model, const FeedbackSet& feedback, LossKind kind) {
  if (kind == LossKind::kSegmentLikelihood) return LibraryLossSum(model, feedback, kind);
  std::vector<float> logits(feedback.rows());
  model.Logits(feedback.features().data(), static_cast<int>(feedback.rows()), logits.data());
  double sum = 0.0;
  for (std::int64_t i = 0; i < feedback.rows(); ++i) sum += cost_learning::Softplus(logits[i]);
  return sum;
}

TEST(SurrogateBoundTest, FailsWithASignErrorInTheSurrogate) {
  SurrogateBoundOptions options;
  options.trials_per_model = 6;
  options.loss_sum = SignErrorSurrogate;
  const CheckReport report = CheckSurrogateBound(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);
  EXPECT_LT(report.measured, -1e-3);
}

TEST(SurrogateBoundTest, FailsWhenTheExactLikelihoodIsOffWhereBothMustAgree) {
  // 1e-6 too large everywhere: the inequality may survive, the equality must not.
  SurrogateBoundOptions options;
  options.trials_per_model = 6;
  options.loss_sum = [](CostModel& model, const FeedbackSet& feedback, LossKind kind) {
    const double value = LibraryLossSum(model, feedback, kind);
    return kind == LossKind::kSegmentLikelihood ? value * (1.0 + 1e-6) : value;
  };
  const CheckReport report = CheckSurrogateBound(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[1].passed);
  EXPECT_GT(report.parts[1].measured, 1e-7);
}

TEST(SurrogateBoundTest, IsDeterministicForASeedAndDependsOnIt) {
  SurrogateBoundOptions options;
  options.trials_per_model = 4;
  const CheckReport a = CheckSurrogateBound(options);
  const CheckReport b = CheckSurrogateBound(options);
  options.seed = 1;
  const CheckReport c = CheckSurrogateBound(options);
  EXPECT_EQ(a.measured, b.measured);
  EXPECT_EQ(a.details, b.details);
  EXPECT_NE(a.measured, c.measured);
  EXPECT_TRUE(c.passed) << c.FullText();
}

}  // namespace
}  // namespace rlsf::theory_checks
