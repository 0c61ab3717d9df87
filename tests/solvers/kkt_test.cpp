#include "solvers/kkt.h"

#include <gtest/gtest.h>

#include "solvers/example_problems.h"

namespace rlsf::solvers {
namespace {

TEST(KktTest, MultipliersAtTheKnownSolutionOfTheMixedQp) {
  const ExampleProblem example = QpMixed();
  const PointAnalysis point = AnalyzePoint(*example.problem, example.solution);
  ASSERT_TRUE(point.evaluated);
  EXPECT_NEAR(point.max_constraint_violation, 0.0, 1e-15);
  const KktEstimate kkt = EstimateMultipliers(point, example.solution, 1e-6);
  EXPECT_NEAR(kkt.inequality_multipliers[0], 1.0, 1e-12);
  EXPECT_EQ(kkt.inequality_multipliers[1], 0.0);  // inactive
  EXPECT_NEAR(kkt.equality_multipliers[0], 2.0, 1e-12);
  EXPECT_LT(kkt.stationarity_residual, 1e-12);
}

TEST(KktTest, AwayFromTheSolutionTheResidualShows) {
  const ExampleProblem example = QpMixed();
  Eigen::VectorXd x = example.solution;
  x[0] += 0.3;  // still feasible, no longer stationary
  const PointAnalysis point = AnalyzePoint(*example.problem, x);
  const KktEstimate kkt = EstimateMultipliers(point, x, 1e-6);
  EXPECT_GT(kkt.stationarity_residual, 0.1);
}

TEST(KktTest, ViolationCountsBoundsInequalitiesAndEqualities) {
  const ExampleProblem example = Hs71();
  Eigen::VectorXd x(4);
  x << 0.5, 1.0, 1.0, 1.0;  // below the lower bound 1 by 0.5; product 0.5 < 25 by 24.5
  const PointAnalysis point = AnalyzePoint(*example.problem, x);
  // h = 0.25 + 3 - 40 = -36.75 dominates.
  EXPECT_NEAR(point.max_constraint_violation, 36.75, 1e-12);
}

TEST(KktTest, ActiveBoundAbsorbsTheGradient) {
  // min x on [1, 5] (through HS71's bounds is awkward; use a boxed Rosenbrock at a bound corner
  // where the gradient points outward).
  const ExampleProblem example = RosenbrockBoxed(2);
  Eigen::VectorXd x(2);
  x << 5.0, 5.0;  // upper corner; gradient wrt x1 = -400*(5-25)*5 - 2*(1-5) > 0 points outward?
  const PointAnalysis point = AnalyzePoint(*example.problem, x);
  // d/dx2 = 200 (5 - 25) < 0: pushes x2 up against its upper bound (absorbed); d/dx1 > 0 pushes
  // x1 down into the box (not absorbed).
  const double residual = StationarityResidual(point, x, Eigen::VectorXd(), Eigen::VectorXd());
  EXPECT_NEAR(residual, std::abs(point.gradient[0]), 1e-9);
}

}  // namespace
}  // namespace rlsf::solvers
