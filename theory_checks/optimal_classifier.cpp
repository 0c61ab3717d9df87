#include "theory_checks/optimal_classifier.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"
#include "core/random.h"
#include "cost_learning/evaluators.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {
namespace {

using namespace rlsf::cost_learning;

double NormalDensity(double x, double mean, double sigma) {
  const double z = (x - mean) / sigma;
  return std::exp(-0.5 * z * z) / (sigma * std::sqrt(2.0 * std::numbers::pi));
}

std::vector<std::string> FullBatchBackends() {
  std::vector<std::string> names;
  for (const solvers::BackendInfo& info : solvers::ListBackends()) {
    if (info.available && info.capabilities.deterministic) names.push_back(info.name);
  }
  return names;
}

}  // namespace

FitResult LibraryFit(CostModel* model, const FitData& data, const FitOptions& options) {
  const FitResult result = Fit(model, data, options);
  if (!result.ok()) {
    throw std::runtime_error("fit by " + options.solver_name +
                             " failed: " + result.summaries.front().BriefReport());
  }
  return result;
}

double GaussianOptimalPSafe(const OptimalClassifierOptions& options, double x) {
  const double good =
      options.good_samples * NormalDensity(x, options.good_mean, options.good_sigma);
  const double bad = options.bad_samples * NormalDensity(x, options.bad_mean, options.bad_sigma);
  return good / (good + bad);
}

