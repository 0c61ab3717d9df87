#include "solvers/example_problems.h"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <cmath>
#include <limits>

#include "core/random.h"

namespace rlsf::solvers {
namespace {

using RowMajorMap =
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

class RosenbrockProblem : public Problem {
 public:
  RosenbrockProblem(int n, bool boxed) : n_(n), boxed_(boxed) {}
  std::string Name() const override {
    return (boxed_ ? "rosenbrock_boxed_" : "rosenbrock_") + std::to_string(n_);
  }
  bool HasBounds() const override { return boxed_; }
  void Bounds(double* lower, double* upper) const override {
    const double limit = boxed_ ? 5.0 : std::numeric_limits<double>::infinity();
    std::fill(lower, lower + n_, -limit);
    std::fill(upper, upper + n_, limit);
  }
  int NumParameters() const override { return n_; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    double f = 0.0;
    if (gradient != nullptr) std::fill(gradient, gradient + n_, 0.0);
    for (int i = 0; i + 1 < n_; ++i) {
      const double a = x[i + 1] - x[i] * x[i];
      const double b = 1.0 - x[i];
      f += 100.0 * a * a + b * b;
      if (gradient != nullptr) {
        gradient[i] += -400.0 * a * x[i] - 2.0 * b;
        gradient[i + 1] += 200.0 * a;
      }
    }
    *objective = f;
    return true;
  }

 private:
  int n_;
  bool boxed_;
};

class Hs71Problem : public Problem {
 public:
  std::string Name() const override { return "hs71"; }
  int NumParameters() const override { return 4; }
  bool Evaluate(const double* x, double* objective, double* g) const override {
    *objective = x[0] * x[3] * (x[0] + x[1] + x[2]) + x[2];
    if (g != nullptr) {
      g[0] = x[3] * (2.0 * x[0] + x[1] + x[2]);
      g[1] = x[0] * x[3];
      g[2] = x[0] * x[3] + 1.0;
      g[3] = x[0] * (x[0] + x[1] + x[2]);
    }
    return true;
  }
  bool HasBounds() const override { return true; }
  void Bounds(double* lower, double* upper) const override {
    for (int i = 0; i < 4; ++i) {
      lower[i] = 1.0;
      upper[i] = 5.0;
    }
  }
  int NumInequalityConstraints() const override { return 1; }
  bool EvaluateInequalities(const double* x, double* values, double* j) const override {
    values[0] = 25.0 - x[0] * x[1] * x[2] * x[3];  // x1 x2 x3 x4 >= 25
    if (j != nullptr) {
      j[0] = -x[1] * x[2] * x[3];
      j[1] = -x[0] * x[2] * x[3];
      j[2] = -x[0] * x[1] * x[3];
      j[3] = -x[0] * x[1] * x[2];
    }
    return true;
  }
  int NumEqualityConstraints() const override { return 1; }
  bool EvaluateEqualities(const double* x, double* values, double* j) const override {
    values[0] = x[0] * x[0] + x[1] * x[1] + x[2] * x[2] + x[3] * x[3] - 40.0;
    if (j != nullptr) {
      for (int i = 0; i < 4; ++i) j[i] = 2.0 * x[i];
    }
    return true;
  }
};

class NloptTutorialProblem : public Problem {
 public:
  std::string Name() const override { return "nlopt_tutorial"; }
  int NumParameters() const override { return 2; }
  bool Evaluate(const double* x, double* objective, double* g) const override {
    if (x[1] < 0.0) return false;  // outside sqrt's domain (only reachable past the bound)
    *objective = std::sqrt(x[1]);
    if (g != nullptr) {
      g[0] = 0.0;
      g[1] = 0.5 / std::sqrt(x[1]);
    }
    return true;
  }
  bool HasBounds() const override { return true; }
  void Bounds(double* lower, double* upper) const override {
    lower[0] = -std::numeric_limits<double>::infinity();
    lower[1] = 0.0;
    upper[0] = upper[1] = std::numeric_limits<double>::infinity();
  }
  int NumInequalityConstraints() const override { return 2; }
  bool EvaluateInequalities(const double* x, double* values, double* j) const override {
    // (a x1 + b)^3 - x2 <= 0 for (a, b) = (2, 0) and (-1, 1).
    const double a[2] = {2.0, -1.0};
    const double b[2] = {0.0, 1.0};
    for (int i = 0; i < 2; ++i) {
      const double u = a[i] * x[0] + b[i];
      values[i] = u * u * u - x[1];
      if (j != nullptr) {
        j[2 * i] = 3.0 * a[i] * u * u;
        j[2 * i + 1] = -1.0;
      }
    }
    return true;
  }
};

class QpProblem : public Problem {
 public:
  explicit QpProblem(bool with_equality) : with_equality_(with_equality) {}
  std::string Name() const override { return with_equality_ ? "qp_mixed" : "qp_inequality"; }
  int NumParameters() const override { return 3; }
  bool Evaluate(const double* x, double* objective, double* g) const override {
    const double c[3] = {0.0, 0.0, 3.0};
    *objective = 0.0;
    for (int i = 0; i < 3; ++i) {
      *objective += 0.5 * (x[i] - c[i]) * (x[i] - c[i]);
      if (g != nullptr) g[i] = x[i] - c[i];
    }
    return true;
  }
  int NumInequalityConstraints() const override { return 2; }
  bool EvaluateInequalities(const double* x, double* values, double* j) const override {
    values[0] = 2.0 - x[0] - x[1];
    values[1] = x[0] - 10.0;
    if (j != nullptr) {
      const double rows[6] = {-1.0, -1.0, 0.0, 1.0, 0.0, 0.0};
      std::copy(rows, rows + 6, j);
    }
    return true;
  }
  int NumEqualityConstraints() const override { return with_equality_ ? 1 : 0; }
  bool EvaluateEqualities(const double* x, double* values, double* j) const override {
    values[0] = x[2] - 1.0;
    if (j != nullptr) {
      j[0] = 0.0;
      j[1] = 0.0;
      j[2] = 1.0;
    }
    return true;
  }

