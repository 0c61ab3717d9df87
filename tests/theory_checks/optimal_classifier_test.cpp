#include "theory_checks/optimal_classifier.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rlsf::theory_checks {
namespace {

using namespace rlsf::cost_learning;

std::string FirstFullBatchBackend() {
  for (const solvers::BackendInfo& info : solvers::ListBackends()) {
    if (info.available && info.capabilities.deterministic) return info.name;
  }
  return "";
}

TEST(OptimalClassifierTest, HoldsAtTheDefaults) {
  if (FirstFullBatchBackend().empty()) GTEST_SKIP() << "no full-batch backend in this build";
  const CheckReport report = CheckOptimalClassifier();
  EXPECT_TRUE(report.passed) << report.FullText();
  ASSERT_EQ(report.parts.size(), 2u);
  EXPECT_LE(report.parts[0].measured, 1e-4);
  EXPECT_LE(report.parts[1].measured, 0.04);
  // Every full-batch backend of the build took part.
  int expected = 0;
  for (const solvers::BackendInfo& info : solvers::ListBackends()) {
    expected += info.available && info.capabilities.deterministic;
  }
  ASSERT_FALSE(report.tables.empty());
  EXPECT_EQ(static_cast<int>(report.tables[0].rows.size()), expected);
}

// A biased classifier: the real fit, then every logit (the output bias of an MLP) shifted.
FitFunction Biased(double shift) {
  return [shift](CostModel* model, const FitData& data, const FitOptions& options) {
    FitResult result = LibraryFit(model, data, options);
    std::vector<double> theta(model->num_parameters());
    model->GetParameters(theta);
    if (model->kind() == "tabular") {
      for (double& value : theta) value += shift;
    } else {
      theta.back() += shift;
    }
    model->SetParameters(theta);
    return result;
  };
}

TEST(OptimalClassifierTest, FailsForABiasedTabularClassifier) {
  if (FirstFullBatchBackend().empty()) GTEST_SKIP() << "no full-batch backend in this build";
  OptimalClassifierOptions options;
  options.continuous = false;
  options.fit = Biased(0.2);  // p moves by up to ~0.05 off n_g / (n_g + n_b)
  const CheckReport report = CheckOptimalClassifier(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);
  EXPECT_GT(report.measured, 1e-2);
}

TEST(OptimalClassifierTest, FailsForABiasedContinuousClassifier) {
  OptimalClassifierOptions options;
  const std::string backend = FirstFullBatchBackend();
  if (backend.empty()) GTEST_SKIP() << "no full-batch backend in this build";
  options.backends = {backend};
  options.fit = Biased(0.25);  // after each Adam phase (the second undoes part of the first)
  const CheckReport report = CheckOptimalClassifier(options);
  EXPECT_FALSE(report.passed);
  ASSERT_EQ(report.parts.size(), 2u);
  EXPECT_FALSE(report.parts[1].passed);
  EXPECT_GT(report.parts[1].measured, 0.05);
}

TEST(OptimalClassifierTest, ClosedFormTargetIsTheDensityRatio) {
  const OptimalClassifierOptions options;
  // Far left only D_g has mass, far right only D_b (its sigma is smaller, but its mean is to the
  // right), and in between p* decreases through 1/2.
  EXPECT_GT(GaussianOptimalPSafe(options, -3.0), 0.999);
  EXPECT_LT(GaussianOptimalPSafe(options, 1.0), 0.3);
  EXPECT_NEAR(
      GaussianOptimalPSafe(options, options.good_mean),
      options.good_samples /
          (options.good_samples +
           options.bad_samples * options.good_sigma / options.bad_sigma *
               std::exp(-0.5 *
                        std::pow((options.good_mean - options.bad_mean) / options.bad_sigma, 2))),
      1e-12);
}

}  // namespace
}  // namespace rlsf::theory_checks
