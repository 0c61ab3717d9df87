#pragma once
// What every backend adapter needs around a Problem: evaluation counting, the non-finite and
// exception guard (no exception may cross an NLopt or Ipopt callback), the last finite point, the
// time limit and the user's iteration callback. One Evaluator lives for one Minimize call.

#include <Eigen/Core>
#include <string>

#include "core/timer.h"
#include "solvers/minimizer.h"

namespace rlsf::solvers::internal {

class Evaluator {
 public:
  Evaluator(const Options& options, const Problem& problem);

  // Each returns false when the evaluation failed: the problem returned false, produced a
  // non-finite value or threw. The first failure is recorded and the solve should stop.
  bool Objective(const double* x, double* objective, double* gradient);
  bool Inequalities(const double* x, double* values, double* jacobian);
  bool Equalities(const double* x, double* values, double* jacobian);
  bool Samples(const double* x, std::span<const std::int64_t> samples, double* objective,
               double* gradient);

  // Marks the end of an iteration; returns false when the solve must stop (callback, time limit).
  bool EndIteration(int iteration, double objective, double max_constraint_violation);

  bool failed() const { return !failure_.empty(); }
  const std::string& failure() const { return failure_; }
  bool threw() const { return threw_; }
  bool user_stopped() const { return user_stopped_; }
  bool time_up() const { return time_up_; }
  bool TimeLimitReached() const;
  int evaluations() const { return evaluations_; }
  double elapsed_seconds() const { return stopwatch_.ElapsedSeconds(); }
  // The last x at which the objective was finite (empty before the first such evaluation).
  const Eigen::VectorXd& last_finite_x() const { return last_finite_x_; }

  // Sets termination and message for a stop caused here (failure, callback, time); returns false
  // when nothing here stopped the solve.
  bool ReportStop(Summary* summary) const;

 private:
  bool Threw(const char* what, const char* message);
  bool Guard(const char* what, int size, const double* values, const double* derivatives,
             int derivative_size, bool ok);

  const Options& options_;
  const Problem& problem_;
  Stopwatch stopwatch_;
  int evaluations_ = 0;
  std::string failure_;
  bool threw_ = false;
  bool user_stopped_ = false;
  bool time_up_ = false;
  Eigen::VectorXd last_finite_x_;
};

}  // namespace rlsf::solvers::internal
