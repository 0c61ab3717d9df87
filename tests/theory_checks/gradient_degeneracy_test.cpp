#include "theory_checks/gradient_degeneracy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "cost_learning/losses.h"

namespace rlsf::theory_checks {
namespace {

double Value(const CheckReport& report, const std::string& name) {
  for (const auto& [key, value] : report.values) {
    if (key == name) return value;
  }
  ADD_FAILURE() << "no value " << name;
  return NAN;
}

TEST(GradientDegeneracyTest, HoldsAtTheDefaults) {
  const CheckReport report = CheckGradientDegeneracy();
  EXPECT_TRUE(report.passed) << report.FullText();
  ASSERT_EQ(report.parts.size(), 5u);
  EXPECT_LT(report.measured, -250.0);  // ~ log10(2^-999)
  // The float dlogits of losses.h underflow to exactly 0 a little past k = 149 (2^-149 is
  // float's smallest denormal); the double measurement goes on.
  const double zero_from = Value(report, "float_eq3_zero_from_k");
  EXPECT_GE(zero_from, 120.0);
  EXPECT_LE(zero_from, 200.0);
}

TEST(GradientDegeneracyTest, DoubleFormulasMatchTheLibraryAndStayFiniteInLogSpace) {
  std::vector<double> logits(1000, 0.0), direction(1000);
  const double log_scale = ExactSegmentGradient(logits, true, direction);
  // 1 / expm1(1000 ln 2): about 2^-1000, beyond double's range as a plain number.
  EXPECT_NEAR(log_scale, -1000.0 * std::log(2.0), 1e-9);
  EXPECT_EQ(direction[0], -0.5);
  std::vector<float> f(3, 0.5f), d(3);
  cost_learning::SegmentLikelihoodLoss(f, true, d);
  std::vector<double> fd(f.begin(), f.end()), dd(3);
  const double s = ExactSegmentGradient(fd, true, dd);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::exp(s) * dd[i], d[i], 1e-6);
}

TEST(GradientDegeneracyTest, FailsWhenEq3IsComputedAsTheSurrogate) {
  GradientDegeneracyOptions options;
  options.exact = SurrogateSegmentGradient;
  const CheckReport report = CheckGradientDegeneracy(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);  // no collapse
  EXPECT_FALSE(report.parts[2].passed);  // and not losses.h's Eq. 3
}

TEST(GradientDegeneracyTest, FailsForAGradientWithASignError) {
  // The norm is blind to the sign; the comparison with losses.h is not.
  GradientDegeneracyOptions options;
  options.exact = [](std::span<const double> logits, bool unsafe, std::span<double> direction) {
    const double log_scale = ExactSegmentGradient(logits, unsafe, direction);
    for (double& value : direction) value = -value;
    return log_scale;
  };
  const CheckReport report = CheckGradientDegeneracy(options);
  EXPECT_FALSE(report.passed);
  EXPECT_TRUE(report.parts[0].passed);
  EXPECT_FALSE(report.parts[2].passed);
}

TEST(GradientDegeneracyTest, FailsWhenTheSurrogateDegeneratesToo) {
  GradientDegeneracyOptions options;
  options.surrogate = ExactSegmentGradient;
  const CheckReport report = CheckGradientDegeneracy(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[1].passed);  // per-state RMS collapses with k
}

}  // namespace
}  // namespace rlsf::theory_checks
