#include "solvers/internal/evaluator.h"

#include <cmath>
#include <exception>
#include <string>

namespace rlsf::solvers::internal {
namespace {

bool AllFinite(const double* values, int size) {
  if (values == nullptr) return true;
  for (int i = 0; i < size; ++i) {
    if (!std::isfinite(values[i])) return false;
  }
  return true;
}

}  // namespace

Evaluator::Evaluator(const Options& options, const Problem& problem)
    : options_(options), problem_(problem) {}

bool Evaluator::Guard(const char* what, int size, const double* values, const double* derivatives,
                      int derivative_size, bool ok) {
  if (!failed()) {
    if (!ok) {
      failure_ = std::string(what) + " could not be evaluated (the problem returned false)";
    } else if (!AllFinite(values, size)) {
      failure_ = std::string(what) + " was not finite";
    } else if (!AllFinite(derivatives, derivative_size)) {
      failure_ = std::string(what) + "'s derivative was not finite";
    }
    if (failed()) failure_ += " at evaluation " + std::to_string(evaluations_);
  }
  return !failed();
}

bool Evaluator::Threw(const char* what, const char* message) {
  if (!failed()) {
    threw_ = true;
    failure_ = std::string(what) + " threw: " + message;
  }
  return false;
}

bool Evaluator::Objective(const double* x, double* objective, double* gradient) {
  ++evaluations_;
  if (failed()) return false;  // the solve is stopping: do not evaluate again
  const int n = problem_.NumParameters();
  bool ok = false;
  try {
    ok = problem_.Evaluate(x, objective, gradient);
  } catch (const std::exception& e) {
    return Threw("the objective", e.what());
  } catch (...) {
    return Threw("the objective", "an unknown exception");
  }
  if (!Guard("the objective", 1, objective, gradient, n, ok)) return false;
  last_finite_x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  return true;
}

bool Evaluator::Samples(const double* x, std::span<const std::int64_t> samples, double* objective,
                        double* gradient) {
  ++evaluations_;
  if (failed()) return false;  // the solve is stopping: do not evaluate again
  const int n = problem_.NumParameters();
  bool ok = false;
  try {
    ok = problem_.EvaluateSamples(x, samples, objective, gradient);
  } catch (const std::exception& e) {
    return Threw("the minibatch objective", e.what());
  } catch (...) {
    return Threw("the minibatch objective", "an unknown exception");
  }
  if (!Guard("the minibatch objective", 1, objective, gradient, n, ok)) return false;
  last_finite_x_ = Eigen::Map<const Eigen::VectorXd>(x, n);
  return true;
}

bool Evaluator::Inequalities(const double* x, double* values, double* jacobian) {
  if (failed()) return false;
  const int m = problem_.NumInequalityConstraints();
  bool ok = false;
  try {
    ok = problem_.EvaluateInequalities(x, values, jacobian);
  } catch (const std::exception& e) {
    return Threw("the inequality constraints", e.what());
  } catch (...) {
    return Threw("the inequality constraints", "an unknown exception");
  }
  return Guard("an inequality constraint", m, values, jacobian, m * problem_.NumParameters(), ok);
}

bool Evaluator::Equalities(const double* x, double* values, double* jacobian) {
  if (failed()) return false;
  const int m = problem_.NumEqualityConstraints();
  bool ok = false;
  try {
    ok = problem_.EvaluateEqualities(x, values, jacobian);
  } catch (const std::exception& e) {
    return Threw("the equality constraints", e.what());
  } catch (...) {
    return Threw("the equality constraints", "an unknown exception");
  }
  return Guard("an equality constraint", m, values, jacobian, m * problem_.NumParameters(), ok);
}

bool Evaluator::TimeLimitReached() const {
  return options_.time_limit_seconds > 0.0 &&
         stopwatch_.ElapsedSeconds() >= options_.time_limit_seconds;
}

bool Evaluator::EndIteration(int iteration, double objective, double max_constraint_violation) {
  // Once stopped, stay stopped: NLopt may evaluate again after nlopt_force_stop.
  if (failed() || user_stopped_ || time_up_) return false;
  if (options_.callback) {
    IterationInfo info;
    info.iteration = iteration;
    info.objective = objective;
    info.max_constraint_violation = max_constraint_violation;
    info.elapsed_seconds = stopwatch_.ElapsedSeconds();
    CallbackResult result = CallbackResult::kContinue;
    try {
      result = options_.callback(info);
    } catch (const std::exception& e) {
      return Threw("the iteration callback", e.what());
    } catch (...) {
      return Threw("the iteration callback", "an unknown exception");
    }
    if (result == CallbackResult::kStop) {
      user_stopped_ = true;
      return false;
    }
  }
  if (TimeLimitReached()) {
    time_up_ = true;
    return false;
  }
  return true;
}

bool Evaluator::ReportStop(Summary* summary) const {
  if (failed()) {
    summary->termination =
        threw_ ? TerminationType::kProblemError : TerminationType::kNumericalFailure;
    summary->message = failure_;
  } else if (user_stopped_) {
    summary->termination = TerminationType::kUserStop;
    summary->message = "the iteration callback asked to stop";
  } else if (time_up_) {
    summary->termination = TerminationType::kTimeLimit;
    summary->message =
        "time limit of " + std::to_string(options_.time_limit_seconds) + " s reached";
  } else {
    return false;
  }
  return true;
}

}  // namespace rlsf::solvers::internal
