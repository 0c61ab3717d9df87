// Logistic regression, 100,000 rows x 30 features (+ bias): the wall time each deterministic
// backend needs to reach the common optimum within 1e-6 relative, and Adam's objective after a
// fixed budget. The optimum comes from Newton's method, independently of the backends.
//
//   build/bench/solvers/solvers_logistic_bench [--repetitions N] [--rows R] [--features F]
//
// Prints one JSON object. Times are medians over the repetitions.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bench/common/bench_util.h"
#include "core/timer.h"
#include "solvers/example_problems.h"
#include "solvers/minimizer.h"

namespace {

using rlsf::bench::IntFlag;
using rlsf::bench::Median;

using rlsf::solvers::CallbackResult;
using rlsf::solvers::IterationInfo;

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = IntFlag(argc, argv, "--repetitions", 5);
  const int rows = IntFlag(argc, argv, "--rows", 100000);
  const int features = IntFlag(argc, argv, "--features", 30);
  const double relative_target = 1e-6;

  rlsf::Stopwatch setup;
  const rlsf::solvers::ExampleProblem example =
      rlsf::solvers::LogisticRegression(rows, features, 2024);
  const double optimum = example.optimum;
  const double target = optimum + relative_target * std::abs(optimum);

  // One full objective + gradient evaluation, for scale.
  std::vector<double> evaluation_seconds;
  Eigen::VectorXd gradient(example.start.size());
  for (int r = 0; r < 20; ++r) {
    double f = 0.0;
    rlsf::Stopwatch watch;
    example.problem->Evaluate(example.start.data(), &f, gradient.data());
    evaluation_seconds.push_back(watch.ElapsedSeconds());
  }

  nlohmann::json results = nlohmann::json::array();
  for (const rlsf::solvers::BackendInfo& backend : rlsf::solvers::ListBackends()) {
    if (!backend.available) continue;
    rlsf::solvers::Options options;
    options.max_iterations = 10000;
    options.max_evaluations = 100000;
    options.function_tolerance = 1e-15;
    options.gradient_tolerance = 1e-12;
    options.parameter_tolerance = 1e-15;
    const bool stochastic = backend.capabilities.stochastic;
    if (stochastic) {
      // A fixed budget: 20 epochs of minibatches of 1,000.
      options.max_iterations = 20 * rows / 1000;
      options.adam.minibatch_size = 1000;
      options.adam.learning_rate = 0.01;
      options.adam.seed = 1;
    } else {
      options.callback = [target](const IterationInfo& info) {
        return info.objective <= target ? CallbackResult::kStop : CallbackResult::kContinue;
      };
    }
    std::vector<double> seconds;
    rlsf::solvers::Summary summary;
    for (int r = 0; r < repetitions; ++r) {
      Eigen::VectorXd x = example.start;
      rlsf::solvers::CreateMinimizer(backend.name)
          ->Minimize(options, *example.problem, &x, &summary);
      seconds.push_back(summary.wall_seconds);
    }
    const double gap = (summary.final_objective - optimum) / std::abs(optimum);
    results.push_back({{"backend", backend.name},
                       {"budget", stochastic ? "fixed: 20 epochs, minibatch 1000, lr 0.01"
                                             : "until within 1e-6 of the optimum"},
                       {"reached_target", summary.final_objective <= target},
                       {"relative_gap", gap},
                       {"seconds_median", Median(seconds)},
                       {"seconds", seconds},
                       {"iterations", summary.iterations},
                       {"evaluations", summary.evaluations},
                       {"termination", rlsf::solvers::TerminationTypeName(summary.termination)}});
  }
  nlohmann::json report = {{"benchmark", "logistic_regression"},
                           {"rows", rows},
                           {"features", features},
                           {"optimum", optimum},
                           {"relative_target", relative_target},
                           {"repetitions", repetitions},
                           {"full_evaluation_ms_median", 1e3 * Median(evaluation_seconds)},
                           {"results", results}};
  std::cout << report.dump(2) << "\n";
  return 0;
}
