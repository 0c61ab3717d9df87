#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <span>

#include "solvers/example_problems.h"
#include "solvers/minimizer.h"

namespace rlsf::solvers {
namespace {

Options AdamOptions(int steps, std::int64_t minibatch) {
  Options options;
  options.max_iterations = steps;
  options.adam.learning_rate = 0.02;
  options.adam.minibatch_size = minibatch;
  options.adam.seed = 3;
  return options;
}

TEST(AdamTest, StochasticLeastSquaresReachesTheSolution) {
  const ExampleProblem example = StochasticLeastSquares(2000, 10, 11);
  Options options = AdamOptions(6000, 64);
  Eigen::VectorXd x = example.start;
  Summary summary;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
  EXPECT_EQ(summary.termination, TerminationType::kMaxIterations) << summary.BriefReport();
  EXPECT_EQ(summary.iterations, 6000);
  EXPECT_EQ(summary.native_status_name, "minibatch 64");
  // Stated tolerance: within 2% of |x*| (the minibatch noise floor at this learning rate; from the
  // start the error is 100%), and the excess objective below 1e-4 of the initial excess.
  EXPECT_LE((x - example.solution).norm(), 0.02 * example.solution.norm())
      << (x - example.solution).norm();
  EXPECT_LE(summary.final_objective - example.optimum,
            1e-4 * (summary.initial_objective - example.optimum));
}

TEST(AdamTest, SameSeedSameResultOtherSeedOtherResult) {
  const ExampleProblem example = StochasticLeastSquares(500, 5, 1);
  auto run = [&](std::uint64_t seed) {
    Options options = AdamOptions(200, 16);
    options.adam.seed = seed;
    Eigen::VectorXd x = example.start;
    Summary summary;
    CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
    return x;
  };
  EXPECT_EQ(run(1), run(1));
  EXPECT_NE(run(1), run(2));
}

TEST(AdamTest, WarmStartContinuesExactlyLikeOneLongRun) {
  const ExampleProblem example = StochasticLeastSquares(500, 5, 1);
  Eigen::VectorXd long_x = example.start;
  Summary summary;
  CreateMinimizer("adam")->Minimize(AdamOptions(400, 16), *example.problem, &long_x, &summary);

  AdamState state;
  Options options = AdamOptions(200, 16);
  options.adam.state = &state;
  Eigen::VectorXd x = example.start;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
  EXPECT_EQ(state.step, 200);
  CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
  EXPECT_EQ(state.step, 400);
  EXPECT_EQ(x, long_x);  // bit for bit
}

TEST(AdamTest, FullBatchConvergesOnGradientTolerance) {
  const ExampleProblem example = Rosenbrock(2);
  Options options;
  options.max_iterations = 200000;
  options.adam.learning_rate = 0.01;
  options.gradient_tolerance = 1e-6;
  Eigen::VectorXd x = example.start;
  Summary summary;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
  EXPECT_EQ(summary.termination, TerminationType::kConvergence) << summary.BriefReport();
  EXPECT_LT(summary.iterations, 200000);
  EXPECT_LE((x - example.solution).norm(), 1e-3);
}

TEST(AdamTest, GradientClippingBoundsTheFirstStep) {
  // With clipping c, Adam's first step is lr * sign(g) per coordinate regardless of |g|; what
  // clipping changes is the direction mix: check the clipped gradient was used by comparing two
  // runs whose gradients differ only in scale.
  const ExampleProblem example = Rosenbrock(2);
  Options options;
  options.max_iterations = 5;
  options.adam.learning_rate = 1e-3;
  options.adam.gradient_norm_clip = 1.0;
  Eigen::VectorXd clipped = example.start;
  Summary summary;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &clipped, &summary);
  options.adam.gradient_norm_clip = 0.0;
  Eigen::VectorXd unclipped = example.start;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &unclipped, &summary);
  EXPECT_NE(clipped, unclipped);
  // Each step moves every coordinate by at most about the learning rate.
  EXPECT_LE((clipped - example.start).cwiseAbs().maxCoeff(), 5 * 1e-3 * 1.01);
}

TEST(AdamTest, BoundsAreKeptByProjection) {
  const ExampleProblem example = RosenbrockBoxed(4);
  Options options;
  options.max_iterations = 2000;
  options.adam.learning_rate = 0.5;  // large steps would leave the box
  Eigen::VectorXd x = example.start;
  Summary summary;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
  EXPECT_LE(x.cwiseAbs().maxCoeff(), 5.0);
  EXPECT_EQ(summary.max_constraint_violation, 0.0);
}

// Records which samples each minibatch used.
class CountingProblem : public Problem {
 public:
  int NumParameters() const override { return 1; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    *objective = x[0] * x[0];
    if (gradient != nullptr) gradient[0] = 2.0 * x[0];
    return true;
  }
  std::int64_t NumSamples() const override { return 10; }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override {
    seen.insert(seen.end(), samples.begin(), samples.end());
    return Evaluate(x, objective, gradient);
  }
  mutable std::vector<std::int64_t> seen;
};

