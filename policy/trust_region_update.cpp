#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"
#include "policy/update_forms.h"
#include "solvers/kkt.h"

namespace rlsf::policy {
namespace {

// A constraint within this of its bound counts as active for the KKT multiplier estimate.
constexpr double kMultiplierActiveTolerance = 1e-5;

}  // namespace

void TrustRegionActorUpdate(const UpdateOptions& options, const UpdateContext& context,
                            UpdateBatch batch, GaussianPolicy* policy, PolicyWorkspace* workspace,
                            Eigen::VectorXd* x_out, UpdateReport* report) {
  Eigen::VectorXd& x = *x_out;
  const std::size_t n = policy->num_parameters();
  const bool use_cost = batch.cost_advantages != nullptr;
  // The trust-region NLP.
  if (options.solver == "nlopt-slsqp" &&
      static_cast<std::int64_t>(n) > options.max_slsqp_parameters) {
    throw InputError("update.solver", "nlopt-slsqp",
                     fmt::format("ipopt or nlopt-mma for a policy of {} parameters (SLSQP's "
                                 "dense quasi-Newton matrix is for at most {})",
                                 n, options.max_slsqp_parameters));
  }
  if (use_cost && !std::isfinite(context.episode_cost)) {
    // No episode finished in this rollout: no J_c(theta_old), so no cost constraint this time.
    batch.cost_advantages = nullptr;
    report->stop_reason = "no finished episode in the rollout: cost constraint left out";
  }
  const bool constrained = batch.cost_advantages != nullptr;
  TrustRegionOptions trust;
  trust.max_kl = options.max_kl;
  trust.entropy_coefficient = options.entropy_coefficient;
  trust.entropy = options.entropy;
  trust.episode_cost = context.episode_cost;
  trust.cost_limit = context.cost_limit;
  trust.parameter_box = options.parameter_box;
  if (trust.parameter_box == 0.0 && options.solver != "nlopt-slsqp") trust.parameter_box = 1.0;
  double scale = options.cost_surrogate_scale;
  if (scale == 0.0) scale = constrained ? context.mean_episode_length : 1.0;
  if (constrained && (!std::isfinite(scale) || !(scale > 0.0))) {
    throw InputError("mean episode length", fmt::format("{}", scale),
                     "a positive value (the cost surrogate's scale S; or set "
                     "update.cost_surrogate_scale)");
  }
  trust.cost_surrogate_scale = scale;
  report->cost_surrogate_scale = constrained ? scale : std::nan("");
  const auto minimizer = solvers::CreateMinimizer(options.solver);
  solvers::Options solver_options = options.solver_options;
  solver_options.callback = nullptr;

  const TrustRegionProblem problem(policy, batch, trust, workspace);
  const std::vector<double> old_parameters = problem.old_parameters();
  report->before = problem.Measure(x.data());
  report->actor_loss_before = report->before.objective;
  // Never leave the trust region: a point beyond delta_KL (solver tolerances, or a budget that
  // ran out) is pulled back along the segment from theta_old.
  auto pull_back = [&](const TrustRegionProblem& measure) {
    const ActorStatistics at_x = measure.Measure(x.data());
    if (at_x.kl <= options.max_kl && std::isfinite(at_x.objective)) return;
    Eigen::VectorXd pulled;
    PullBack(
        old_parameters, x, options.max_kl, 30,
        [&](const Eigen::VectorXd& p) { return measure.Measure(p.data()).kl; }, &pulled);
    x = pulled;
    report->kl_backtracked = true;
  };
  // The solver's multipliers, or (when it gave none: no convergence, or infeasible by its own
  // tolerance before the pull-back) a least-squares KKT estimate at the final point.
  auto multipliers = [&](const TrustRegionProblem& measure, const solvers::Summary& summary) {
    Eigen::VectorXd values = summary.inequality_multipliers;
    report->multiplier_source = summary.multiplier_source;
    if (summary.multiplier_source == solvers::MultiplierSource::kNone ||
        values.size() != measure.NumInequalityConstraints()) {
      const solvers::PointAnalysis point = solvers::AnalyzePoint(measure, x);
      if (!point.evaluated) return values;
      values =
          solvers::EstimateMultipliers(point, x, kMultiplierActiveTolerance).inequality_multipliers;
      report->multiplier_source = solvers::MultiplierSource::kKktEstimate;
    }
    return values;
  };
  minimizer->Minimize(solver_options, problem, &x, &report->actor_summary);
  report->actor_steps = report->actor_summary.iterations;
  pull_back(problem);
  bool cost_infeasible = false;
  if (constrained) {
    const ActorStatistics at_x = problem.Measure(x.data());
    const double g1 = trust.episode_cost + scale * at_x.cost_surrogate - trust.cost_limit;
    cost_infeasible = g1 > std::max(solver_options.constraint_tolerance, 1e-6);
  }
  if (cost_infeasible && options.recovery) {
    // CPO's recovery: the largest decrease of the cost surrogate within the KL ball.
    report->recovery = true;
    TrustRegionOptions recovery = trust;
    recovery.recovery = true;
    policy->SetParameters(old_parameters);
    const TrustRegionProblem recovery_problem(policy, batch, recovery, workspace);
    x = Eigen::Map<const Eigen::VectorXd>(old_parameters.data(), x.size());
    minimizer->Minimize(solver_options, recovery_problem, &x, &report->recovery_summary);
    report->actor_steps += report->recovery_summary.iterations;
    pull_back(problem);
    const Eigen::VectorXd mu = multipliers(recovery_problem, report->recovery_summary);
    if (mu.size() >= 1) report->solver_kl_multiplier = mu[0];
  } else {
    const Eigen::VectorXd mu = multipliers(problem, report->actor_summary);
    if (mu.size() >= 1) report->solver_kl_multiplier = mu[0];
    if (constrained && mu.size() >= 2) {
      report->solver_cost_multiplier = mu[1];
      report->solver_lambda_equivalent = report->solver_cost_multiplier * scale;
    }
  }
  policy->SetParameters(std::span<const double>(x.data(), x.size()));
  report->after = problem.Measure(x.data());
  report->actor_loss_after = report->after.objective;
}

}  // namespace rlsf::policy