 private:
  bool with_equality_;
};

class InfeasibleProblem : public Problem {
 public:
  std::string Name() const override { return "infeasible"; }
  int NumParameters() const override { return 1; }
  bool Evaluate(const double* x, double* objective, double* g) const override {
    *objective = x[0] * x[0];
    if (g != nullptr) g[0] = 2.0 * x[0];
    return true;
  }
  int NumInequalityConstraints() const override { return 2; }
  bool EvaluateInequalities(const double* x, double* values, double* j) const override {
    values[0] = x[0] + 1.0;  // x <= -1
    values[1] = 1.0 - x[0];  // x >= 1
    if (j != nullptr) {
      j[0] = 1.0;
      j[1] = -1.0;
    }
    return true;
  }
};

class NanProblem : public Problem {
 public:
  std::string Name() const override { return "nan_objective"; }
  int NumParameters() const override { return 2; }
  bool Evaluate(const double* x, double* objective, double* g) const override {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const bool defined = x[0] <= 0.5;
    *objective = defined ? (x[0] - 2.0) * (x[0] - 2.0) + x[1] * x[1] : nan;
    if (g != nullptr) {
      g[0] = defined ? 2.0 * (x[0] - 2.0) : nan;
      g[1] = defined ? 2.0 * x[1] : nan;
    }
    return true;
  }
};

class LeastSquaresProblem : public Problem {
 public:
  LeastSquaresProblem(int rows, int dimensions, std::uint64_t seed)
      : a_(rows, dimensions), b_(rows) {
    Rng rng(seed, "least_squares");
    for (int i = 0; i < rows; ++i) {
      for (int j = 0; j < dimensions; ++j) a_(i, j) = rng.Normal();
    }
    Eigen::VectorXd truth(dimensions);
    for (int j = 0; j < dimensions; ++j) truth[j] = rng.Uniform(-2.0, 2.0);
    b_ = a_ * truth;
    for (int i = 0; i < rows; ++i) b_[i] += 0.1 * rng.Normal();
  }
  std::string Name() const override { return "stochastic_least_squares"; }
  int NumParameters() const override { return static_cast<int>(a_.cols()); }
  bool Evaluate(const double* x, double* objective, double* g) const override {
    const Eigen::VectorXd r = a_ * Eigen::Map<const Eigen::VectorXd>(x, a_.cols()) - b_;
    *objective = 0.5 * r.squaredNorm();
    if (g != nullptr) Eigen::Map<Eigen::VectorXd>(g, a_.cols()) = a_.transpose() * r;
    return true;
  }
  std::int64_t NumSamples() const override { return a_.rows(); }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* g) const override {
    const Eigen::Map<const Eigen::VectorXd> w(x, a_.cols());
    Eigen::Map<Eigen::VectorXd> gradient(g, a_.cols());
    gradient.setZero();
    double f = 0.0;
    for (const std::int64_t i : samples) {
      const double r = a_.row(i).dot(w) - b_[i];
      f += 0.5 * r * r;
      gradient += r * a_.row(i).transpose();
    }
    const double scale = static_cast<double>(a_.rows()) / static_cast<double>(samples.size());
    *objective = f * scale;
    gradient *= scale;
    return true;
  }
  Eigen::VectorXd Solution() const { return a_.colPivHouseholderQr().solve(b_); }

