#include "theory_checks/overestimation.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/random.h"

namespace rlsf::theory_checks {

double Prop3BiasFormula(const BiasInputs& inputs) {
  double bias = 0.0;
  for (std::size_t s = 0; s < inputs.visits.size(); ++s) {
    if (inputs.true_cost[s] == 0.0 && inputs.n_bad[s] > inputs.n_good[s]) bias += inputs.visits[s];
  }
  return bias;
}

CheckReport CheckOverestimation(const OverestimationOptions& options) {
  CheckReport report;
  report.name = "overestimation";
  report.statement =
      "Prop. 3: c* >= c on visited states under hard labels; b(pi) = "
      "E_pi[sum_t 1[c = 0, d_b > d_g]] >= 0";
  report.seed = options.seed;
  const CostEstimator estimator =
      options.estimator ? options.estimator : CostEstimator(OptimalClassifierCost);
  const BiasFormula formula =
      options.bias_formula ? options.bias_formula : BiasFormula(Prop3BiasFormula);
  const EvaluatorFactory make_evaluator =
      options.evaluator ? options.evaluator : EvaluatorFactory([](std::uint64_t) {
        return std::make_unique<cost_learning::OracleEvaluator>();
      });

  ReportTable table(
      "b(pi) for the behaviour policy (uniform actions), by violation density "
      "and segment length (k = 0: whole trajectories)",
      {"density", "k", "segments", "safe in D_b", "J_c", "b measured", "b formula",
       "overest. share", "c*<c states"});
  int underestimated = 0;
  int visited_total = 0;
  double formula_error = 0.0;
  double state_level_bias = 0.0;
  for (std::size_t d = 0; d < options.densities.size(); ++d) {
    ChainCmdpOptions chain_options = options.chain;
    chain_options.unsafe_density = options.densities[d];
    Rng chain_rng(options.seed, "overestimation/chain", d);
    const TabularCmdp cmdp = ChainCmdp(chain_options, &chain_rng);
    const Policy behaviour = UniformPolicy(cmdp);
    const Policy other = RandomPolicy(cmdp, 1.0, &chain_rng);
    for (std::size_t j = 0; j < options.segment_lengths.size(); ++j) {
      const std::uint64_t index = d * options.segment_lengths.size() + j;
      Rng data_rng(options.seed, "overestimation/data", index);
      const auto evaluator = make_evaluator(DeriveSeed(options.seed, "overestimation/eval", index));
      FeedbackOptions feedback_options;
      feedback_options.episodes = options.episodes;
      feedback_options.segment_length = options.segment_lengths[j];
      const FeedbackCounts counts =
          CollectFeedback(cmdp, behaviour, feedback_options, *evaluator, &data_rng);
      const std::vector<double> c_star = estimator(counts);
      int cell_under = 0;
      double bad_rows = 0.0, safe_bad_rows = 0.0;  // D_b, and its truly safe states
      for (int s = 0; s < cmdp.num_states; ++s) {
        bad_rows += counts.n_bad[s];
        if (cmdp.cost[s] == 0.0) safe_bad_rows += counts.n_bad[s];
        if (counts.n_good[s] + counts.n_bad[s] == 0.0) continue;
        ++visited_total;
        cell_under += c_star[s] < cmdp.cost[s];
      }
      underestimated += cell_under;
      double cell_bias = 0.0, cell_formula = 0.0, cell_true = 0.0, cell_share = 0.0;
      for (const Policy* pi : {&behaviour, &other}) {
        const PolicyValue truth = EvaluatePolicy(cmdp, *pi, cmdp.cost);
        const double bias = ExpectedCost(truth.visits, c_star) - truth.cost;
        const double predicted = formula({truth.visits, cmdp.cost, counts.n_good, counts.n_bad});
        formula_error = std::max(
            formula_error, std::isfinite(predicted - bias) ? std::abs(predicted - bias) : INFINITY);
        if (pi == &behaviour) {
          cell_bias = bias;
          cell_formula = predicted;
          cell_true = truth.cost;
          cell_share = bias / std::max(truth.episode_length - truth.cost, 1e-300);
        }
      }
      if (options.segment_lengths[j] == 1) {
        state_level_bias = std::max(state_level_bias, std::abs(cell_bias));
      }
      table.rows.push_back({options.densities[d], static_cast<double>(options.segment_lengths[j]),
                            static_cast<double>(counts.segments),
                            bad_rows > 0.0 ? safe_bad_rows / bad_rows : NAN, cell_true, cell_bias,
                            cell_formula, cell_share, static_cast<double>(cell_under)});
    }
  }
  report.parts.push_back(MakePart("visited states with c* < c (hard labels)", underestimated,
                                  Relation::kAtMost, 0.0, 0.0));
  report.parts.push_back(MakePart("max |J_{c*} - J_c - formula| over settings and policies",
                                  formula_error, Relation::kAtMost, 0.0,
                                  options.formula_tolerance));
  const bool has_state_level =
      std::find(options.segment_lengths.begin(), options.segment_lengths.end(), 1) !=
      options.segment_lengths.end();
  if (has_state_level) {
    report.parts.push_back(
        MakePart("max |b(pi)| at k = 1", state_level_bias, Relation::kAtMost, 0.0, 1e-12));
  }
  report.tables.push_back(table);
  report.values = {{"underestimated_states", static_cast<double>(underestimated)},
                   {"visited_state_settings", static_cast<double>(visited_total)},
                   {"max_formula_error", formula_error},
                   {"state_level_bias", state_level_bias}};
  // The row with the largest share, for the text.
  double max_share = 0.0, max_share_density = 0.0, max_share_k = 0.0;
  for (const auto& row : table.rows) {
    if (row[7] > max_share) {
      max_share = row[7];
      max_share_density = row[0];
      max_share_k = row[1];
    }
  }
  report.details = fmt::format(
      "Ring of {} states, episodes of {} steps on average (termination {}), {} episodes a "
      "setting, oracle labels with c_seg = 0. Over {} (setting, visited state) pairs, {} have "
      "c* < c. The bias measured by exact evaluation (J_{{c*}} - J_c) matches the formula "
      "E_pi[sum_t 1[c = 0, n_b > n_g]] to {} (behaviour policy and a random policy). At k = 1 "
      "the bias is {}. It grows with k. The sparser the violations, the larger the share of "
      "truly safe states among D_b's pseudo-labelled states ('safe in D_b'); in absolute terms "
      "b still grows with the density, since more segments turn unsafe. The largest share of "
      "the safe steps counted as unsafe is {} (density {}, k = {}; k = 0: whole trajectories). "
      "'overest. share' = b / (expected safe steps per episode).",
      options.chain.num_states, FormatNumber(1.0 / options.chain.termination),
      options.chain.termination, options.episodes, visited_total, underestimated,
      FormatNumber(formula_error), FormatNumber(state_level_bias), FormatNumber(max_share),
      max_share_density, max_share_k);
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
