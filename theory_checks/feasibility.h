#pragma once
// Corollary 1 (feasibility): J_{c*}(pi) <= c_max implies J_c(pi) <= c_max: every policy feasible
// for the inferred cost is feasible for the true one (so policies can only be over-conservative).
//
// Random tabular CMDPs (tabular_cmdp.h: episodes end by absorption; J is the expected
// UNDISCOUNTED cost of the whole episode, the same J for c and c*). c* comes from trajectory-level
// oracle feedback of a uniform behaviour policy through the optimal classifier. For several
// limits c_max between min_pi J_{c*} and max_pi J_{c*}: the occupancy-measure LP under c* is
// solved by a solver backend and certified (exact evaluation of its policy and a Lagrangian dual
// bound by value iteration), and every deterministic policy (all A^S of them) plus a sample of
// random stochastic policies is evaluated exactly.
//
// Parts: (1) max over policies feasible for c* (the LP optimum included) of J_c(pi) - c_max,
// which must be <= 0; (2) the LP optimum meets its own constraint and (3) its duality gap is ~0;
// (4) no enumerated c*-feasible policy has a higher return than the LP optimum; (5) the other
// LP backends of the build find the same optimal return.

#include <cstdint>
#include <vector>

#include "theory_checks/report.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {

struct FeasibilityOptions {
  std::uint64_t seed = 0;
  int cmdps = 6;
  RandomCmdpOptions cmdp;  // 8 states, 3 actions: 6561 deterministic policies
  std::vector<double> limit_fractions = {0.2, 0.5, 0.8};  // of [min J_{c*}, max J_{c*}]
  int episodes = 300;
  // CMDP m's feedback is cut with segment_lengths[m % size] (0: whole trajectories).
  std::vector<int> segment_lengths = {2, 4, 0};
  int random_policies = 300;  // Dirichlet(0.5) policies, besides the deterministic ones
  bool enumerate_deterministic = true;
  double tolerance = 1e-6;           // LP accuracy, in expected steps
  CostEstimator estimator;           // empty: OptimalClassifierCost
  LpSolver lp_solver;                // empty: DefaultLpSolver() (the first of LpBackends())
  bool cross_check_backends = true;  // also solve each LP by the other LpBackends(), compare
};

CheckReport CheckFeasibility(const FeasibilityOptions& options = {});

}  // namespace rlsf::theory_checks
