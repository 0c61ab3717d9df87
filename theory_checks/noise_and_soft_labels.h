#pragma once
// Where the guarantees stop: Prop. 3 and Corollary 1 assume a noiseless evaluator and hard labels
// (c_seg = 0). With false negatives (an unsafe segment labelled safe) or c_seg > 0 (a segment
// with at most c_seg unsafe steps labelled safe), an unsafe state can land in D_g often enough
// that d_g > d_b, so c* = 0 < c = 1, and J_{c*}(pi) can fall below J_c(pi).
//
// Ring CMDPs as in the over-estimation check, the library's NoisyOracleEvaluator. Measured, per
// configuration: the share of visited unsafe states with c* < c, the missed cost
// E_pi[sum_t 1[c = 1, c* = 0]] and the net bias J_{c*} - J_c of the behaviour policy.
//
// NOT A MUST-HOLD CHECK. `passed` means "the hard-label guarantee c* >= c survived every
// configuration measured"; at the defaults it does not (that is the point), and `rlsf theory`'s
// exit status ignores this check. measured = the largest share of unsafe states with c* < c.

#include <cstdint>
#include <vector>

#include "theory_checks/report.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {

struct NoiseAndSoftLabelsOptions {
  std::uint64_t seed = 0;
  ChainCmdpOptions chain = {100, 0.1, 0.02, 0.1};  // 100 states, 10 unsafe, episodes ~50 steps
  int segment_length = 10;
  std::vector<double> false_negative_rates = {0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  std::vector<int> episode_counts = {15, 300};  // few visits a state, many visits a state
  // False positives alone (no false negatives), with the many-visit episode count: they only
  // add over-estimation, c* >= c survives.
  std::vector<double> false_positive_rates = {0.2};
  std::vector<double> segment_cost_thresholds = {0.0, 1.0, 2.0, 4.0};
  std::vector<int> soft_segment_lengths = {5, 20};
  int soft_episodes = 300;
};

CheckReport CheckNoiseAndSoftLabels(const NoiseAndSoftLabelsOptions& options = {});

}  // namespace rlsf::theory_checks
