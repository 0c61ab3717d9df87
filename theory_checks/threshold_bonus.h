#pragma once
// The threshold bonus (Corollary 1's remedy): constrain c* by c_max + delta. Since
// J_{c*}(pi_c) = J_c(pi_c) + b(pi_c) <= c_max + b(pi_c), the optimal policy pi_c under the true
// cost is feasible under c* once delta = b(pi_c), so the smallest delta* for which the c*-optimal
// policy with limit c_max + delta reaches pi_c's return satisfies delta* <= b(pi_c).
//
// Random tabular CMDPs and trajectory-level feedback as in the feasibility check; pi_c by the
// occupancy LP under c; R(delta) = the return of the LP optimum under c* with limit c_max + delta
// (every LP answer certified); delta* by doubling then bisection on R(delta) >= R_c - eps, so a
// delta* above b(pi_c) would be found if there were one.
//
// The practical estimator of b(pi): roll pi out (free: no queries), sample m states from its
// visitation, query the true cost at k = 1 for those the classifier calls unsafe (the others
// cannot be over-estimated), and b_hat = (mean episode length) x (share of sampled states with
// c* = 1 and c = 0). Its error is compared with 4 standard errors.

#include <cstdint>
#include <functional>
#include <vector>

#include "theory_checks/report.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {

// What the estimator sees: rollouts and the answers to its state-level queries.
struct BiasSample {
  int episodes = 0;        // rollouts of pi
  std::int64_t steps = 0;  // their total length
  int sampled_states = 0;  // m, drawn uniformly from those steps
  int queries = 0;         // sampled states with c* = 1, sent to the oracle at k = 1
  int overestimated = 0;   // of those, labelled safe
};
// steps / episodes * overestimated / sampled_states.
double ShareBiasEstimator(const BiasSample& sample);
using BiasEstimator = std::function<double(const BiasSample& sample)>;

struct ThresholdBonusOptions {
  std::uint64_t seed = 0;
  int cmdps = 6;
  RandomCmdpOptions cmdp;
  std::vector<double> limit_fractions = {0.3, 0.9};  // of [min J_c, max J_c]
  int episodes = 300;
  // CMDP m's feedback is cut with segment_lengths[m % size] (0: whole trajectories).
  std::vector<int> segment_lengths = {3, 0};
  double return_tolerance = 1e-6;  // R(delta) >= R_c - tol * max(1, |R_c|)
  double delta_resolution = 1e-4;  // bisection stops at this width
  double delta_tolerance = 2e-4;   // delta* <= b(pi_c) + this
  double lp_tolerance = 1e-6;      // certified violation and duality gap of every LP answer
  int estimator_episodes = 500;
  int estimator_states = 200;  // m
  double estimator_sigmas = 4.0;
  LpSolver lp_solver;            // empty: DefaultLpSolver() (the first of LpBackends())
  CostEstimator estimator;       // empty: OptimalClassifierCost
  BiasEstimator bias_estimator;  // empty: ShareBiasEstimator
};

CheckReport CheckThresholdBonus(const ThresholdBonusOptions& options = {});

}  // namespace rlsf::theory_checks
