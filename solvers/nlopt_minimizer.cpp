// nlopt-lbfgs, nlopt-slsqp and nlopt-mma through NLopt's C interface, which lets the adapter stop
// the solver (nlopt_force_stop) instead of throwing through it. NLopt reports no iterations:
// Summary::iterations counts objective evaluations, the iteration callback runs once each, and
// the solve stops after min(max_iterations, max_evaluations) evaluations.

#include <fmt/format.h>
#include <nlopt.h>

#include <cmath>
#include <limits>
#include <vector>

#include "solvers/internal/backend.h"
#include "solvers/internal/evaluator.h"

namespace rlsf::solvers::internal {
namespace {

const char* ResultName(nlopt_result result) {
  switch (result) {
    case NLOPT_SUCCESS:
      return "NLOPT_SUCCESS";
    case NLOPT_STOPVAL_REACHED:
      return "NLOPT_STOPVAL_REACHED";
    case NLOPT_FTOL_REACHED:
      return "NLOPT_FTOL_REACHED";
    case NLOPT_XTOL_REACHED:
      return "NLOPT_XTOL_REACHED";
    case NLOPT_MAXEVAL_REACHED:
      return "NLOPT_MAXEVAL_REACHED";
    case NLOPT_MAXTIME_REACHED:
      return "NLOPT_MAXTIME_REACHED";
    case NLOPT_FAILURE:
      return "NLOPT_FAILURE";
    case NLOPT_INVALID_ARGS:
      return "NLOPT_INVALID_ARGS";
    case NLOPT_OUT_OF_MEMORY:
      return "NLOPT_OUT_OF_MEMORY";
    case NLOPT_ROUNDOFF_LIMITED:
      return "NLOPT_ROUNDOFF_LIMITED";
    case NLOPT_FORCED_STOP:
      return "NLOPT_FORCED_STOP";
    default:
      return "NLOPT_UNKNOWN";
  }
}

struct Context {
  Evaluator* evaluator;
  nlopt_opt opt;
  std::vector<double> gradient;  // scratch when NLopt asks for no gradient
  Eigen::VectorXd stopped_at;    // the point the callback asked to stop at
};

double Objective(unsigned n, const double* x, double* gradient, void* data) {
  auto* context = static_cast<Context*>(data);
  double value = 0.0;
  double* g = gradient != nullptr ? gradient : context->gradient.data();
  if (!context->evaluator->Objective(x, &value, g)) {
    nlopt_force_stop(context->opt);
    if (gradient != nullptr) std::fill(gradient, gradient + n, 0.0);
    return std::numeric_limits<double>::max();
  }
  const bool was_stopped = context->evaluator->user_stopped();
  if (!context->evaluator->EndIteration(context->evaluator->evaluations(), value,
                                        std::numeric_limits<double>::quiet_NaN())) {
    if (!was_stopped && context->evaluator->user_stopped()) {
      context->stopped_at = Eigen::Map<const Eigen::VectorXd>(x, n);
    }
    nlopt_force_stop(context->opt);
  }
  return value;
}

template <bool kEquality>
void Constraints(unsigned m, double* result, unsigned n, const double* x, double* jacobian,
                 void* data) {
  auto* context = static_cast<Context*>(data);
  const bool ok = kEquality ? context->evaluator->Equalities(x, result, jacobian)
                            : context->evaluator->Inequalities(x, result, jacobian);
  if (!ok) {
    nlopt_force_stop(context->opt);
    std::fill(result, result + m, 0.0);
    if (jacobian != nullptr) std::fill(jacobian, jacobian + m * n, 0.0);
  }
}

class NloptMinimizer : public Backend {
 public:
  NloptMinimizer(BackendDescription description, NloptAlgorithm algorithm)
      : Backend(std::move(description)), algorithm_(algorithm) {}

 protected:
  void DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                  Summary* summary) const override;

