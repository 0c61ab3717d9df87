// ceres-lbfgs: Ceres' GradientProblemSolver with L-BFGS directions (unconstrained).

#include <ceres/ceres.h>
#include <fmt/format.h>

#include "solvers/internal/backend.h"
#include "solvers/internal/evaluator.h"

namespace rlsf::solvers::internal {
namespace {

class Function : public ceres::FirstOrderFunction {
 public:
  Function(const Problem& problem, Evaluator* evaluator)
      : problem_(problem), evaluator_(evaluator) {}
  int NumParameters() const override { return problem_.NumParameters(); }
  bool Evaluate(const double* x, double* cost, double* gradient) const override {
    return evaluator_->Objective(x, cost, gradient);
  }

 private:
  const Problem& problem_;
  Evaluator* evaluator_;
};

class Callback : public ceres::IterationCallback {
 public:
  explicit Callback(Evaluator* evaluator) : evaluator_(evaluator) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& iteration) override {
    if (iteration.iteration == 0) return ceres::SOLVER_CONTINUE;
    if (evaluator_->EndIteration(iteration.iteration, iteration.cost, 0.0)) {
      return ceres::SOLVER_CONTINUE;
    }
    // Ceres leaves the parameters at the start on SOLVER_ABORT: end successfully on a user stop
    // or a time limit so that the point the callback judged is returned.
    return evaluator_->failed() ? ceres::SOLVER_ABORT : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }

 private:
  Evaluator* evaluator_;
};

class CeresLbfgs : public Backend {
 public:
  using Backend::Backend;

 protected:
  void DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                  Summary* summary) const override {
    Evaluator evaluator(options, problem);
    Callback callback(&evaluator);
    // GradientProblem takes ownership of the function.
    ceres::GradientProblem gradient_problem(new Function(problem, &evaluator));
    ceres::GradientProblemSolver::Options ceres_options;
    ceres_options.line_search_direction_type = ceres::LBFGS;
    ceres_options.max_lbfgs_rank = options.lbfgs.memory;
    ceres_options.max_num_iterations = options.max_iterations;
    ceres_options.function_tolerance = options.function_tolerance;
    ceres_options.gradient_tolerance = options.gradient_tolerance;
    ceres_options.parameter_tolerance = options.parameter_tolerance;
    if (options.time_limit_seconds > 0.0) {
      ceres_options.max_solver_time_in_seconds = options.time_limit_seconds;
    }
    ceres_options.logging_type =
        options.verbosity > 0 ? ceres::PER_MINIMIZER_ITERATION : ceres::SILENT;
    ceres_options.minimizer_progress_to_stdout = options.verbosity > 0;
    ceres_options.callbacks.push_back(&callback);

    ceres::GradientProblemSolver::Summary ceres_summary;
    ceres::Solve(ceres_options, gradient_problem, x->data(), &ceres_summary);

    summary->iterations = ceres_summary.iterations.empty()
                              ? 0
                              : static_cast<int>(ceres_summary.iterations.size()) - 1;
    summary->evaluations = evaluator.evaluations();
    summary->native_status = static_cast<int>(ceres_summary.termination_type);
    summary->native_status_name = ceres::TerminationTypeToString(ceres_summary.termination_type);
    summary->message = ceres_summary.message;
    if (evaluator.failed() && evaluator.last_finite_x().size() == x->size()) {
      *x = evaluator.last_finite_x();
    }
    if (evaluator.ReportStop(summary)) return;
    switch (ceres_summary.termination_type) {
      case ceres::CONVERGENCE:
      case ceres::USER_SUCCESS:
        summary->termination = TerminationType::kConvergence;
        break;
      case ceres::NO_CONVERGENCE:
        summary->termination = ceres_summary.message.find("time") != std::string::npos
                                   ? TerminationType::kTimeLimit
                                   : TerminationType::kMaxIterations;
        break;
      default:
        summary->termination = TerminationType::kFailure;
        break;
    }
  }
};

}  // namespace

std::unique_ptr<Minimizer> MakeCeresLbfgs(BackendDescription description) {
  return std::make_unique<CeresLbfgs>(std::move(description));
}

}  // namespace rlsf::solvers::internal
