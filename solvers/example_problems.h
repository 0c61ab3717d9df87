#pragma once
// The shared example problems every backend is tested and benchmarked on, with what is known of
// their solutions. `rlsf solvers bench`, the conformance tests and bench/ all use these.

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "solvers/problem.h"

namespace rlsf::solvers {

struct ExampleProblem {
  std::string name;
  std::shared_ptr<const Problem> problem;
  Eigen::VectorXd start;
  double optimum = std::numeric_limits<double>::quiet_NaN();  // NaN: not known in closed form
  Eigen::VectorXd solution;                                   // empty: not known
  Eigen::VectorXd inequality_multipliers;                     // empty: not known
  Eigen::VectorXd equality_multipliers;
  bool feasible = true;
  bool finite = true;  // false: the objective is NaN somewhere the solvers will reach
};

// Rosenbrock in n >= 2 dimensions (the chained form), from (-1.2, 1, -1.2, 1, ...); f* = 0 at 1.
ExampleProblem Rosenbrock(int dimensions);

// The same inside the box [-5, 5]^n (the optimum is unchanged): for backends that need bounds to
// converge, such as NLopt's MMA, which stalls on the unbounded 100-dimensional form.
ExampleProblem RosenbrockBoxed(int dimensions);

// L2-regularised logistic regression on a generated dataset: f(w) = sum_i [softplus(z_i) - y_i z_i]
// + (l2 / 2) |w|^2 with z_i = w'x_i + b, features standard normal, labels drawn from a known model.
// Offers samples (its stochastic form). The optimum is found numerically (Newton, see below).
class LogisticRegressionProblem : public Problem {
 public:
  LogisticRegressionProblem(int rows, int features, std::uint64_t seed, double l2 = 1e-3);
  std::string Name() const override;
  int NumParameters() const override { return features_ + 1; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override;
  std::int64_t NumSamples() const override { return rows_; }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override;
  // The exact optimum by damped Newton iterations (the Hessian is small: (features+1)^2).
  Eigen::VectorXd SolveByNewton(double gradient_tolerance = 1e-10) const;

 private:
  int rows_, features_;
  double l2_;
  Eigen::MatrixXd features_matrix_;  // (rows x features+1), last column 1 for the bias
  Eigen::VectorXd labels_;           // (rows), 0 or 1
};
ExampleProblem LogisticRegression(int rows, int features, std::uint64_t seed);

// Hock-Schittkowski 71: min x1 x4 (x1 + x2 + x3) + x3 s.t. x1 x2 x3 x4 >= 25,
// x1^2 + x2^2 + x3^2 + x4^2 = 40, 1 <= x <= 5, from (1, 5, 5, 1); f* = 17.0140173.
ExampleProblem Hs71();

// NLopt's tutorial: min sqrt(x2) s.t. x2 >= (2 x1 + 0)^3, x2 >= (-x1 + 1)^3, x2 >= 0, from
// (1.234, 5.678); optimum (1/3, 8/27), f* = sqrt(8/27).
ExampleProblem NloptTutorial();

// min 1/2 |x - c|^2 s.t. x1 + x2 >= 2 (active), x1 <= 10 (inactive), with c = (0, 0, 3):
// x* = (1, 1, 3), multipliers (1, 0).
ExampleProblem QpInequality();
// The same plus x3 = 1 (equality): x* = (1, 1, 1), inequality multipliers (1, 0), equality 2.
ExampleProblem QpMixed();

// x1 <= -1 and x1 >= 1: no feasible point.
ExampleProblem Infeasible();

// An objective that returns NaN once x1 > 0.5, from x1 = 0, with minimum beyond: every backend
// must report the non-finite value, not crash.
ExampleProblem NanObjective();

// 1/2 sum_i (a_i'x - b_i)^2 over generated rows, with samples; the solution by least squares.
ExampleProblem StochasticLeastSquares(int rows, int dimensions, std::uint64_t seed);

// The set `rlsf solvers bench` runs.
std::vector<ExampleProblem> BenchProblems();

}  // namespace rlsf::solvers
