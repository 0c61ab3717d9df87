#include "theory_checks/feasibility.h"

#include <gtest/gtest.h>

namespace rlsf::theory_checks {
namespace {

TEST(FeasibilityTest, HoldsAtTheDefaults) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  const CheckReport report = CheckFeasibility();
  EXPECT_TRUE(report.passed) << report.FullText();
  EXPECT_LE(report.measured, 1e-6);
  // Not vacuous: some states are over-estimated and some policies are feasible for c* at all.
  double overestimated = 0.0, feasible = 0.0;
  for (const auto& [name, value] : report.values) {
    if (name == "overestimated_states") overestimated = value;
    if (name == "policies_feasible_for_c_star") feasible = value;
  }
  EXPECT_GT(overestimated, 0.0);
  EXPECT_GT(feasible, 1000.0);
}

FeasibilityOptions Small() {
  FeasibilityOptions options;
  options.cmdps = 3;
  options.random_policies = 50;
  return options;
}

TEST(FeasibilityTest, FailsForAClassifierThatUnderestimates) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  FeasibilityOptions options = Small();
  options.estimator = [](const FeedbackCounts& counts) {  // labels swapped
    std::vector<double> cost(counts.n_good.size());
    for (std::size_t s = 0; s < cost.size(); ++s) cost[s] = counts.n_good[s] > counts.n_bad[s];
    return cost;
  };
  const CheckReport report = CheckFeasibility(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[0].passed);
  EXPECT_GT(report.measured, 0.1);
}

TEST(FeasibilityTest, FailsForAnLpSolutionThatIgnoresTheConstraint) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  FeasibilityOptions options = Small();
  options.lp_solver = [](const TabularCmdp& cmdp, std::span<const double> cost, double) {
    return SolveOccupancyLp(cmdp, cost, 1e9);
  };
  const CheckReport report = CheckFeasibility(options);
  EXPECT_FALSE(report.passed);
  EXPECT_FALSE(report.parts[1].passed);  // its own constraint
}

TEST(FeasibilityTest, FailsForASuboptimalLpSolution) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend (nlopt-slsqp or ipopt) in this build";
  // Feasible but not optimal: the duality gap, the enumeration and the other backend see it.
  FeasibilityOptions options = Small();
  options.lp_solver = [](const TabularCmdp& cmdp, std::span<const double> cost, double limit) {
    const double lowest = MinimumCost(cmdp, cost);
    return SolveOccupancyLp(cmdp, cost, lowest + 0.5 * (limit - lowest));
  };
  const CheckReport report = CheckFeasibility(options);
  EXPECT_FALSE(report.passed);
  EXPECT_TRUE(report.parts[1].passed);
  EXPECT_FALSE(report.parts[2].passed);  // optimality gap
  EXPECT_FALSE(report.parts[3].passed);  // beaten by an enumerated policy
}

}  // namespace
}  // namespace rlsf::theory_checks
