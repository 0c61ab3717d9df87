#pragma once
// The adaptive threshold bonus (cost_learning/overestimation.h) converges to the true
// over-estimation (the ratio rho and the bias b of Prop. 3) as its state-level queries grow.
//
// Ring CMDPs (tabular_cmdp.h) at several violation densities; episodes of the uniform policy cut
// into segments of length k and labelled by the oracle (hard labels); c* the optimal classifier of
// those labels (Prop. 2). The true over-estimation of the learnt episode cost is, by exact policy
// evaluation, rho = J_{c*}(pi) / J_c(pi). The library's OverestimationEstimator is handed what the
// loop hands it (the learnt cost of the labelled steps, the steps of the unsafe segments) and m
// state-level labels of steps drawn from the unsafe segments, for growing m, over repeated draws.
//
// Parts: (1) every draw's unsafe share p_hat lies in the Hoeffding band around the sample's true
// share p: |p_hat - p| <= sqrt(ln(2 / alpha) / (2 m)) + 1 / (m + 2) (the second term: the
// Beta(1, 1) smoothing; draws without replacement obey Hoeffding's bound too); (2) the mean
// relative error |rho_hat - rho| / rho at the largest m is at most `final_tolerance`, and (3) so is
// that of b_hat over every episode (no limit) against b = J_{c*} - J_c per episode; (4) rho_hat's
// falls with m: the mean error at the largest m over that at the smallest is at most `shrink_ratio`
// (pure sampling error would give sqrt(m_min / m_max)).

#include <cstdint>
#include <vector>

#include "theory_checks/overestimation.h"
#include "theory_checks/report.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {

struct AdaptiveBonusOptions {
  std::uint64_t seed = 0;
  ChainCmdpOptions chain;  // 40 states, termination 0.02
  std::vector<double> densities = {0.05, 0.1, 0.2};
  std::vector<int> segment_lengths = {5, 20};
  int episodes = 2000;                                       // the labelled rollouts of a setting
  std::vector<int> state_queries = {8, 32, 128, 512, 2048};  // m, growing
  int repeats = 20;              // independent draws of the m states per (setting, m)
  double alpha = 1e-4;           // the Hoeffding band's miss probability per draw
  double final_tolerance = 0.1;  // a tenth of rho (seeds 0-5 measured 0.035-0.059)
  double shrink_ratio = 0.25;
  EvaluatorFactory evaluator;  // who gives the state-level labels; empty: the oracle
};

CheckReport CheckAdaptiveBonus(const AdaptiveBonusOptions& options = {});

}  // namespace rlsf::theory_checks
