// One conformance suite for every backend: each shared example problem is solved by every built-in
// backend that can take it, and the results are checked against what is known of the solution.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "solvers/example_problems.h"
#include "solvers/minimizer.h"

namespace rlsf::solvers {
namespace {

bool Takes(const BackendInfo& backend, const Problem& problem) {
  const Capabilities& c = backend.capabilities;
  return backend.available &&
         (problem.NumInequalityConstraints() == 0 || c.inequality_constraints) &&
         (problem.NumEqualityConstraints() == 0 || c.equality_constraints) &&
         (!problem.HasBounds() || c.bounds);
}

// Available backends that take the problem; `deterministic` leaves Adam out.
std::vector<std::string> BackendsFor(const Problem& problem, bool deterministic = true) {
  std::vector<std::string> names;
  for (const BackendInfo& backend : ListBackends()) {
    if (Takes(backend, problem) && (!deterministic || backend.capabilities.deterministic)) {
      names.push_back(backend.name);
    }
  }
  return names;
}

Options TightOptions() {
  Options options;
  options.max_iterations = 100000;
  options.max_evaluations = 200000;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-10;
  options.parameter_tolerance = 1e-14;
  options.constraint_tolerance = 1e-6;
  return options;
}

struct Solved {
  Eigen::VectorXd x;
  Summary summary;
};

Solved Solve(const std::string& backend, const ExampleProblem& example,
             const Options& options = TightOptions()) {
  Solved solved{example.start, {}};
  CreateMinimizer(backend)->Minimize(options, *example.problem, &solved.x, &solved.summary);
  return solved;
}

#define FOR_EACH_BACKEND(example, ...)                                                       \
  const std::vector<std::string> backends = BackendsFor(*(example).problem, ##__VA_ARGS__);  \
  if (backends.empty()) GTEST_SKIP() << "no backend in this build takes " << (example).name; \
  for (const std::string& backend : backends)

void ExpectSolved(const ExampleProblem& example, const Solved& solved, double objective_tolerance,
                  double x_tolerance) {
  EXPECT_EQ(solved.summary.termination, TerminationType::kConvergence)
      << solved.summary.BriefReport();
  EXPECT_TRUE(solved.summary.IsSolutionUsable());
  EXPECT_NEAR(solved.summary.final_objective, example.optimum,
              objective_tolerance * std::max(1.0, std::abs(example.optimum)))
      << solved.summary.BriefReport();
  EXPECT_LE((solved.x - example.solution).cwiseAbs().maxCoeff(), x_tolerance);
  EXPECT_LE(solved.summary.max_constraint_violation, 1e-6);
  EXPECT_GT(solved.summary.evaluations, 0);
  EXPECT_GT(solved.summary.wall_seconds, 0.0);
}

TEST(ConformanceTest, Rosenbrock2) {
  const ExampleProblem example = Rosenbrock(2);
  FOR_EACH_BACKEND(example) {
    SCOPED_TRACE(backend);
    ExpectSolved(example, Solve(backend, example), 1e-8, 1e-4);
  }
}

TEST(ConformanceTest, Rosenbrock100) {
  const ExampleProblem example = Rosenbrock(100);
  FOR_EACH_BACKEND(example) {
    // MMA needs finite bounds on this nonconvex problem (it stalls near f = 84 without them, as
    // the registry says); it is held to the boxed form below.
    if (backend == "nlopt-mma") continue;
    SCOPED_TRACE(backend);
    ExpectSolved(example, Solve(backend, example), 1e-8, 1e-4);
  }
}

TEST(ConformanceTest, Rosenbrock100InABox) {
  const ExampleProblem example = RosenbrockBoxed(100);
  FOR_EACH_BACKEND(example) {
    SCOPED_TRACE(backend);
    ExpectSolved(example, Solve(backend, example), 1e-8, 1e-4);
  }
}

TEST(ConformanceTest, LogisticRegressionObjectivesAgreeAcrossBackends) {
  const ExampleProblem example = LogisticRegression(2000, 10, 7);
  std::vector<double> objectives;
  FOR_EACH_BACKEND(example) {
    SCOPED_TRACE(backend);
    const Solved solved = Solve(backend, example);
    ExpectSolved(example, solved, 1e-7, 1e-3);
    objectives.push_back(solved.summary.final_objective);
  }
  for (const double a : objectives) {
    for (const double b : objectives) EXPECT_LE(std::abs(a - b) / std::abs(b), 1e-6);
  }
}

TEST(ConformanceTest, Hs71WithEqualityAndInequality) {
  const ExampleProblem example = Hs71();
  std::vector<Summary> summaries;
  FOR_EACH_BACKEND(example) {
    SCOPED_TRACE(backend);
    const Solved solved = Solve(backend, example);
    ExpectSolved(example, solved, 1e-6, 1e-4);
    EXPECT_NE(solved.summary.multiplier_source, MultiplierSource::kNone);
    EXPECT_LT(solved.summary.stationarity_residual, 1e-4);
    ASSERT_EQ(solved.summary.inequality_multipliers.size(), 1);
    ASSERT_EQ(solved.summary.equality_multipliers.size(), 1);
    EXPECT_GT(solved.summary.inequality_multipliers[0], 0.0);  // the product constraint is active
    summaries.push_back(solved.summary);
  }
  // Backend multipliers (Ipopt) and KKT estimates (NLopt) must agree.
  for (const Summary& a : summaries) {
    EXPECT_NEAR(a.inequality_multipliers[0], summaries[0].inequality_multipliers[0], 1e-3);
    EXPECT_NEAR(a.equality_multipliers[0], summaries[0].equality_multipliers[0], 1e-3);
  }
}

TEST(ConformanceTest, NloptTutorial) {
  const ExampleProblem example = NloptTutorial();
  FOR_EACH_BACKEND(example) {
    SCOPED_TRACE(backend);
    ExpectSolved(example, Solve(backend, example), 1e-5, 1e-4);
  }
}

TEST(ConformanceTest, QuadraticProgramMultipliers) {
  for (const ExampleProblem& example : {QpInequality(), QpMixed()}) {
    SCOPED_TRACE(example.name);
    FOR_EACH_BACKEND(example) {
      SCOPED_TRACE(backend);
      const Solved solved = Solve(backend, example);
      ExpectSolved(example, solved, 1e-6, 1e-4);
      ASSERT_EQ(solved.summary.inequality_multipliers.size(), 2);
      EXPECT_NEAR(solved.summary.inequality_multipliers[0], example.inequality_multipliers[0],
                  1e-4);
      EXPECT_NEAR(solved.summary.inequality_multipliers[1], example.inequality_multipliers[1],
                  1e-4);
      ASSERT_EQ(solved.summary.equality_multipliers.size(), example.equality_multipliers.size());
      for (Eigen::Index j = 0; j < example.equality_multipliers.size(); ++j) {
        EXPECT_NEAR(solved.summary.equality_multipliers[j], example.equality_multipliers[j], 1e-4);
      }
      EXPECT_EQ(solved.summary.multiplier_source,
                backend == "ipopt" ? MultiplierSource::kBackend : MultiplierSource::kKktEstimate);
    }
  }
}

TEST(ConformanceTest, InfeasibleProblemIsReportedAsSuch) {
  const ExampleProblem example = Infeasible();
  FOR_EACH_BACKEND(example) {
    SCOPED_TRACE(backend);
    const Solved solved = Solve(backend, example);
    EXPECT_EQ(solved.summary.termination, TerminationType::kInfeasible)
        << solved.summary.BriefReport();
    EXPECT_FALSE(solved.summary.IsSolutionUsable());
    EXPECT_GE(solved.summary.max_constraint_violation, 0.5);  // the constraints are 2 apart
    EXPECT_EQ(solved.summary.multiplier_source, MultiplierSource::kNone);
  }
}

TEST(ConformanceTest, NanObjectiveIsReportedWithoutCrash) {
  const ExampleProblem example = NanObjective();
  FOR_EACH_BACKEND(example, /*deterministic=*/false) {
    SCOPED_TRACE(backend);
    Options options = TightOptions();
    options.adam.learning_rate = 0.05;
    const Solved solved = Solve(backend, example, options);
    EXPECT_EQ(solved.summary.termination, TerminationType::kNumericalFailure)
        << solved.summary.BriefReport();
    EXPECT_NE(solved.summary.message.find("not finite"), std::string::npos)
        << solved.summary.message;
    // The point left behind is the last finite one, not the NaN one.
    EXPECT_TRUE(std::isfinite(solved.summary.final_objective));
    EXPECT_LE(solved.x[0], 0.5);
  }
}

TEST(ConformanceTest, NanAtTheStartIsReportedBeforeTheBackendRuns) {
  ExampleProblem example = NanObjective();
  example.start << 1.0, 0.0;  // x1 > 0.5: NaN
  FOR_EACH_BACKEND(example, /*deterministic=*/false) {
    SCOPED_TRACE(backend);
    const Solved solved = Solve(backend, example);
    EXPECT_EQ(solved.summary.termination, TerminationType::kNumericalFailure);
    EXPECT_EQ(solved.summary.iterations, 0);
  }
}

// Throws from its objective after a few evaluations.
class ThrowingProblem : public Problem {
 public:
  int NumParameters() const override { return 2; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    if (++calls_ > 3) throw std::runtime_error("boom from the objective");
    *objective = (x[0] - 1.0) * (x[0] - 1.0) + (x[1] + 2.0) * (x[1] + 2.0);
    if (gradient != nullptr) {
      gradient[0] = 2.0 * (x[0] - 1.0);
      gradient[1] = 2.0 * (x[1] + 2.0);
    }
    return true;
  }
  int NumInequalityConstraints() const override { return with_constraint_ ? 1 : 0; }
  bool EvaluateInequalities(const double* x, double* values, double* jacobian) const override {
    values[0] = x[0] - 10.0;
    if (jacobian != nullptr) {
      jacobian[0] = 1.0;
      jacobian[1] = 0.0;
    }
    return true;
  }
  bool with_constraint_ = false;
  mutable int calls_ = 0;
};

TEST(ConformanceTest, ExceptionsNeverCrossTheBackendAndAreRecorded) {
  for (const BackendInfo& backend : ListBackends()) {
    if (!backend.available) continue;
    SCOPED_TRACE(backend.name);
    ThrowingProblem problem;
    problem.with_constraint_ = backend.capabilities.inequality_constraints;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
    Summary summary;
    EXPECT_NO_THROW(CreateMinimizer(backend.name)->Minimize(TightOptions(), problem, &x, &summary));
    EXPECT_EQ(summary.termination, TerminationType::kProblemError) << summary.BriefReport();
    EXPECT_NE(summary.message.find("boom from the objective"), std::string::npos)
        << summary.message;
  }
}

TEST(ConformanceTest, CallbackCanStopEveryBackend) {
  const ExampleProblem example = Rosenbrock(2);
  for (const BackendInfo& backend : ListBackends()) {
    if (!backend.available) continue;
    SCOPED_TRACE(backend.name);
    Options options = TightOptions();
    int calls = 0;
    options.callback = [&calls](const IterationInfo&) {
      return ++calls >= 3 ? CallbackResult::kStop : CallbackResult::kContinue;
    };
    const Solved solved = Solve(backend.name, example, options);
    EXPECT_EQ(solved.summary.termination, TerminationType::kUserStop)
        << solved.summary.BriefReport();
    EXPECT_EQ(calls, 3);
    EXPECT_TRUE(solved.summary.IsSolutionUsable());
  }
}

// Each evaluation takes a millisecond: a time limit must end the solve.
class SlowProblem : public Problem {
 public:
  int NumParameters() const override { return 2; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    // A slowly converging valley (Rosenbrock) so that no backend finishes first.
    const double a = x[1] - x[0] * x[0], b = 1.0 - x[0];
    *objective = 100.0 * a * a + b * b;
    if (gradient != nullptr) {
      gradient[0] = -400.0 * a * x[0] - 2.0 * b;
      gradient[1] = 200.0 * a;
    }
    return true;
  }
};

TEST(ConformanceTest, TimeLimitEndsEveryBackend) {
  for (const BackendInfo& backend : ListBackends()) {
    if (!backend.available) continue;
    SCOPED_TRACE(backend.name);
    SlowProblem problem;
    Options options = TightOptions();
    options.time_limit_seconds = 0.02;
    options.adam.learning_rate = 1e-4;
    Eigen::VectorXd x(2);
    x << -1.2, 1.0;
    Summary summary;
    CreateMinimizer(backend.name)->Minimize(options, problem, &x, &summary);
    EXPECT_EQ(summary.termination, TerminationType::kTimeLimit) << summary.BriefReport();
    EXPECT_LT(summary.wall_seconds, 1.0);
  }
}

TEST(SummaryTest, StartsAtSentinels) {
  const Summary summary;
  EXPECT_EQ(summary.termination, TerminationType::kNotRun);
  EXPECT_EQ(summary.message, "Minimize was not called");
  EXPECT_EQ(summary.iterations, -1);
  EXPECT_TRUE(std::isnan(summary.final_objective));
  EXPECT_FALSE(summary.IsSolutionUsable());
  EXPECT_NE(summary.BriefReport().find("NOT_RUN"), std::string::npos);
}

}  // namespace
}  // namespace rlsf::solvers
