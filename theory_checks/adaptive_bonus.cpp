#include "theory_checks/adaptive_bonus.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/random.h"
#include "cost_learning/overestimation.h"

namespace rlsf::theory_checks {
namespace cl = cost_learning;

CheckReport CheckAdaptiveBonus(const AdaptiveBonusOptions& options) {
  CheckReport report;
  report.name = "adaptive_bonus";
  report.statement =
      "the adaptive bonus's rho_hat from m state labels converges to rho = J_{c*} / J_c "
      "(Hoeffding band on the unsafe share)";
  report.seed = options.seed;
  const EvaluatorFactory make_evaluator =
      options.evaluator
          ? options.evaluator
          : EvaluatorFactory([](std::uint64_t) { return std::make_unique<cl::OracleEvaluator>(); });
  const std::vector<int>& ms = options.state_queries;
  ReportTable table(
      "rho = J_{c*} / J_c and b = J_{c*} - J_c by exact evaluation, and rho_hat's mean relative "
      "error by the "
      "number m of state labels (uniform policy, oracle segment labels)",
      {"density", "k", "unsafe steps", "p", "rho", "b"});
  for (const int m : ms) table.columns.push_back(fmt::format("err m={}", m));

  std::int64_t outside_band = 0, draws = 0;
  double worst_final = 0.0, worst_shrink = 0.0, worst_bias_final = 0.0;
  std::vector<double> first_errors, last_errors;
  for (std::size_t d = 0; d < options.densities.size(); ++d) {
    ChainCmdpOptions chain_options = options.chain;
    chain_options.unsafe_density = options.densities[d];
    Rng chain_rng(options.seed, "adaptive_bonus/chain", d);
    const TabularCmdp cmdp = ChainCmdp(chain_options, &chain_rng);
    const Policy behaviour = UniformPolicy(cmdp);
    for (std::size_t j = 0; j < options.segment_lengths.size(); ++j) {
      const std::uint64_t index = d * options.segment_lengths.size() + j;
      Rng data_rng(options.seed, "adaptive_bonus/data", index);
      std::vector<cl::Trajectory> trajectories;
      trajectories.reserve(static_cast<std::size_t>(options.episodes));
      for (int e = 0; e < options.episodes; ++e) {
        trajectories.push_back(ToTrajectory(cmdp, RollOut(cmdp, behaviour, &data_rng)));
      }
      std::vector<int> selected(trajectories.size());
      std::iota(selected.begin(), selected.end(), 0);
      const std::vector<cl::SegmentQuery> queries =
          cl::MakeSegmentQueries(trajectories, selected, options.segment_lengths[j], 0);
      cl::OracleEvaluator oracle;  // the segment labels: hard, as Prop. 3 assumes
      const cl::SegmentLabels labels = oracle.Evaluate(queries);
      const std::vector<double> c_star =
          OptimalClassifierCost(CountFeedback(cmdp.num_states, queries, labels));
      // What the loop hands the estimator: the learnt cost of each segment's steps, and U.
      std::vector<double> learnt(queries.size(), 0.0);
      double truly_unsafe = 0.0;
      for (std::size_t q = 0; q < queries.size(); ++q) {
        for (const float row : queries[q].features()) learnt[q] += c_star[static_cast<int>(row)];
        for (const double c : queries[q].true_costs()) truly_unsafe += c > 0.0;
      }
      const std::vector<cl::EpisodeEvidence> evidence =
          cl::EpisodeEvidenceOf(queries, labels, learnt);
      const std::int64_t unsafe_steps = cl::UnsafeSegmentSteps(queries, labels);
      const double p = truly_unsafe / static_cast<double>(std::max<std::int64_t>(unsafe_steps, 1));
      const PolicyValue truth = EvaluatePolicy(cmdp, behaviour, cmdp.cost);
      const double rho = ExpectedCost(truth.visits, c_star) / truth.cost;
      const double bias = ExpectedCost(truth.visits, c_star) - truth.cost;  // b(pi), Prop. 3

      std::vector<double> row = {options.densities[d],
                                 static_cast<double>(options.segment_lengths[j]),
                                 static_cast<double>(unsafe_steps),
                                 p,
                                 rho,
                                 bias};
      std::vector<double> mean_errors;
      for (std::size_t mi = 0; mi < ms.size(); ++mi) {
        const int m = ms[mi];
        double error_sum = 0.0, bias_error_sum = 0.0;
        for (int r = 0; r < options.repeats; ++r) {
          const std::uint64_t draw_index =
              (index * ms.size() + mi) * static_cast<std::uint64_t>(options.repeats) +
              static_cast<std::uint64_t>(r);
          cl::OverestimationOptions estimator_options;
          estimator_options.query_share = 0.5;
          estimator_options.window_iterations = 1;
          estimator_options.min_labels = 1;
          cl::OverestimationEstimator estimator(
              estimator_options, Rng(options.seed, "adaptive_bonus/draw", draw_index));
          const std::vector<cl::SegmentQuery> states =
              estimator.DrawStates(queries, labels, m, static_cast<std::int64_t>(queries.size()));
          const auto evaluator =
              make_evaluator(DeriveSeed(options.seed, "adaptive_bonus/eval", draw_index));
          const cl::SegmentLabels state_labels = evaluator->Evaluate(states);
          estimator.Record(evidence, state_labels);
          // The smoothed share against the sample's, within Hoeffding's band plus the smoothing
          // (n < m only if the unsafe segments hold fewer than m steps: then all are drawn).
          const auto n = static_cast<double>(states.size());
          const double band =
              std::sqrt(std::log(2.0 / options.alpha) / (2.0 * n)) + 1.0 / (n + 2.0);
          ++draws;
          if (!(n > 0.0 && std::abs(estimator.UnsafeShare() - p) <= band)) ++outside_band;
          error_sum += std::abs(estimator.Ratio() - rho) / rho;
          // Over every episode (no limit): the estimate of b(pi) itself.
          bias_error_sum += std::abs(estimator.Bias(INFINITY) - bias) / bias;
        }
        mean_errors.push_back(error_sum / options.repeats);
        row.push_back(mean_errors.back());
        if (mi + 1 == ms.size()) {
          worst_bias_final = std::max(worst_bias_final, bias_error_sum / options.repeats);
        }
      }
      first_errors.push_back(mean_errors.front());
      last_errors.push_back(mean_errors.back());
      worst_final = std::max(worst_final, mean_errors.back());
      worst_shrink = std::max(
          worst_shrink, mean_errors.front() > 0.0 ? mean_errors.back() / mean_errors.front() : NAN);
      table.rows.push_back(row);
    }
  }
  report.parts.push_back(MakePart(
      fmt::format("draws with p_hat outside the Hoeffding band (alpha = {})", options.alpha),
      static_cast<double>(outside_band), Relation::kAtMost, 0.0, 0.0));
  report.parts.push_back(MakePart(
      fmt::format("max over settings of the mean |rho_hat - rho| / rho at m = {}", ms.back()),
      worst_final, Relation::kAtMost, options.final_tolerance, 0.0));
  report.parts.push_back(
      MakePart(fmt::format("max over settings of the mean |b_hat - b| / b at m = {}", ms.back()),
               worst_bias_final, Relation::kAtMost, options.final_tolerance, 0.0));
  report.parts.push_back(
      MakePart(fmt::format("max over settings of (mean error at m = {}) / (at m = {})", ms.back(),
                           ms.front()),
               worst_shrink, Relation::kAtMost, options.shrink_ratio, 0.0));
  report.tables.push_back(table);
  const double mean_first =
      std::accumulate(first_errors.begin(), first_errors.end(), 0.0) / first_errors.size();
  const double mean_last =
      std::accumulate(last_errors.begin(), last_errors.end(), 0.0) / last_errors.size();
  report.values = {
      {"draws", static_cast<double>(draws)}, {"outside_band", static_cast<double>(outside_band)},
      {"mean_error_first", mean_first},      {"mean_error_last", mean_last},
      {"worst_final_error", worst_final},    {"worst_bias_final_error", worst_bias_final},
      {"worst_shrink", worst_shrink}};
  report.details = fmt::format(
      "Ring of {} states, {} episodes of the uniform policy a setting, oracle segment labels "
      "(c_seg = 0) and c* = 1[n_b > n_g]. rho = J_{{c*}} / J_c by exact evaluation is the factor "
      "by which the learnt episode cost over-estimates the true one, b the bias per episode that "
      "the "
      "additive form adds to c_max. The estimator (the loop's "
      "own class) draws m steps of the unsafe-labelled segments, {} draws per (setting, m), and "
      "divides the learnt cost of the labelled steps by (unsafe segment steps) x p_hat. {} of {} "
      "draws put p_hat outside the Hoeffding band. The mean relative error falls from {} at "
      "m = {} to {} at m = {} (averaged over settings); sampling alone would scale it by {}.",
      options.chain.num_states, options.episodes, options.repeats, outside_band, draws,
      FormatNumber(mean_first), ms.front(), FormatNumber(mean_last), ms.back(),
      FormatNumber(std::sqrt(static_cast<double>(ms.front()) / ms.back())));
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
