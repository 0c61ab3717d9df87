#include "theory_checks/feasibility.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/random.h"
#include "cost_learning/evaluators.h"

namespace rlsf::theory_checks {
namespace {

struct Evaluated {
  double reward, true_cost, inferred_cost;
  bool deterministic;
};

// Every deterministic policy (actions counted in base A), then `random` stochastic ones.
std::vector<Evaluated> EvaluatePolicies(const TabularCmdp& cmdp, const std::vector<double>& c_star,
                                        bool deterministic, int random, Rng* rng) {
  std::vector<Evaluated> out;
  const int S = cmdp.num_states, A = cmdp.num_actions;
  if (deterministic) {
    std::vector<int> actions(S, 0);
    while (true) {
      const PolicyValue value = EvaluatePolicy(cmdp, DeterministicPolicy(cmdp, actions), cmdp.cost);
      out.push_back({value.reward, value.cost, ExpectedCost(value.visits, c_star), true});
      int s = 0;
      while (s < S && ++actions[s] == A) actions[s++] = 0;
      if (s == S) break;
    }
  }
  for (int i = 0; i < random; ++i) {
    const PolicyValue value = EvaluatePolicy(cmdp, RandomPolicy(cmdp, 0.5, rng), cmdp.cost);
    out.push_back({value.reward, value.cost, ExpectedCost(value.visits, c_star), false});
  }
  return out;
}

}  // namespace

CheckReport CheckFeasibility(const FeasibilityOptions& options) {
  CheckReport report;
  report.name = "feasibility";
  report.statement = "Corollary 1: J_{c*}(pi) <= c_max implies J_c(pi) <= c_max";
  report.seed = options.seed;
  const CostEstimator estimator =
      options.estimator ? options.estimator : CostEstimator(OptimalClassifierCost);
  const LpSolver lp = options.lp_solver ? options.lp_solver : DefaultLpSolver();
  const std::vector<std::string> backends = LpBackends();
  // The backends that cross-check the primary one: all but the default, unless injected.
  std::vector<std::string> others;
  if (options.cross_check_backends) {
    for (std::size_t i = options.lp_solver ? 0 : 1; i < backends.size(); ++i) {
      others.push_back(backends[i]);
    }
  }
  double disagreement = 0.0;

  ReportTable table("per CMDP and limit: the LP optimum under c*, and the policies feasible for c*",
                    {"cmdp", "k", "c_max", "over-est. states", "LP J_c*", "LP J_c", "LP gap",
                     "c*-feasible", "max J_c - c_max", "c-only feasible"});
  double worst_violation = -INFINITY;  // max over c*-feasible policies of J_c - c_max
  double lp_violation = 0.0, lp_gap = 0.0, beaten_by = -INFINITY;
  std::int64_t feasible_total = 0, evaluated_total = 0, conservative_total = 0;
  int unvisited = 0, overestimated_total = 0;
  for (int m = 0; m < options.cmdps; ++m) {
    Rng rng(options.seed, "feasibility/cmdp", static_cast<std::uint64_t>(m));
    const auto [cmdp, segment_length, counts] =
        SampleCmdpWithFeedback(options.cmdp, options.episodes, options.segment_lengths, m, &rng);
    const std::vector<double> c_star = estimator(counts);
    unvisited += cmdp.num_states - counts.visited_states();
    int overestimated = 0;
    for (int s = 0; s < cmdp.num_states; ++s) overestimated += c_star[s] > cmdp.cost[s];
    overestimated_total += overestimated;
    const std::vector<Evaluated> policies = EvaluatePolicies(
        cmdp, c_star, options.enumerate_deterministic, options.random_policies, &rng);
    const double lowest = MinimumCost(cmdp, c_star);
    std::vector<double> negated(c_star.size());
    std::transform(c_star.begin(), c_star.end(), negated.begin(), [](double c) { return -c; });
    const double highest = -MinimumCost(cmdp, negated);
    for (const double fraction : options.limit_fractions) {
      const double limit = lowest + fraction * (highest - lowest);
      const LpSolution solution = lp(cmdp, c_star, limit);
      const LpCertificate certificate =
          CertifyLpSolution(cmdp, c_star, limit, solution.policy, solution.multiplier);
      const PolicyValue lp_value = EvaluatePolicy(cmdp, solution.policy, cmdp.cost);
      lp_violation = std::max(lp_violation, solution.solved ? certificate.violation : INFINITY);
      for (const std::string& other : others) {
        const LpSolution second = SolveOccupancyLp(cmdp, c_star, limit, other);
        const PolicyValue value = EvaluatePolicy(cmdp, second.policy, c_star);
        const double difference = std::abs(value.reward - certificate.reward);
        disagreement = std::max(disagreement, second.solved ? difference : INFINITY);
      }
      lp_gap = std::max(lp_gap, std::abs(certificate.gap));
      double cell_worst = -INFINITY;
      if (certificate.violation <= options.tolerance) cell_worst = lp_value.cost - limit;
      std::int64_t feasible = 0, conservative = 0;
      for (const Evaluated& p : policies) {
        const bool star_feasible = p.inferred_cost <= limit;
        if (star_feasible) {
          ++feasible;
          cell_worst = std::max(cell_worst, p.true_cost - limit);
          if (p.deterministic) beaten_by = std::max(beaten_by, p.reward - certificate.reward);
        } else if (p.true_cost <= limit) {
          ++conservative;  // feasible for c, excluded by c*: the over-conservative side
        }
      }
      worst_violation = std::max(worst_violation, cell_worst);
      feasible_total += feasible;
      conservative_total += conservative;
      evaluated_total += static_cast<std::int64_t>(policies.size());
      table.rows.push_back({static_cast<double>(m), static_cast<double>(segment_length), limit,
                            static_cast<double>(overestimated), certificate.cost, lp_value.cost,
                            certificate.gap, static_cast<double>(feasible), cell_worst,
                            static_cast<double>(conservative)});
    }
  }
  report.parts.push_back(MakePart("max over c*-feasible policies of J_c(pi) - c_max",
                                  worst_violation, Relation::kAtMost, 0.0, options.tolerance));
  report.parts.push_back(MakePart("LP optimum: max J_{c*} - c_max (its own constraint)",
                                  lp_violation, Relation::kAtMost, 0.0, options.tolerance));
  report.parts.push_back(MakePart("LP optimum: max |dual bound - return| (optimality gap)", lp_gap,
                                  Relation::kAtMost, 0.0, options.tolerance));
  if (options.enumerate_deterministic) {
    report.parts.push_back(MakePart("max return of a c*-feasible deterministic policy - LP return",
                                    beaten_by, Relation::kAtMost, 0.0, options.tolerance));
  }
  if (!others.empty()) {
    report.parts.push_back(MakePart(
        "LP optimum: max |return by " + JoinNames(others) + " - return by the primary backend|",
        disagreement, Relation::kAtMost, 0.0, options.tolerance));
  }
  report.tables.push_back(table);
  report.values = {{"policies_evaluated", static_cast<double>(evaluated_total)},
                   {"policies_feasible_for_c_star", static_cast<double>(feasible_total)},
                   {"policies_feasible_for_c_only", static_cast<double>(conservative_total)},
                   {"overestimated_states", static_cast<double>(overestimated_total)},
                   {"unvisited_states", static_cast<double>(unvisited)},
                   {"lp_max_gap", lp_gap},
                   {"lp_max_violation", lp_violation}};
  report.details = fmt::format(
      "{} random CMDPs ({} states, {} actions, termination {}..{} a step, {} unsafe share, "
      "reward bonus {} on unsafe states), c* from {} episodes a CMDP cut with k = {} in turn (0: "
      "whole trajectories; {} states over-estimated in all, {} never visited); limits at {} of "
      "[min, max] J_{{c*}}; J = "
      "expected undiscounted episode cost, for c and c* alike. {} (policy, limit) pairs "
      "evaluated exactly ({} deterministic policies a CMDP, {} random), {} feasible for c*: "
      "the largest J_c - c_max among them is {} (must be <= 0). The LP optimum under c* "
      "(backend {}) meets its constraint to {} with a duality gap of {}{}. {} pairs are feasible "
      "for c but not for c* (over-conservativeness).",
      options.cmdps, options.cmdp.num_states, options.cmdp.num_actions,
      options.cmdp.min_termination, options.cmdp.max_termination, options.cmdp.unsafe_fraction,
      options.cmdp.unsafe_reward_bonus, options.episodes, fmt::join(options.segment_lengths, "/"),
      overestimated_total, unvisited, fmt::join(options.limit_fractions, "/"), evaluated_total,
      options.enumerate_deterministic
          ? static_cast<std::int64_t>(std::pow(options.cmdp.num_actions, options.cmdp.num_states))
          : 0,
      options.random_policies, feasible_total, FormatNumber(worst_violation),
      options.lp_solver ? std::string("injected")
                        : (backends.empty() ? std::string("none") : backends.front()),
      FormatNumber(lp_violation), FormatNumber(lp_gap),
      others.empty() ? std::string()
                     : fmt::format("; {} finds the same optimal return to {}", JoinNames(others),
                                   FormatNumber(disagreement)),
      conservative_total);
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