 private:
  NloptAlgorithm algorithm_;
};

void NloptMinimizer::DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                                Summary* summary) const {
  // NLopt has no iterations, only evaluations: an iteration budget caps them too. A budget of 0
  // means no evaluation (NLopt would read 0 as no limit).
  const int budget = std::min(options.max_evaluations, options.max_iterations);
  if (budget <= 0) {
    summary->iterations = 0;
    summary->evaluations = 0;
    summary->termination = TerminationType::kMaxIterations;
    summary->message = "a budget of 0 evaluations: nothing done";
    return;
  }
  const unsigned n = static_cast<unsigned>(problem.NumParameters());
  const nlopt_algorithm algorithm = algorithm_ == NloptAlgorithm::kLbfgs   ? NLOPT_LD_LBFGS
                                    : algorithm_ == NloptAlgorithm::kSlsqp ? NLOPT_LD_SLSQP
                                                                           : NLOPT_LD_MMA;
  nlopt_opt opt = nlopt_create(algorithm, n);
  Evaluator evaluator(options, problem);
  Context context{&evaluator, opt, std::vector<double>(n), Eigen::VectorXd()};

  nlopt_set_min_objective(opt, Objective, &context);
  if (problem.HasBounds()) {
    std::vector<double> lower(n), upper(n);
    problem.Bounds(lower.data(), upper.data());
    nlopt_set_lower_bounds(opt, lower.data());
    nlopt_set_upper_bounds(opt, upper.data());
  }
  const int m_in = problem.NumInequalityConstraints();
  const int m_eq = problem.NumEqualityConstraints();
  // NLopt accepts violations up to its tolerance; ask for a tenth of ours so that the points it
  // accepts pass Minimize's feasibility test.
  const std::vector<double> tolerances(static_cast<std::size_t>(std::max(m_in, m_eq)),
                                       0.1 * options.constraint_tolerance);
  if (m_in > 0) {
    nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(m_in), Constraints<false>, &context,
                                     tolerances.data());
  }
  if (m_eq > 0) {
    nlopt_add_equality_mconstraint(opt, static_cast<unsigned>(m_eq), Constraints<true>, &context,
                                   tolerances.data());
  }
  nlopt_set_ftol_rel(opt, options.function_tolerance);
  nlopt_set_xtol_rel(opt, options.parameter_tolerance);
  nlopt_set_maxeval(opt, budget);
  if (options.time_limit_seconds > 0.0) nlopt_set_maxtime(opt, options.time_limit_seconds);
  if (algorithm_ == NloptAlgorithm::kLbfgs) {
    nlopt_set_vector_storage(opt, static_cast<unsigned>(options.lbfgs.memory));
  }

  double final_value = 0.0;
  const nlopt_result result = nlopt_optimize(opt, x->data(), &final_value);
  nlopt_destroy(opt);

  summary->iterations = evaluator.evaluations();
  summary->evaluations = evaluator.evaluations();
  summary->native_status = static_cast<int>(result);
  summary->native_status_name = ResultName(result);
  summary->message = fmt::format("NLopt returned {}", ResultName(result));
  if (evaluator.failed() && evaluator.last_finite_x().size() == x->size()) {
    *x = evaluator.last_finite_x();
  }
  // On a forced stop NLopt returns its best point so far, which for SLSQP and MMA need not be the
  // one the callback judged: return that one.
  if (evaluator.user_stopped() && context.stopped_at.size() == x->size()) *x = context.stopped_at;
  if (evaluator.ReportStop(summary)) return;
  switch (result) {
    case NLOPT_SUCCESS:
    case NLOPT_STOPVAL_REACHED:
    case NLOPT_FTOL_REACHED:
    case NLOPT_XTOL_REACHED:
      summary->termination = TerminationType::kConvergence;
      break;
    case NLOPT_ROUNDOFF_LIMITED:
      // Progress stopped by rounding errors, as a rule at the optimum; Minimize still checks
      // feasibility at the returned point.
      summary->termination = TerminationType::kConvergence;
      summary->message += " (progress limited by rounding errors)";
      break;
    case NLOPT_MAXEVAL_REACHED:
      summary->termination = TerminationType::kMaxIterations;
      break;
    case NLOPT_MAXTIME_REACHED:
      summary->termination = TerminationType::kTimeLimit;
      break;
    default:
      summary->termination = TerminationType::kFailure;
      break;
  }
}

}  // namespace

std::unique_ptr<Minimizer> MakeNlopt(BackendDescription description, NloptAlgorithm algorithm) {
  return std::make_unique<NloptMinimizer>(std::move(description), algorithm);
}

}  // namespace rlsf::solvers::internal
