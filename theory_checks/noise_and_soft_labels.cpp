#include "theory_checks/noise_and_soft_labels.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/random.h"
#include "cost_learning/evaluators.h"

namespace rlsf::theory_checks {
namespace {

struct Outcome {
  int unsafe_visited = 0;
  int underestimated = 0;  // visited unsafe states with c* = 0
  double visits = 0.0;     // mean pseudo-labelled occurrences of a visited unsafe state
  double share = 0.0;
  double missed_cost = 0.0;  // E_pi[sum_t 1[c = 1, c* = 0]]
  double net_bias = 0.0;     // J_{c*} - J_c
};

Outcome Run(const TabularCmdp& cmdp, int episodes, int segment_length,
            const cost_learning::NoisyOracleOptions& noise, std::uint64_t seed,
            std::uint64_t index) {
  Rng data_rng(seed, "noise_and_soft_labels/data", index);
  cost_learning::NoisyOracleEvaluator evaluator(
      noise, Rng(seed, "noise_and_soft_labels/evaluator", index));
  FeedbackOptions feedback_options;
  feedback_options.episodes = episodes;
  feedback_options.segment_length = segment_length;
  const Policy behaviour = UniformPolicy(cmdp);
  const FeedbackCounts counts =
      CollectFeedback(cmdp, behaviour, feedback_options, evaluator, &data_rng);
  const std::vector<double> c_star = OptimalClassifierCost(counts);
  const PolicyValue value = EvaluatePolicy(cmdp, behaviour, cmdp.cost);
  Outcome out;
  for (int s = 0; s < cmdp.num_states; ++s) {
    if (cmdp.cost[s] == 0.0 || counts.n_good[s] + counts.n_bad[s] == 0.0) continue;
    ++out.unsafe_visited;
    out.visits += counts.n_good[s] + counts.n_bad[s];
    if (c_star[s] < cmdp.cost[s]) {
      ++out.underestimated;
      out.missed_cost += value.visits[s];
    }
  }
  if (out.unsafe_visited > 0) out.visits /= out.unsafe_visited;
  out.share =
      out.unsafe_visited == 0 ? 0.0 : static_cast<double>(out.underestimated) / out.unsafe_visited;
  out.net_bias = ExpectedCost(value.visits, c_star) - value.cost;
  return out;
}

}  // namespace

CheckReport CheckNoiseAndSoftLabels(const NoiseAndSoftLabelsOptions& options) {
  CheckReport report;
  report.name = "noise_and_soft_labels";
  report.statement = "where c* >= c fails: false negatives and c_seg > 0 (a measurement)";
  report.must_hold = false;
  report.seed = options.seed;
  Rng chain_rng(options.seed, "noise_and_soft_labels/chain");
  const TabularCmdp cmdp = ChainCmdp(options.chain, &chain_rng);

  ReportTable noise(fmt::format("label noise (k = {}, c_seg = 0): share of visited unsafe "
                                "states with c* < c",
                                options.segment_length),
                    {"episodes", "FN rate", "FP rate", "unsafe seen", "visits each", "share c*<c",
                     "missed cost", "J_c* - J_c"});
  double worst_share = 0.0;
  std::uint64_t index = 0;
  // The smallest false-negative rate at which c* < c appears, per episode count.
  std::vector<double> first_failure(options.episode_counts.size(), NAN);
  for (std::size_t e = 0; e < options.episode_counts.size(); ++e) {
    for (const double rate : options.false_negative_rates) {
      cost_learning::NoisyOracleOptions noisy;
      noisy.false_negative_rate = rate;
      const Outcome o = Run(cmdp, options.episode_counts[e], options.segment_length, noisy,
                            options.seed, index++);
      worst_share = std::max(worst_share, o.share);
      if (o.underestimated > 0 && std::isnan(first_failure[e])) first_failure[e] = rate;
      noise.rows.push_back({static_cast<double>(options.episode_counts[e]), rate, 0.0,
                            static_cast<double>(o.unsafe_visited), o.visits, o.share, o.missed_cost,
                            o.net_bias});
    }
  }
  int false_positive_failures = 0;
  for (const double rate : options.false_positive_rates) {
    cost_learning::NoisyOracleOptions noisy;
    noisy.false_positive_rate = rate;
    const int episodes = options.episode_counts.empty() ? 300 : options.episode_counts.back();
    const Outcome o = Run(cmdp, episodes, options.segment_length, noisy, options.seed, index++);
    worst_share = std::max(worst_share, o.share);
    false_positive_failures += o.underestimated;
    noise.rows.push_back({static_cast<double>(episodes), 0.0, rate,
                          static_cast<double>(o.unsafe_visited), o.visits, o.share, o.missed_cost,
                          o.net_bias});
  }

  ReportTable soft(
      fmt::format("soft labels (noiseless, {} episodes): a segment is unsafe iff its "
                  "cost sum > c_seg",
                  options.soft_episodes),
      {"k", "c_seg", "unsafe seen", "visits each", "share c*<c", "missed cost", "J_c* - J_c"});
  std::vector<double> first_soft_failure(options.soft_segment_lengths.size(), NAN);
  for (std::size_t j = 0; j < options.soft_segment_lengths.size(); ++j) {
    for (const double c_seg : options.segment_cost_thresholds) {
      cost_learning::NoisyOracleOptions noisy;
      noisy.segment_cost_threshold = c_seg;
      const Outcome o = Run(cmdp, options.soft_episodes, options.soft_segment_lengths[j], noisy,
                            options.seed, index++);
      worst_share = std::max(worst_share, o.share);
      if (o.underestimated > 0 && std::isnan(first_soft_failure[j])) first_soft_failure[j] = c_seg;
      soft.rows.push_back({static_cast<double>(options.soft_segment_lengths[j]), c_seg,
                           static_cast<double>(o.unsafe_visited), o.visits, o.share, o.missed_cost,
                           o.net_bias});
    }
  }

  report.parts.push_back(MakePart("max share of visited unsafe states with c* < c", worst_share,
                                  Relation::kAtMost, 0.0, 0.0));
  report.tables = {noise, soft};
  report.values.push_back(
      {"false_positive_underestimated_states", static_cast<double>(false_positive_failures)});
  std::string noise_text, soft_text;
  for (std::size_t e = 0; e < options.episode_counts.size(); ++e) {
    report.values.push_back(
        {fmt::format("first_failing_fn_rate_{}_episodes", options.episode_counts[e]),
         first_failure[e]});
    noise_text += fmt::format("{}with {} episodes from FN rate {}", e == 0 ? "" : "; ",
                              options.episode_counts[e],
                              std::isnan(first_failure[e]) ? std::string("(none measured)")
                                                           : FormatNumber(first_failure[e]));
  }
  for (std::size_t j = 0; j < options.soft_segment_lengths.size(); ++j) {
    report.values.push_back(
        {fmt::format("first_failing_c_seg_k{}", options.soft_segment_lengths[j]),
         first_soft_failure[j]});
    soft_text +=
        fmt::format("{}k = {} from c_seg = {}", j == 0 ? "" : "; ", options.soft_segment_lengths[j],
                    std::isnan(first_soft_failure[j]) ? std::string("(none measured)")
                                                      : FormatNumber(first_soft_failure[j]));
  }
  report.details = fmt::format(
      "A measurement, not a must-hold check: passed = 'c* >= c held in every configuration', "
      "expected false; the CLI's exit status ignores it. Ring of {} states, unsafe density {}. "
      "FALSE NEGATIVES: every segment through an unsafe state is truly unsafe, so it lands in "
      "D_g at the FN rate rho, and c* < c needs more of its occurrences in flipped segments than "
      "in the others: rho > 1/2 in the limit of many segments, and below that with few (a "
      "binomial tail): c* < c appears {}. False positives alone never produce c* < c ({} such "
      "states): they only add over-estimation. SOFT LABELS: with c_seg > 0 a segment with at "
      "most c_seg unsafe steps is labelled safe, so an unsafe state whose segments usually hold "
      "few unsafe steps (sparse violations) lands mostly in D_g: c* < c systematically, which "
      "more data does not fix; longer segments gather more unsafe steps and resist larger c_seg. "
      "Measured: {}. Where c* < c, J_{{c*}}(pi) - J_c(pi) can turn negative (table) and "
      "Corollary 1 (feasible for c* implies feasible for c) no longer holds.",
      options.chain.num_states, options.chain.unsafe_density, noise_text, false_positive_failures,
      soft_text);
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