 private:
  Eigen::MatrixXd a_;  // (rows x dimensions)
  Eigen::VectorXd b_;
};

double Softplus(double z) { return std::max(z, 0.0) + std::log1p(std::exp(-std::abs(z))); }
double Sigmoid(double z) {
  return z >= 0.0 ? 1.0 / (1.0 + std::exp(-z)) : std::exp(z) / (1.0 + std::exp(z));
}

}  // namespace

LogisticRegressionProblem::LogisticRegressionProblem(int rows, int features, std::uint64_t seed,
                                                     double l2)
    : rows_(rows),
      features_(features),
      l2_(l2),
      features_matrix_(rows, features + 1),
      labels_(rows) {
  Rng rng(seed, "logistic_regression");
  Eigen::VectorXd truth(features + 1);
  for (int j = 0; j <= features; ++j) truth[j] = rng.Normal();
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < features; ++j) features_matrix_(i, j) = rng.Normal();
    features_matrix_(i, features) = 1.0;
  }
  const Eigen::VectorXd logits = features_matrix_ * truth;
  for (int i = 0; i < rows; ++i) labels_[i] = rng.Bernoulli(Sigmoid(logits[i])) ? 1.0 : 0.0;
}

std::string LogisticRegressionProblem::Name() const {
  return fmt::format("logistic_{}x{}", rows_, features_);
}

bool LogisticRegressionProblem::Evaluate(const double* x, double* objective,
                                         double* gradient) const {
  const Eigen::Map<const Eigen::VectorXd> w(x, features_ + 1);
  const Eigen::VectorXd z = features_matrix_ * w;  // (rows)
  double f = 0.5 * l2_ * w.squaredNorm();
  Eigen::VectorXd residual(rows_);
  for (int i = 0; i < rows_; ++i) {
    f += Softplus(z[i]) - labels_[i] * z[i];
    residual[i] = Sigmoid(z[i]) - labels_[i];
  }
  *objective = f;
  if (gradient != nullptr) {
    Eigen::Map<Eigen::VectorXd>(gradient, features_ + 1) =
        features_matrix_.transpose() * residual + l2_ * w;
  }
  return true;
}

bool LogisticRegressionProblem::EvaluateSamples(const double* x,
                                                std::span<const std::int64_t> samples,
                                                double* objective, double* gradient) const {
  const Eigen::Map<const Eigen::VectorXd> w(x, features_ + 1);
  Eigen::Map<Eigen::VectorXd> g(gradient, features_ + 1);
  g.setZero();
  double f = 0.0;
  for (const std::int64_t i : samples) {
    const double z = features_matrix_.row(i).dot(w);
    f += Softplus(z) - labels_[i] * z;
    g += (Sigmoid(z) - labels_[i]) * features_matrix_.row(i).transpose();
  }
  const double scale = static_cast<double>(rows_) / static_cast<double>(samples.size());
  *objective = f * scale + 0.5 * l2_ * w.squaredNorm();
  g = g * scale + l2_ * w;
  return true;
}

Eigen::VectorXd LogisticRegressionProblem::SolveByNewton(double gradient_tolerance) const {
  const int n = features_ + 1;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n);
  Eigen::VectorXd gradient(n);
  double f = 0.0;
  for (int iteration = 0; iteration < 100; ++iteration) {
    Evaluate(w.data(), &f, gradient.data());
    if (gradient.norm() <= gradient_tolerance) break;
    const Eigen::VectorXd z = features_matrix_ * w;
    Eigen::VectorXd weights(rows_);
    for (int i = 0; i < rows_; ++i) {
      const double p = Sigmoid(z[i]);
      weights[i] = p * (1.0 - p);
    }
    Eigen::MatrixXd hessian =
        features_matrix_.transpose() * weights.asDiagonal() * features_matrix_;
    hessian.diagonal().array() += l2_;
    const Eigen::VectorXd step = hessian.ldlt().solve(-gradient);
    // Backtracking keeps Newton monotone far from the optimum.
    double t = 1.0;
    for (int k = 0; k < 30; ++k, t *= 0.5) {
      const Eigen::VectorXd trial = w + t * step;
      double f_trial = 0.0;
      Evaluate(trial.data(), &f_trial, nullptr);
      if (f_trial <= f + 1e-4 * t * gradient.dot(step)) break;
    }
    w += t * step;
  }
  return w;
}

