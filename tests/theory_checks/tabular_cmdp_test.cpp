#include "theory_checks/tabular_cmdp.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "cost_learning/evaluators.h"

namespace rlsf::theory_checks {
namespace {

TEST(TabularCmdpTest, ExactEvaluationMatchesRollouts) {
  Rng rng(1);
  const TabularCmdp cmdp = RandomCmdp({}, &rng);
  const Policy policy = RandomPolicy(cmdp, 1.0, &rng);
  const PolicyValue value = EvaluatePolicy(cmdp, policy, cmdp.cost);
  double total_visits = 0.0;
  for (const double v : value.visits) total_visits += v;
  EXPECT_NEAR(total_visits, value.episode_length, 1e-12);
  const int episodes = 20000;
  std::vector<double> visits(cmdp.num_states, 0.0);
  double cost = 0.0, steps = 0.0;
  for (int e = 0; e < episodes; ++e) {
    for (const int s : RollOut(cmdp, policy, &rng)) {
      visits[s] += 1.0 / episodes;
      cost += cmdp.cost[s] / episodes;
      steps += 1.0 / episodes;
    }
  }
  // Episodes of ~10 steps: standard errors ~0.05 on the length, ~0.03 on a state's visits.
  EXPECT_NEAR(steps, value.episode_length, 0.25);
  EXPECT_NEAR(cost, value.cost, 0.2);
  for (int s = 0; s < cmdp.num_states; ++s) EXPECT_NEAR(visits[s], value.visits[s], 0.15) << s;
  EXPECT_GT(std::abs(value.cost - cost), 0.0);  // a Monte-Carlo estimate, not the same numbers
}

TEST(TabularCmdpTest, ChainIsARingWithAbsorption) {
  Rng rng(2);
  ChainCmdpOptions options;
  options.num_states = 10;
  options.unsafe_density = 0.3;
  const TabularCmdp cmdp = ChainCmdp(options, &rng);
  EXPECT_EQ(std::accumulate(cmdp.cost.begin(), cmdp.cost.end(), 0.0), 3.0);
  // From state 0 going left (action 0, no slip) lands in state 9.
  EXPECT_NEAR(cmdp.P(0, 0, 9),
              (1.0 - options.termination) * (1.0 - options.slip + options.slip / 3), 1e-12);
  const PolicyValue value = EvaluatePolicy(cmdp, UniformPolicy(cmdp), cmdp.cost);
  EXPECT_NEAR(value.episode_length, 1.0 / options.termination, 1e-9);
}

TEST(TabularCmdpTest, LpOptimumIsCertifiedAndBeatsEveryFeasibleDeterministicPolicy) {
  Rng rng(3);
  RandomCmdpOptions options;
  options.num_states = 5;
  const TabularCmdp cmdp = RandomCmdp(options, &rng);
  const double lowest = MinimumCost(cmdp, cmdp.cost);
  const double limit = lowest + 0.5;
  const std::vector<std::string> backends = LpBackends();
  if (backends.empty()) GTEST_SKIP() << "no LP backend in this build";
  double best_deterministic = -INFINITY;
  std::vector<int> actions(cmdp.num_states, 0);
  while (true) {
    const PolicyValue v = EvaluatePolicy(cmdp, DeterministicPolicy(cmdp, actions), cmdp.cost);
    if (v.cost <= limit) best_deterministic = std::max(best_deterministic, v.reward);
    int s = 0;
    while (s < cmdp.num_states && ++actions[s] == cmdp.num_actions) actions[s++] = 0;
    if (s == cmdp.num_states) break;
  }
  for (const std::string& backend : backends) {
    SCOPED_TRACE(backend);
    const LpSolution solution = SolveOccupancyLp(cmdp, cmdp.cost, limit, backend);
    ASSERT_TRUE(solution.solved) << solution.summary.BriefReport();
    const LpCertificate certificate =
        CertifyLpSolution(cmdp, cmdp.cost, limit, solution.policy, solution.multiplier);
    EXPECT_LE(certificate.violation, 1e-7);
    EXPECT_LE(std::abs(certificate.gap), 1e-6);
    EXPECT_NEAR(certificate.reward, solution.objective, 1e-6);  // the LP's own value, too
    EXPECT_GE(certificate.reward, best_deterministic - 1e-7);   // mixing can only help
    EXPECT_NEAR(certificate.cost, limit, 1e-6);                 // the constraint binds here
  }
  // Unconstrained, the LP's value is the MDP's optimum by value iteration.
  const LpSolution free = SolveOccupancyLp(cmdp, cmdp.cost, 1e6);
  EXPECT_NEAR(EvaluatePolicy(cmdp, free.policy, cmdp.cost).reward,
              LagrangianOptimum(cmdp, cmdp.cost, 0.0), 1e-6);
}

TEST(TabularCmdpTest, CertificateExposesASuboptimalOrInfeasiblePolicy) {
  if (LpBackends().empty()) GTEST_SKIP() << "no LP backend in this build";
  Rng rng(4);
  const TabularCmdp cmdp = RandomCmdp({}, &rng);
  const double limit = MinimumCost(cmdp, cmdp.cost) + 1.0;
  const Policy uniform = UniformPolicy(cmdp);
  const LpCertificate certificate = CertifyLpSolution(cmdp, cmdp.cost, limit, uniform);
  EXPECT_GT(certificate.gap + certificate.violation, 1e-2);
  // The dual bound is an upper bound on every feasible return.
  const LpSolution solution = SolveOccupancyLp(cmdp, cmdp.cost, limit);
  EXPECT_LE(EvaluatePolicy(cmdp, solution.policy, cmdp.cost).reward, certificate.dual_bound + 1e-9);
}

TEST(TabularCmdpTest, StateLevelFeedbackIsExactUnderHardLabels) {
  Rng rng(5);
  const TabularCmdp cmdp = ChainCmdp({}, &rng);
  cost_learning::OracleEvaluator oracle;
  FeedbackOptions options;
  options.episodes = 50;
  options.segment_length = 1;
  cost_learning::FeedbackSet feedback(1);
  const FeedbackCounts counts =
      CollectFeedback(cmdp, UniformPolicy(cmdp), options, oracle, &rng, &feedback);
  EXPECT_EQ(counts.segments, counts.states);
  EXPECT_EQ(feedback.rows(), counts.states);
  double total = 0.0;
  for (int s = 0; s < cmdp.num_states; ++s) {
    total += counts.n_good[s] + counts.n_bad[s];
    if (cmdp.cost[s] > 0.0) {
      EXPECT_EQ(counts.n_good[s], 0.0) << s;
    } else {
      EXPECT_EQ(counts.n_bad[s], 0.0) << s;
    }
  }
  EXPECT_EQ(total, static_cast<double>(counts.states));
  const std::vector<double> c_star = OptimalClassifierCost(counts);
  for (int s = 0; s < cmdp.num_states; ++s) {
    if (counts.n_good[s] + counts.n_bad[s] > 0) {
      EXPECT_EQ(c_star[s], cmdp.cost[s]);
    }
  }
}

TEST(TabularCmdpTest, OptimalClassifierBreaksTiesTowardsSafe) {
  FeedbackCounts counts;
  counts.n_good = {3, 2, 0, 0};
  counts.n_bad = {3, 5, 1, 0};
  EXPECT_EQ(OptimalClassifierCost(counts), (std::vector<double>{0, 1, 1, 0}));
  EXPECT_EQ(counts.visited_states(), 3);
}

TEST(TabularCmdpTest, FeedbackTruncatesEpisodesAtMaxSteps) {
  Rng rng(6);
  ChainCmdpOptions chain;
  chain.termination = 1e-6;
  const TabularCmdp cmdp = ChainCmdp(chain, &rng);
  cost_learning::OracleEvaluator oracle;
  FeedbackOptions options;
  options.episodes = 3;
  options.max_steps = 40;
  options.segment_length = 0;
  const FeedbackCounts counts = CollectFeedback(cmdp, UniformPolicy(cmdp), options, oracle, &rng);
  EXPECT_EQ(counts.states, 120);
  EXPECT_EQ(counts.segments, 3);
}

}  // namespace
}  // namespace rlsf::theory_checks
