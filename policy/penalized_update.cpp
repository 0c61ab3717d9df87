#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "policy/update_forms.h"

namespace rlsf::policy {
namespace {

// A problem that remembers, among the points it evaluated, the one with the lowest objective whose
// mean KL stays within `bound` (the penalised form's KL guard).
class KlGuardedProblem : public solvers::Problem {
 public:
  KlGuardedProblem(const ClippedSurrogateProblem& inner, double bound)
      : inner_(inner), bound_(bound) {}
  std::string Name() const override { return inner_.Name() + " (KL guard)"; }
  int NumParameters() const override { return inner_.NumParameters(); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    const bool ok = inner_.Evaluate(x, objective, gradient);
    const ActorStatistics& s = inner_.last();
    last_kl_ = s.kl;
    if (ok && std::isfinite(*objective) && s.kl <= bound_ && *objective < best_objective_) {
      best_objective_ = *objective;
      best_x_.assign(x, x + NumParameters());
    }
    return ok;
  }
  double last_kl() const { return last_kl_; }
  double best_objective() const { return best_objective_; }
  const std::vector<double>& best_x() const { return best_x_; }

 private:
  const ClippedSurrogateProblem& inner_;
  double bound_;
  mutable double last_kl_ = 0.0;
  mutable double best_objective_ = std::numeric_limits<double>::infinity();
  mutable std::vector<double> best_x_;
};

}  // namespace

void PenalizedActorUpdate(const UpdateOptions& options, const ClippedSurrogateProblem& problem,
                          Eigen::VectorXd* x_out, UpdateReport* report) {
  Eigen::VectorXd& x = *x_out;
  const KlGuardedProblem guarded(problem, options.kl_guard);
  solvers::Options solver_options = options.solver_options;
  solver_options.callback = [&](const solvers::IterationInfo&) {
    if (guarded.last_kl() > options.kl_guard) {
      report->stop_reason =
          fmt::format("mean KL {:.4g} > kl_guard {:.4g}", guarded.last_kl(), options.kl_guard);
      return solvers::CallbackResult::kStop;
    }
    return solvers::CallbackResult::kContinue;
  };
  solvers::CreateMinimizer(options.solver)
      ->Minimize(solver_options, guarded, &x, &report->actor_summary);
  report->actor_steps = report->actor_summary.iterations;
  report->early_stopped = !report->stop_reason.empty();
  // The guard: the result must stay within kl_guard.
  const ActorStatistics at_x = problem.Measure(x.data());
  if (!(at_x.kl <= options.kl_guard) || !std::isfinite(at_x.objective)) {
    Eigen::VectorXd pulled;
    PullBack(
        problem.old_parameters(), x, options.kl_guard, 20,
        [&](const Eigen::VectorXd& p) { return problem.Measure(p.data()).kl; }, &pulled);
    const double pulled_objective = problem.Measure(pulled.data()).objective;
    if (!guarded.best_x().empty() && guarded.best_objective() < pulled_objective) {
      x = Eigen::Map<const Eigen::VectorXd>(guarded.best_x().data(), x.size());
    } else {
      x = pulled;
    }
    report->kl_backtracked = true;
  } else if (!guarded.best_x().empty() && guarded.best_objective() < at_x.objective) {
    x = Eigen::Map<const Eigen::VectorXd>(guarded.best_x().data(), x.size());
  }
}

}  // namespace rlsf::policy
