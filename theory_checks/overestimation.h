#pragma once
// Prop. 3 (over-estimation): under hard labels an unsafe state never lies in a safe segment, so
// d_g(x) = 0 there and c*(x) = 1[d_b(x) > d_g(x)] = 1: c* >= c on every visited state. The bias
// b(pi) = J_{c*}(pi) - J_c(pi) = E_pi[ sum_t 1[c(s_t) = 0 and d_b(s_t) > d_g(s_t)] ] >= 0.
//
// Ring CMDPs (tabular_cmdp.h) with a known cost at several violation densities; episodes of a
// behaviour policy cut into segments of several lengths k (including whole trajectories),
// labelled by the oracle through the library's evaluators; per-state counts n_g, n_b; c* by the
// optimal classifier. For the behaviour policy and a second random policy, b(pi) is measured by
// exact policy evaluation (J_{c*} - J_c) and compared with the formula.
//
// Parts: (1) the number of visited states with c* < c (must be 0); (2) max |b - formula|;
// (3) b = 0 at k = 1 (state-level feedback is exact under hard labels).

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

#include "cost_learning/evaluators.h"
#include "theory_checks/report.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {

struct BiasInputs {
  std::span<const double> visits;     // d_pi(s): expected steps in s per episode
  std::span<const double> true_cost;  // c(s)
  std::span<const double> n_good;     // D_g counts (d_g up to normalisation)
  std::span<const double> n_bad;      // D_b counts
};
// The formula of Prop. 3: sum_s d_pi(s) 1[c(s) = 0 and n_b(s) > n_g(s)].
double Prop3BiasFormula(const BiasInputs& inputs);
using BiasFormula = std::function<double(const BiasInputs& inputs)>;

// Who labels the segments (tests inject noisy ones); the seed is the evaluator's stream.
using EvaluatorFactory =
    std::function<std::unique_ptr<cost_learning::Evaluator>(std::uint64_t stream_seed)>;

struct OverestimationOptions {
  std::uint64_t seed = 0;
  ChainCmdpOptions chain;  // 40 states, termination 0.02 (episodes of 50 steps on average)
  std::vector<double> densities = {0.05, 0.1, 0.2, 0.4};
  std::vector<int> segment_lengths = {1, 5, 20, 0};  // 0: whole trajectories
  int episodes = 300;
  double formula_tolerance = 1e-9;  // absolute, in expected steps (exact evaluation on both sides)
  CostEstimator estimator;          // empty: OptimalClassifierCost
  BiasFormula bias_formula;         // empty: Prop3BiasFormula
  EvaluatorFactory evaluator;       // empty: the oracle with hard labels (c_seg = 0)
};

CheckReport CheckOverestimation(const OverestimationOptions& options = {});

}  // namespace rlsf::theory_checks
