#include "solvers/example_problems.h"

#include <gtest/gtest.h>

#include <numeric>

#include "core/random.h"
#include "tests/testing/gradient_check.h"

namespace rlsf::solvers {
namespace {

using testing::NumericalGradient;
using testing::RelativeMaxError;

Eigen::VectorXd RandomPoint(const ExampleProblem& example, Rng& rng) {
  Eigen::VectorXd x = example.start;
  for (Eigen::Index i = 0; i < x.size(); ++i) x[i] += rng.Uniform(-0.2, 0.2);
  return x;
}

TEST(ExampleProblemsTest, GradientsAndJacobiansMatchFiniteDifferences) {
  Rng rng(1);
  std::vector<ExampleProblem> examples = BenchProblems();
  for (const ExampleProblem& example : examples) {
    if (!example.finite) continue;
    SCOPED_TRACE(example.name);
    const Problem& p = *example.problem;
    const Eigen::VectorXd x = RandomPoint(example, rng);
    const int n = p.NumParameters();
    Eigen::VectorXd gradient(n);
    double f = 0.0;
    ASSERT_TRUE(p.Evaluate(x.data(), &f, gradient.data()));
    const Eigen::VectorXd numeric = NumericalGradient(
        [&p](const Eigen::VectorXd& y) {
          double v = 0.0;
          p.Evaluate(y.data(), &v, nullptr);
          return v;
        },
        x);
    EXPECT_LT(RelativeMaxError(gradient, numeric), 1e-6);
    EXPECT_GT(gradient.norm(), 0.0);
    for (int kind = 0; kind < 2; ++kind) {
      const int m = kind == 0 ? p.NumInequalityConstraints() : p.NumEqualityConstraints();
      if (m == 0) continue;
      Eigen::VectorXd values(m);
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jacobian(m, n);
      if (kind == 0) {
        p.EvaluateInequalities(x.data(), values.data(), jacobian.data());
      } else {
        p.EvaluateEqualities(x.data(), values.data(), jacobian.data());
      }
      for (int row = 0; row < m; ++row) {
        const Eigen::VectorXd numeric_row = NumericalGradient(
            [&](const Eigen::VectorXd& y) {
              Eigen::VectorXd v(m);
              if (kind == 0) {
                p.EvaluateInequalities(y.data(), v.data(), nullptr);
              } else {
                p.EvaluateEqualities(y.data(), v.data(), nullptr);
              }
              return v[row];
            },
            x);
        EXPECT_LT(RelativeMaxError(jacobian.row(row).transpose(), numeric_row), 1e-6)
            << "constraint kind " << kind << " row " << row;
      }
    }
  }
}

TEST(ExampleProblemsTest, MinibatchOverAllSamplesEqualsTheFullObjective) {
  for (const ExampleProblem& example :
       {LogisticRegression(300, 4, 2), StochasticLeastSquares(300, 4, 2)}) {
    SCOPED_TRACE(example.name);
    const Problem& p = *example.problem;
    Eigen::VectorXd x = Eigen::VectorXd::Constant(p.NumParameters(), 0.3);
    std::vector<std::int64_t> all(static_cast<std::size_t>(p.NumSamples()));
    std::iota(all.begin(), all.end(), 0);
    double full = 0.0, batch = 0.0;
    Eigen::VectorXd g_full(p.NumParameters()), g_batch(p.NumParameters());
    p.Evaluate(x.data(), &full, g_full.data());
    p.EvaluateSamples(x.data(), all, &batch, g_batch.data());
    EXPECT_NEAR(batch, full, 1e-9 * std::abs(full));
    EXPECT_LT(RelativeMaxError(g_batch, g_full), 1e-9);
    // A half batch is scaled up to estimate the whole.
    const std::vector<std::int64_t> half(all.begin(), all.begin() + all.size() / 2);
    p.EvaluateSamples(x.data(), half, &batch, g_batch.data());
    EXPECT_GT(batch, 0.3 * full);
    EXPECT_LT(batch, 3.0 * full);
  }
}

TEST(ExampleProblemsTest, NewtonFindsAStationaryPointOfTheLogisticRegression) {
  const ExampleProblem example = LogisticRegression(1000, 6, 3);
  Eigen::VectorXd gradient(example.solution.size());
  double f = 0.0;
  example.problem->Evaluate(example.solution.data(), &f, gradient.data());
  EXPECT_LT(gradient.norm(), 1e-8);
  EXPECT_DOUBLE_EQ(f, example.optimum);
}

TEST(ExampleProblemsTest, KnownSolutionsAreFeasibleAndOptimal) {
  for (const ExampleProblem& example : {Hs71(), NloptTutorial(), QpInequality(), QpMixed()}) {
    SCOPED_TRACE(example.name);
    double f = 0.0;
    example.problem->Evaluate(example.solution.data(), &f, nullptr);
    EXPECT_NEAR(f, example.optimum, 1e-6 * std::max(1.0, std::abs(example.optimum)));
  }
}

}  // namespace
}  // namespace rlsf::solvers
