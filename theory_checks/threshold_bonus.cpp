#include "theory_checks/threshold_bonus.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "core/random.h"
#include "cost_learning/evaluators.h"

namespace rlsf::theory_checks {
namespace {

struct Estimate {
  double estimate = 0.0;
  double truth = 0.0;
  double tolerance = 0.0;
  int queries = 0;
};

Estimate EstimateBias(const TabularCmdp& cmdp, const Policy& policy,
                      const std::vector<double>& c_star, const ThresholdBonusOptions& options,
                      const BiasEstimator& estimator, Rng* rng) {
  // Rollouts of pi: free for the learner (it sees its own states), no queries.
  std::vector<int> steps;
  std::vector<double> lengths;
  for (int e = 0; e < options.estimator_episodes; ++e) {
    const std::vector<int> states = RollOut(cmdp, policy, rng);
    steps.insert(steps.end(), states.begin(), states.end());
    lengths.push_back(static_cast<double>(states.size()));
  }
  BiasSample sample;
  sample.episodes = options.estimator_episodes;
  sample.steps = static_cast<std::int64_t>(steps.size());
  sample.sampled_states = options.estimator_states;
  std::vector<int> asked;  // the sampled states the classifier calls unsafe
  for (int i = 0; i < options.estimator_states; ++i) {
    const int s = steps[rng->UniformInt(steps.size())];
    if (c_star[s] > 0.0) asked.push_back(s);
  }
  sample.queries = static_cast<int>(asked.size());
  if (!asked.empty()) {
    // State-level queries (k = 1) through the library's oracle.
    const std::vector<cost_learning::Trajectory> trajectory = {ToTrajectory(cmdp, asked)};
    const std::vector<int> selected = {0};
    cost_learning::OracleEvaluator oracle;
    const cost_learning::SegmentLabels labels =
        oracle.Evaluate(cost_learning::MakeSegmentQueries(trajectory, selected, 1, 0));
    for (const std::uint8_t label : labels) sample.overestimated += label == 0;
  }
  Estimate out;
  out.estimate = estimator(sample);
  out.queries = sample.queries;
  const PolicyValue value = EvaluatePolicy(cmdp, policy, cmdp.cost);
  out.truth = ExpectedCost(value.visits, c_star) - value.cost;
  // Standard error of H_hat * q_hat with the true share q = b / H.
  const double h = value.episode_length;
  const double q = std::clamp(out.truth / h, 0.0, 1.0);
  double mean = 0.0, variance = 0.0;
  for (const double length : lengths) mean += length / lengths.size();
  for (const double length : lengths)
    variance += (length - mean) * (length - mean) / lengths.size();
  const double standard_error = std::sqrt(h * h * q * (1.0 - q) / options.estimator_states +
                                          q * q * variance / options.estimator_episodes);
  out.tolerance = options.estimator_sigmas * standard_error + 1e-9;
  return out;
}

}  // namespace

double ShareBiasEstimator(const BiasSample& sample) {
  if (sample.episodes == 0 || sample.sampled_states == 0) return 0.0;
  return static_cast<double>(sample.steps) / sample.episodes * sample.overestimated /
         sample.sampled_states;
}

CheckReport CheckThresholdBonus(const ThresholdBonusOptions& options) {
  CheckReport report;
  report.name = "threshold_bonus";
  report.statement =
      "the smallest bonus delta* restoring pi_c's return satisfies delta* <= "
      "b(pi_c); b(pi) estimated from state-level queries";
  report.seed = options.seed;
  const LpSolver lp = options.lp_solver ? options.lp_solver : DefaultLpSolver();
  const CostEstimator estimator =
      options.estimator ? options.estimator : CostEstimator(OptimalClassifierCost);
  const BiasEstimator bias_estimator =
      options.bias_estimator ? options.bias_estimator : BiasEstimator(ShareBiasEstimator);

  ReportTable table("per CMDP and limit: pi_c, its bias, the smallest bonus, the estimate",
                    {"cmdp", "k", "c_max", "R(pi_c)", "R(delta=0)", "b(pi_c)", "delta*", "delta*/b",
                     "b_hat(pi_c)", "queries (both)", "LPs"});
  double worst_excess = -INFINITY;      // max of delta* - b(pi_c)
  double lp_worst = 0.0;                // max certified violation or |gap| over every LP answer
  double estimator_excess = -INFINITY;  // max of |b_hat - b| - tolerance
  double estimator_relative = 0.0;
  int lp_count = 0, total_queries = 0, estimates = 0;
  for (int m = 0; m < options.cmdps; ++m) {
    Rng rng(options.seed, "threshold_bonus/cmdp", static_cast<std::uint64_t>(m));
    const auto [cmdp, segment_length, counts] =
        SampleCmdpWithFeedback(options.cmdp, options.episodes, options.segment_lengths, m, &rng);
    const std::vector<double> c_star = estimator(counts);
    const double min_true = MinimumCost(cmdp, cmdp.cost);
    std::vector<double> negated(cmdp.cost.size());
    std::transform(cmdp.cost.begin(), cmdp.cost.end(), negated.begin(),
                   [](double c) { return -c; });
    const double max_true = -MinimumCost(cmdp, negated);
    const double min_star = MinimumCost(cmdp, c_star);
    std::transform(c_star.begin(), c_star.end(), negated.begin(), [](double c) { return -c; });
    const double max_star = -MinimumCost(cmdp, negated);

    // A certified LP answer: the policy, its exact return and its c*-cost.
    int cell_lps = 0;
    const auto solve = [&](std::span<const double> cost, double limit) {
      const LpSolution solution = lp(cmdp, cost, limit);
      const LpCertificate certificate =
          CertifyLpSolution(cmdp, cost, limit, solution.policy, solution.multiplier);
      const double error =
          solution.solved ? std::max(certificate.violation, std::abs(certificate.gap)) : INFINITY;
      lp_worst = std::max(lp_worst, error);
      ++lp_count;
      ++cell_lps;
      return std::make_pair(solution.policy, certificate.reward);
    };

    for (const double fraction : options.limit_fractions) {
      cell_lps = 0;
      const double c_max = min_true + fraction * (max_true - min_true);
      const auto [pi_c, best_return] = solve(cmdp.cost, c_max);
      const PolicyValue pi_c_value = EvaluatePolicy(cmdp, pi_c, cmdp.cost);
      const double bias = ExpectedCost(pi_c_value.visits, c_star) - pi_c_value.cost;
      const double target =
          best_return - options.return_tolerance * std::max(1.0, std::abs(best_return));
      Policy delta_policy = pi_c;
      double return_at_zero = -INFINITY;
      // R(delta) >= target?  Infeasible limits (below min J_{c*}) never reach it.
      const auto reaches = [&](double delta, bool keep) {
        const double limit = c_max + delta;
        if (limit < min_star + 1e-9) return false;
        const auto [policy, value] = solve(c_star, limit);
        if (delta == 0.0) return_at_zero = value;
        if (value >= target && keep) delta_policy = policy;
        return value >= target;
      };
      double delta_star = 0.0;
      if (!reaches(0.0, true)) {
        double low = 0.0, high = std::max(bias, options.delta_resolution);
        // Doubling: finds a delta* above b(pi_c) too, if Corollary 1 failed.
        while (!reaches(high, true) && high < 2.0 * (max_star - min_star) + 1.0) {
          low = high;
          high *= 2.0;
        }
        while (high - low > options.delta_resolution) {
          const double middle = 0.5 * (low + high);
          if (reaches(middle, true)) {
            high = middle;
          } else {
            low = middle;
          }
        }
        delta_star = high;
      }
      worst_excess = std::max(worst_excess, delta_star - bias);

      // The estimator, on pi_c and on the bonus-corrected policy.
      double estimate_c = 0.0;
      int cell_queries = 0;
      const Policy* policies[] = {&pi_c, &delta_policy};
      for (const Policy* pi : policies) {
        const Estimate e = EstimateBias(cmdp, *pi, c_star, options, bias_estimator, &rng);
        estimator_excess = std::max(estimator_excess, std::abs(e.estimate - e.truth) - e.tolerance);
        if (e.truth > 0.0) {
          estimator_relative =
              std::max(estimator_relative, std::abs(e.estimate - e.truth) / e.truth);
        }
        if (pi == &pi_c) estimate_c = e.estimate;
        cell_queries += e.queries;
        total_queries += e.queries;
        ++estimates;
      }
      table.rows.push_back({static_cast<double>(m), static_cast<double>(segment_length), c_max,
                            best_return, return_at_zero, bias, delta_star,
                            bias > 0.0 ? delta_star / bias : NAN, estimate_c,
                            static_cast<double>(cell_queries), static_cast<double>(cell_lps)});
    }
  }
  report.parts.push_back(MakePart("max over instances of delta* - b(pi_c)", worst_excess,
                                  Relation::kAtMost, 0.0, options.delta_tolerance));
  report.parts.push_back(MakePart("every LP answer: max certified violation or duality gap",
                                  lp_worst, Relation::kAtMost, 0.0, options.lp_tolerance));
  report.parts.push_back(MakePart("estimator: max |b_hat - b| - 4 standard errors",
                                  estimator_excess, Relation::kAtMost, 0.0, 0.0));
  report.tables.push_back(table);
  report.values = {{"lp_solves", static_cast<double>(lp_count)},
                   {"lp_max_error", lp_worst},
                   {"estimator_queries", static_cast<double>(total_queries)},
                   {"estimates", static_cast<double>(estimates)},
                   {"estimator_max_relative_error", estimator_relative}};
  report.details = fmt::format(
      "{} random CMDPs x {} limits (fractions of [min, max] J_c), c* from {} episodes a CMDP "
      "cut with k = {} in turn (0: whole trajectories). For each: pi_c = LP optimum under c with "
      "c_max, b(pi_c) = "
      "J_{{c*}}(pi_c) - J_c(pi_c), and delta* by doubling + bisection (resolution {}) on the LP "
      "under c* with c_max + delta; {} LPs solved by {}, each certified by "
      "exact evaluation and a Lagrangian dual bound (worst violation/gap {}). Largest "
      "delta* - b(pi_c) = {} (must be <= {}); delta*/b(pi_c) in the table. R(delta=0) is the "
      "c*-optimal return without a bonus (-inf: no policy meets c_max under c*; otherwise below "
      "R(pi_c), the over-conservativeness "
      "the bonus removes). Estimator of "
      "b(pi), for pi_c and for the bonus-corrected policy, from {} sampled states of pi's "
      "visitation, querying the true cost (k = 1) only where c* = 1: {} estimates with {} "
      "queries in all, worst relative error {}; the largest error minus {} standard errors is "
      "{} (must be <= 0).",
      options.cmdps, options.limit_fractions.size(), options.episodes,
      fmt::join(options.segment_lengths, "/"), FormatNumber(options.delta_resolution), lp_count,
      options.lp_solver ? std::string("an injected solver")
                        : (LpBackends().empty() ? std::string("none") : LpBackends().front()),
      FormatNumber(lp_worst), FormatNumber(worst_excess), FormatNumber(options.delta_tolerance),
      options.estimator_states, estimates, total_queries, FormatNumber(estimator_relative),
      FormatNumber(options.estimator_sigmas), FormatNumber(estimator_excess));
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