CheckReport CheckOptimalClassifier(const OptimalClassifierOptions& options) {
  CheckReport report;
  report.name = "optimal_classifier";
  report.statement = "Prop. 2: the surrogate's minimiser is p* = d_g / (d_g + d_b)";
  report.seed = options.seed;
  const FitFunction fit = options.fit ? options.fit : FitFunction(LibraryFit);

  // Finite state space: counts from oracle-labelled segments of a random CMDP.
  Rng rng(options.seed, "optimal_classifier/tabular");
  RandomCmdpOptions cmdp_options;
  cmdp_options.num_states = options.num_states;
  const TabularCmdp cmdp = RandomCmdp(cmdp_options, &rng);
  FeedbackSet feedback(1);
  OracleEvaluator oracle;
  FeedbackOptions feedback_options;
  feedback_options.episodes = options.episodes;
  feedback_options.segment_length = options.segment_length;
  const FeedbackCounts counts =
      CollectFeedback(cmdp, UniformPolicy(cmdp), feedback_options, oracle, &rng, &feedback);
  const FitData data = FromFeedback(feedback);
  const std::vector<std::string> backends =
      options.backends.empty() ? FullBatchBackends() : options.backends;
  if (backends.empty()) throw std::runtime_error("no full-batch solver backend in this build");

  ReportTable tabular("finite part: max |p_fitted - n_g / (n_g + n_b)| over states, by backend",
                      {"max abs error", "mean abs error", "iterations"});
  tabular.label_column = "backend";
  double tabular_error = 0.0;
  std::string worst_backend;
  int mixed_states = 0;
  for (int s = 0; s < cmdp.num_states; ++s)
    mixed_states += counts.n_good[s] > 0 && counts.n_bad[s] > 0;
  for (std::size_t b = 0; b < backends.size(); ++b) {
    TabularModel model(1);
    model.RegisterRows(feedback.features().data(), feedback.rows());
    FitOptions fit_options = ReferenceFitOptions(backends[b]);
    fit_options.solver_options.max_iterations = options.max_iterations;
    fit_options.solver_options.max_evaluations = 4 * options.max_iterations;
    const FitResult result = fit(&model, data, fit_options);
    const double iterations =
        result.summaries.empty() ? NAN : static_cast<double>(result.summaries.front().iterations);
    double worst = 0.0, total = 0.0;
    int visited = 0;
    for (int s = 0; s < cmdp.num_states; ++s) {
      const double n = counts.n_good[s] + counts.n_bad[s];
      if (n == 0.0) continue;
      const float row = static_cast<float>(s);
      const double p = Predict(model, std::span<const float>(&row, 1)).p_safe[0];
      const double error = std::abs(p - counts.n_good[s] / n);
      worst = std::max(worst, error);
      total += error;
      ++visited;
    }
    tabular.rows.push_back({worst, total / std::max(visited, 1), iterations});
    tabular.row_labels.push_back(backends[b]);
    if (worst >= tabular_error) worst_backend = backends[b];
    tabular_error = std::max(tabular_error, worst);
  }
  report.parts.push_back(MakePart("finite: max |p_fitted - n_g/(n_g+n_b)| over backends, states",
                                  tabular_error, Relation::kAtMost, 0.0,
                                  options.tabular_tolerance));

  std::string continuous_text = "continuous part skipped";
  if (options.continuous) {
    Rng sample_rng(options.seed, "optimal_classifier/continuous");
    std::vector<float> good(options.good_samples), bad(options.bad_samples);
    for (float& x : good)
      x = static_cast<float>(options.good_mean + options.good_sigma * sample_rng.Normal());
    for (float& x : bad)
      x = static_cast<float>(options.bad_mean + options.bad_sigma * sample_rng.Normal());
    const FitData continuous_data = FromBlocks(1, good, bad);
    MlpModelOptions mlp_options;
    mlp_options.hidden_sizes = {16, 16};
    mlp_options.activation = Activation::kTanh;
    mlp_options.num_threads = 1;
    MlpModel model(1, mlp_options, &sample_rng);
    FitOptions fit_options = ReferenceFitOptions("adam");
    fit_options.solver_options.max_iterations = options.adam_steps;
    fit_options.solver_options.adam.learning_rate = 1e-2;
    fit_options.solver_options.adam.minibatch_size = 1024;
    fit_options.solver_options.adam.seed = DeriveSeed(options.seed, "optimal_classifier/adam");
    fit(&model, continuous_data, fit_options);
    // Minibatch noise at lr 1e-2 leaves ~0.02 of jitter in p: finish at a tenth of the rate on
    // larger minibatches (a step-decay schedule).
    fit_options.solver_options.max_iterations = options.adam_polish_steps;
    fit_options.solver_options.adam.learning_rate = 1e-3;
    fit_options.solver_options.adam.minibatch_size = 4096;
    fit_options.solver_options.adam.seed += 1;
    if (options.adam_polish_steps > 0) fit(&model, continuous_data, fit_options);
    std::vector<float> grid;
    for (double x = options.grid_low; x <= options.grid_high + 1e-9; x += 0.05) {
      grid.push_back(static_cast<float>(x));
    }
    const CostPrediction prediction = Predict(model, grid);
    double worst = 0.0, total = 0.0, worst_x = 0.0;
    ReportTable curve("continuous part: p_fitted vs p* on the grid (every 10th point)",
                      {"x", "p*", "p_fitted", "abs error"});
    for (std::size_t i = 0; i < grid.size(); ++i) {
      const double target = GaussianOptimalPSafe(options, grid[i]);
      const double error = std::abs(prediction.p_safe[i] - target);
      if (error > worst) {
        worst = error;
        worst_x = grid[i];
      }
      total += error;
      if (i % 10 == 0) curve.rows.push_back({grid[i], target, prediction.p_safe[i], error});
    }
    report.tables.push_back(curve);
    report.parts.push_back(MakePart("continuous: max |p_fitted - p*| on the grid", worst,
                                    Relation::kAtMost, 0.0, options.continuous_tolerance));
    report.values.push_back({"continuous_max_error", worst});
    report.values.push_back({"continuous_mean_error", total / grid.size()});
    continuous_text = fmt::format(
        "Continuous: D_g ~ N({}, {}^2) x {}, D_b ~ N({}, {}^2) x {}; a 1-16-16-1 tanh MLP fitted "
        "by Adam ({} steps at lr 1e-2 on minibatches of 1024, then {} at lr 1e-3 on 4096; clip "
        "1) reaches max |p - p*| = {} (at x = "
        "{}), mean {}, on {} grid points in [{}, {}] (tolerance {}; sampling and "
        "minibatch noise account for ~0.01).",
        options.good_mean, options.good_sigma, options.good_samples, options.bad_mean,
        options.bad_sigma, options.bad_samples, options.adam_steps, options.adam_polish_steps,
        FormatNumber(worst), FormatNumber(worst_x), FormatNumber(total / grid.size()), grid.size(),
        options.grid_low, options.grid_high, FormatNumber(options.continuous_tolerance));
  }
  report.tables.insert(report.tables.begin(), tabular);
  report.values.push_back({"tabular_max_error", tabular_error});
  report.values.push_back({"visited_states", static_cast<double>(counts.visited_states())});
  report.values.push_back({"mixed_states", static_cast<double>(mixed_states)});
  report.values.push_back({"backends", static_cast<double>(backends.size())});
  report.details = fmt::format(
      "Finite: {} states of a random CMDP, {} episodes cut into segments of k = {} and labelled "
      "by the oracle ({} segments, {} states; {} states occur in both safe and unsafe segments). "
      "TabularModel fitted by Fit with each full-batch backend ({}): max |p - n_g/(n_g+n_b)| = {} "
      "(worst: {}; tolerance {}; states seen only in unsafe segments have p* = 0, reached only "
      "asymptotically). {}",
      cmdp.num_states, options.episodes, options.segment_length, counts.segments, counts.states,
      mixed_states, JoinNames(backends), FormatNumber(tabular_error), worst_backend,
      FormatNumber(options.tabular_tolerance), continuous_text);
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