ExampleProblem RosenbrockBoxed(int dimensions) {
  ExampleProblem example = Rosenbrock(dimensions);
  example.problem = std::make_shared<RosenbrockProblem>(dimensions, true);
  example.name = example.problem->Name();
  return example;
}

ExampleProblem Rosenbrock(int dimensions) {
  ExampleProblem example;
  example.problem = std::make_shared<RosenbrockProblem>(dimensions, false);
  example.name = example.problem->Name();
  example.start.resize(dimensions);
  for (int i = 0; i < dimensions; ++i) example.start[i] = i % 2 == 0 ? -1.2 : 1.0;
  example.optimum = 0.0;
  example.solution = Eigen::VectorXd::Ones(dimensions);
  return example;
}

ExampleProblem LogisticRegression(int rows, int features, std::uint64_t seed) {
  auto problem = std::make_shared<LogisticRegressionProblem>(rows, features, seed);
  ExampleProblem example;
  example.name = problem->Name();
  example.start = Eigen::VectorXd::Zero(features + 1);
  example.solution = problem->SolveByNewton();
  double f = 0.0;
  problem->Evaluate(example.solution.data(), &f, nullptr);
  example.optimum = f;
  example.problem = std::move(problem);
  return example;
}

ExampleProblem Hs71() {
  ExampleProblem example;
  example.problem = std::make_shared<Hs71Problem>();
  example.name = "hs71";
  example.start = Eigen::Vector4d(1.0, 5.0, 5.0, 1.0);
  example.optimum = 17.0140172891563;
  example.solution = Eigen::Vector4d(1.0, 4.74299963, 3.82114998, 1.37940829);
  return example;
}

ExampleProblem NloptTutorial() {
  ExampleProblem example;
  example.problem = std::make_shared<NloptTutorialProblem>();
  example.name = "nlopt_tutorial";
  example.start = Eigen::Vector2d(1.234, 5.678);
  example.optimum = std::sqrt(8.0 / 27.0);
  example.solution = Eigen::Vector2d(1.0 / 3.0, 8.0 / 27.0);
  return example;
}

ExampleProblem QpInequality() {
  ExampleProblem example;
  example.problem = std::make_shared<QpProblem>(false);
  example.name = "qp_inequality";
  example.start = Eigen::Vector3d(5.0, 0.0, 0.0);
  example.optimum = 1.0;
  example.solution = Eigen::Vector3d(1.0, 1.0, 3.0);
  example.inequality_multipliers = Eigen::Vector2d(1.0, 0.0);
  return example;
}

ExampleProblem QpMixed() {
  ExampleProblem example;
  example.problem = std::make_shared<QpProblem>(true);
  example.name = "qp_mixed";
  example.start = Eigen::Vector3d(5.0, 0.0, 0.0);
  example.optimum = 3.0;
  example.solution = Eigen::Vector3d(1.0, 1.0, 1.0);
  example.inequality_multipliers = Eigen::Vector2d(1.0, 0.0);
  example.equality_multipliers = Eigen::VectorXd::Constant(1, 2.0);
  return example;
}

ExampleProblem Infeasible() {
  ExampleProblem example;
  example.problem = std::make_shared<InfeasibleProblem>();
  example.name = "infeasible";
  example.start = Eigen::VectorXd::Zero(1);
  example.feasible = false;
  return example;
}

ExampleProblem NanObjective() {
  ExampleProblem example;
  example.problem = std::make_shared<NanProblem>();
  example.name = "nan_objective";
  example.start = Eigen::Vector2d(0.0, 1.0);
  example.finite = false;
  return example;
}

ExampleProblem StochasticLeastSquares(int rows, int dimensions, std::uint64_t seed) {
  auto problem = std::make_shared<LeastSquaresProblem>(rows, dimensions, seed);
  ExampleProblem example;
  example.name = problem->Name();
  example.start = Eigen::VectorXd::Zero(dimensions);
  example.solution = problem->Solution();
  double f = 0.0;
  problem->Evaluate(example.solution.data(), &f, nullptr);
  example.optimum = f;
  example.problem = std::move(problem);
  return example;
}

std::vector<ExampleProblem> BenchProblems() {
  return {Rosenbrock(2),
          Rosenbrock(100),
          RosenbrockBoxed(100),
          LogisticRegression(2000, 10, 7),
          Hs71(),
          NloptTutorial(),
          QpInequality(),
          QpMixed(),
          Infeasible(),
          NanObjective(),
          StochasticLeastSquares(2000, 10, 11)};
}

}  // namespace rlsf::solvers
