// rlsf solvers [--json]         the backend registry
// rlsf solvers bench [--json]   the shared example problems solved by every backend that takes them

#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "apps/json_util.h"
#include "solvers/example_problems.h"
#include "solvers/minimizer.h"

namespace rlsf::apps {
namespace {

using nlohmann::json;
using solvers::BackendInfo;
using solvers::ExampleProblem;

const char* YesNo(bool value) { return value ? "yes" : "no"; }

int ListSolvers(bool as_json) {
  const std::vector<BackendInfo> backends = solvers::ListBackends();
  if (as_json) {
    json list = json::array();
    for (const BackendInfo& b : backends) {
      list.push_back({{"name", b.name},
                      {"available", b.available},
                      {"bounds", b.capabilities.bounds},
                      {"constrained", b.capabilities.inequality_constraints},
                      {"equality", b.capabilities.equality_constraints},
                      {"stochastic", b.capabilities.stochastic},
                      {"notes", b.notes},
                      {"unavailable_reason", b.unavailable_reason}});
    }
    std::cout << list.dump(2) << "\n";
    return 0;
  }
  fmt::print("{:<12} {:<9} {:<6} {:<11} {:<8} {:<10} {}\n", "backend", "available", "bounds",
             "inequality", "equality", "stochastic", "notes");
  for (const BackendInfo& b : backends) {
    fmt::print("{:<12} {:<9} {:<6} {:<11} {:<8} {:<10} {}\n", b.name, YesNo(b.available),
               YesNo(b.capabilities.bounds), YesNo(b.capabilities.inequality_constraints),
               YesNo(b.capabilities.equality_constraints), YesNo(b.capabilities.stochastic),
               b.available ? b.notes : "not available: " + b.unavailable_reason);
  }
  return 0;
}

bool Takes(const BackendInfo& backend, const solvers::Problem& problem) {
  const solvers::Capabilities& c = backend.capabilities;
  return (problem.NumInequalityConstraints() == 0 || c.inequality_constraints) &&
         (problem.NumEqualityConstraints() == 0 || c.equality_constraints) &&
         (!problem.HasBounds() || c.bounds);
}

solvers::Options BenchOptions(const BackendInfo& backend, const ExampleProblem& example) {
  solvers::Options options;
  options.max_iterations = 100000;
  options.max_evaluations = 200000;
  options.function_tolerance = 1e-14;
  options.gradient_tolerance = 1e-10;
  options.parameter_tolerance = 1e-14;
  options.constraint_tolerance = 1e-6;
  options.time_limit_seconds = 60.0;
  if (backend.capabilities.stochastic) {
    options.max_iterations = 5000;
    options.adam.learning_rate = 1e-2;
    options.adam.minibatch_size = example.problem->NumSamples() > 0 ? 64 : 0;
    options.adam.seed = 1;
  }
  return options;
}

double RelativeError(double value, double reference) {
  if (!std::isfinite(reference)) return std::nan("");
  return std::abs(value - reference) / std::max(1.0, std::abs(reference));
}

int BenchSolvers(bool as_json) {
  json rows = json::array();
  if (!as_json) {
    fmt::print("{:<26} {:<12} {:<18} {:>16} {:>10} {:>9} {:>7} {:>7} {:>9}\n", "problem", "backend",
               "termination", "final_objective", "rel_error", "violation", "iters", "evals", "ms");
  }
  for (const ExampleProblem& example : solvers::BenchProblems()) {
    for (const BackendInfo& backend : solvers::ListBackends()) {
      if (!backend.available || !Takes(backend, *example.problem)) continue;
      const solvers::Options options = BenchOptions(backend, example);
      Eigen::VectorXd x = example.start;
      solvers::Summary summary;
      solvers::CreateMinimizer(backend.name)->Minimize(options, *example.problem, &x, &summary);
      const double error = RelativeError(summary.final_objective, example.optimum);
      const double milliseconds = 1e3 * summary.wall_seconds;
      if (as_json) {
        rows.push_back({{"problem", example.name},
                        {"backend", backend.name},
                        {"termination", solvers::TerminationTypeName(summary.termination)},
                        {"message", summary.message},
                        {"final_objective", Number(summary.final_objective)},
                        {"known_optimum", Number(example.optimum)},
                        {"relative_error", Number(error)},
                        {"max_violation", Number(summary.max_constraint_violation)},
                        {"iterations", summary.iterations},
                        {"evaluations", summary.evaluations},
                        {"milliseconds", milliseconds}});
      } else {
        fmt::print("{:<26} {:<12} {:<18} {:>16.10g} {:>10.2e} {:>9.1e} {:>7} {:>7} {:>9.2f}\n",
                   example.name, backend.name, solvers::TerminationTypeName(summary.termination),
                   summary.final_objective, error, summary.max_constraint_violation,
                   summary.iterations, summary.evaluations, milliseconds);
      }
    }
  }
  if (as_json) std::cout << rows.dump(2) << "\n";
  return 0;
}

}  // namespace

void AddSolversCommands(CLI::App& app, Action& action) {
  auto list_json = std::make_shared<bool>(false);
  auto bench_json = std::make_shared<bool>(false);
  CLI::App* list = app.add_subcommand("solvers", "List the solver backends and what they take");
  list->add_flag("--json", *list_json, "Print JSON");
  CLI::App* bench =
      list->add_subcommand("bench", "Solve the shared example problems with every backend");
  // The parent's callback runs after its subcommand's: leave bench's action in place.
  list->callback([&action, list_json, bench] {
    if (bench->parsed()) return;
    action = [list_json] { return ListSolvers(*list_json); };
  });
  bench->add_flag("--json", *bench_json, "Print JSON");
  bench->callback(
      [&action, bench_json] { action = [bench_json] { return BenchSolvers(*bench_json); }; });
}

}  // namespace rlsf::apps