TEST(AdamTest, ShuffledEpochsVisitEverySampleOncePerEpoch) {
  CountingProblem problem;
  Options options;
  options.max_iterations = 10;  // 10 minibatches of 5 = 5 epochs of 10 samples
  options.adam.minibatch_size = 5;
  options.adam.shuffle_epochs = true;
  Eigen::VectorXd x = Eigen::VectorXd::Ones(1);
  Summary summary;
  CreateMinimizer("adam")->Minimize(options, problem, &x, &summary);
  ASSERT_EQ(problem.seen.size(), 50u);
  for (int epoch = 0; epoch < 5; ++epoch) {
    const std::set<std::int64_t> distinct(problem.seen.begin() + 10 * epoch,
                                          problem.seen.begin() + 10 * (epoch + 1));
    EXPECT_EQ(distinct.size(), 10u) << "epoch " << epoch;
  }
  // Not the identity order every epoch.
  EXPECT_NE(std::vector<std::int64_t>(problem.seen.begin(), problem.seen.begin() + 10),
            std::vector<std::int64_t>(problem.seen.begin() + 10, problem.seen.begin() + 20));
}

// Counts the full evaluations (and those that asked for a gradient) of the problem it wraps.
class EvaluationCounter : public Problem {
 public:
  explicit EvaluationCounter(const Problem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int NumParameters() const override { return inner_.NumParameters(); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    ++full;
    if (gradient != nullptr) ++full_with_gradient;
    return inner_.Evaluate(x, objective, gradient);
  }
  std::int64_t NumSamples() const override { return inner_.NumSamples(); }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override {
    ++minibatches;
    return inner_.EvaluateSamples(x, samples, objective, gradient);
  }
  mutable int full = 0, full_with_gradient = 0, minibatches = 0;

 private:
  const Problem& inner_;
};

TEST(AdamTest, WithoutEndEvaluationsTheSummaryReportsMinibatchEstimates) {
  const ExampleProblem example = StochasticLeastSquares(2000, 10, 11);
  const Options options = AdamOptions(300, 64);
  // By default: the full objective at both ends, without its gradient (unconstrained).
  const EvaluationCounter exact(*example.problem);
  Eigen::VectorXd x_exact = example.start;
  Summary with_ends;
  CreateMinimizer("adam")->Minimize(options, exact, &x_exact, &with_ends);
  EXPECT_EQ(exact.full, 2);
  EXPECT_EQ(exact.full_with_gradient, 0);
  EXPECT_EQ(exact.minibatches, 300);
  EXPECT_FALSE(with_ends.objectives_estimated);

  Options estimated = options;
  estimated.evaluate_stochastic_ends = false;
  const EvaluationCounter counted(*example.problem);
  Eigen::VectorXd x = example.start;
  Summary summary;
  CreateMinimizer("adam")->Minimize(estimated, counted, &x, &summary);
  EXPECT_EQ(counted.full, 0);
  EXPECT_EQ(counted.minibatches, 301);  // the steps, and the last minibatch at the final point
  EXPECT_EQ(summary.evaluations, 301);
  EXPECT_TRUE(summary.objectives_estimated);
  EXPECT_NE(summary.BriefReport().find("minibatch estimates"), std::string::npos);
  EXPECT_EQ(summary.termination, TerminationType::kMaxIterations) << summary.BriefReport();
  EXPECT_EQ(x, x_exact);  // the same steps, bit for bit
  // Estimates of the same quantities: within the minibatch noise of the exact ends (the start
  // is far from the solution, so the relative noise of a 64-row mean is small there).
  ASSERT_TRUE(std::isfinite(summary.initial_objective));
  ASSERT_TRUE(std::isfinite(summary.final_objective));
  EXPECT_NEAR(summary.initial_objective, with_ends.initial_objective,
              0.5 * with_ends.initial_objective);
  EXPECT_LT(summary.final_objective, 0.5 * summary.initial_objective);
}

TEST(ZeroBudgetTest, EveryBackendReturnsTheStartUnchanged) {
  const ExampleProblem example = Rosenbrock(2);
  for (const BackendInfo& info : ListBackends()) {
    if (!info.available) continue;
    Options options;
    options.max_iterations = 0;
    Eigen::VectorXd x = example.start;
    Summary summary;
    CreateMinimizer(info.name)->Minimize(options, *example.problem, &x, &summary);
    EXPECT_EQ(x, example.start) << info.name;
    EXPECT_EQ(summary.iterations, 0) << info.name;
    EXPECT_EQ(summary.initial_objective, summary.final_objective) << info.name;
    EXPECT_TRUE(summary.IsSolutionUsable()) << info.name << ": " << summary.BriefReport();
  }
}

}  // namespace
}  // namespace rlsf::solvers

namespace rlsf::solvers {
namespace {

TEST(ReturnBestPointTest, AWanderingSolveReturnsTheBestPointItEvaluated) {
  // Adam with a learning rate far too large: its first step jumps from near the minimum of a
  // quadratic to far beyond it, and its last point is worse than the start.
  const ExampleProblem example = StochasticLeastSquares(50, 2, 3);
  Options options;
  options.max_iterations = 7;
  options.adam.learning_rate = 5.0;
  double best_seen = std::numeric_limits<double>::infinity();
  options.callback = [&best_seen](const IterationInfo& info) {
    best_seen = std::min(best_seen, info.objective);
    return CallbackResult::kContinue;
  };
  Eigen::VectorXd x = example.solution;
  x[0] += 0.1;
  const Eigen::VectorXd start = x;
  Summary summary;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &x, &summary);
  EXPECT_NE(summary.message.find("returned the best point evaluated"), std::string::npos)
      << summary.message;
  EXPECT_LE(summary.final_objective, best_seen);

  options.return_best_point = false;
  Eigen::VectorXd last = start;
  CreateMinimizer("adam")->Minimize(options, *example.problem, &last, &summary);
  EXPECT_GT(summary.final_objective, best_seen);
  EXPECT_EQ(summary.message.find("returned the best point"), std::string::npos);
}

}  // namespace
}  // namespace rlsf::solvers
