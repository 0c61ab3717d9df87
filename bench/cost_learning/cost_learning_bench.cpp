// The classifier fit through the library's own training function (cost_learning::Fit):
//   (a) the reference update: 500 Adam steps, minibatch 8192, MLP 28-64-64-1 ReLU, on buffers of
//       10^6 states (D_g and D_b), as the RLSF loop runs it each iteration;
//   (b) full-batch fits of the same MLP on the 10^6 states by each full-batch backend, a fixed
//       number of iterations each (seconds per iteration and the objective reached).
// Achieved GFLOP/s are quoted beside this machine's FMA ceiling measured in the same run.
//
//   build/bench/cost_learning/cost_learning_bench [--repetitions N] [--threads N]
//                                                 [--lbfgs-iterations N]
//
// Prints one JSON object; times are medians over the repetitions.

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "bench/common/bench_util.h"
#include "bench/common/machine_peak.h"
#include "core/timer.h"
#include "cost_learning/fitter.h"

namespace {

using rlsf::bench::IntFlag;
using rlsf::bench::Median;

using namespace rlsf::cost_learning;

// 10^6 states of 28 features: unsafe iff a fixed linear score is high (a fifth of them).
struct Buffers {
  std::vector<float> safe, unsafe;
};

Buffers MakeBuffers(int rows, int dim) {
  rlsf::Rng rng(2024, "classifier_bench");
  Buffers buffers;
  std::vector<float> x(dim);
  for (int i = 0; i < rows; ++i) {
    double score = 0.0;
    for (int j = 0; j < dim; ++j) {
      x[j] = static_cast<float>(rng.Normal());
      score += (j % 3 == 0 ? 1.0 : -0.5) * x[j];
    }
    auto& target = score > 1.9 ? buffers.unsafe : buffers.safe;
    target.insert(target.end(), x.begin(), x.end());
  }
  return buffers;
}

}  // namespace

int main(int argc, char** argv) {
  const int repetitions = IntFlag(argc, argv, "--repetitions", 3);
  const int threads =
      IntFlag(argc, argv, "--threads", static_cast<int>(std::thread::hardware_concurrency()));
  const int lbfgs_iterations = IntFlag(argc, argv, "--lbfgs-iterations", 20);
  const int dim = 28, rows = 1000000;
  const Buffers buffers = MakeBuffers(rows, dim);
  const FitData data = FromBlocks(dim, buffers.safe, buffers.unsafe);

  MlpModelOptions mlp;
  mlp.hidden_sizes = {64, 64};
  mlp.num_threads = threads;

  // (a) the reference update, through Fit as the RLSF loop calls it (without the losses over all
  // the data, which are timed apart: one forward pass over the 10^6 states).
  std::vector<double> seconds, loss_seconds;
  double final_loss = 0.0;
  double flops = 0.0;
  for (int r = 0; r < repetitions; ++r) {
    rlsf::Rng rng(r, "init");
    MlpModel model(dim, mlp, &rng);
    FitOptions options = ReferenceFitOptions("adam");
    options.solver_options.adam.seed = static_cast<std::uint64_t>(r);
    options.evaluate_surrogate_loss = false;
    options.evaluate_mle_loss = false;
    const rlsf::Stopwatch watch;
    const FitResult result = Fit(&model, data, options);
    seconds.push_back(watch.ElapsedSeconds());
    final_loss = result.summaries[0].final_objective;
    const rlsf::Stopwatch loss_watch;
    const FitProblem problem(&model, data, LossKind::kSurrogate, 0.0, options.chunk_rows);
    const double loss = problem.LossSum(LossKind::kSurrogate);
    loss_seconds.push_back(loss_watch.ElapsedSeconds());
    if (!std::isfinite(loss)) return 1;
    flops =
        500.0 * (model.network().ForwardFlops(8192) + model.network().BackwardFlops(8192, false));
  }
  const double update_seconds = Median(seconds);

  // (b) full-batch backends on all 10^6 states.
  nlohmann::json full_batch = nlohmann::json::array();
  for (const std::string backend : {"ceres-lbfgs", "nlopt-lbfgs", "ipopt"}) {
    if (!rlsf::solvers::CreateMinimizer(backend)->available()) continue;
    std::vector<double> times;
    rlsf::solvers::Summary summary;
    for (int r = 0; r < repetitions; ++r) {
      rlsf::Rng rng(0, "init");
      MlpModel model(dim, mlp, &rng);
      FitOptions options = ReferenceFitOptions(backend);
      options.solver_options.max_iterations = lbfgs_iterations;
      const rlsf::Stopwatch watch;
      const FitResult result = Fit(&model, data, options);
      times.push_back(result.summaries[0].wall_seconds);
      summary = result.summaries[0];
    }
    full_batch.push_back(
        {{"backend", backend},
         {"iterations", summary.iterations},
         {"evaluations", summary.evaluations},
         {"seconds_median", Median(times)},
         {"seconds_per_evaluation", Median(times) / summary.evaluations},
         {"initial_objective", summary.initial_objective},
         {"final_objective", summary.final_objective},
         {"termination", rlsf::solvers::TerminationTypeName(summary.termination)}});
  }

  const double ceiling_1 = rlsf::bench::FmaCeilingGflops(1);
  const double ceiling_n = rlsf::bench::FmaCeilingGflops(threads);
  const nlohmann::json report = {
      {"benchmark", "cost_learning_fit"},
      {"states", rows},
      {"unsafe_states", buffers.unsafe.size() / dim},
      {"threads", threads},
      {"reference_update",
       {{"what",
         "500 Adam steps, minibatch 8192, MLP 28-64-64-1 ReLU, through cost_learning::Fit "
         "(ReferenceFitOptions(\"adam\"), without the losses over all the data)"},
        {"seconds_median", update_seconds},
        {"seconds", seconds},
        {"final_minibatch_objective", final_loss},
        {"full_data_loss_seconds_median", Median(loss_seconds)},
        {"gflop", flops / 1e9},
        {"achieved_gflops", flops / update_seconds / 1e9},
        {"pytorch_seconds_bare_loop", 3.1},
        {"pytorch_seconds_reference_function", 4.8},
        {"target_seconds", 1.0}}},
      {"full_batch", full_batch},
      {"fma_ceiling_gflops_1thread", ceiling_1},
      {"fma_ceiling_gflops", ceiling_n},
      {"eigen_sgemm_1024_gflops_1thread", rlsf::bench::EigenSgemmGflops(1024)}};
  std::cout << report.dump(2) << "\n";
  return 0;
}
