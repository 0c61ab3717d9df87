// Adam (Kingma and Ba 2015) with bias correction, optional gradient-norm clipping and projection
// onto the box bounds. With Options::Adam::minibatch_size > 0 and a problem that offers samples,
// each step uses a minibatch estimate of the gradient; otherwise the full gradient.

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/random.h"
#include "solvers/internal/backend.h"
#include "solvers/internal/evaluator.h"

namespace rlsf::solvers::internal {
namespace {

class AdamMinimizer : public Backend {
 public:
  using Backend::Backend;

 protected:
  void DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                  Summary* summary) const override;
};

Rng::State ToRngState(const std::vector<std::uint64_t>& words) {
  Rng::State state{};
  std::copy(words.begin(), words.end(), state.begin());
  return state;
}

void AdamMinimizer::DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                               Summary* summary) const {
  const Options::Adam& adam = options.adam;
  const int n = problem.NumParameters();
  const std::int64_t samples = problem.NumSamples();
  const bool stochastic = adam.minibatch_size > 0 && samples > 0;
  const std::int64_t batch = stochastic ? std::min(adam.minibatch_size, samples) : 0;

  AdamState local;
  AdamState& state = adam.state != nullptr ? *adam.state : local;
  if (state.first_moment.size() != n || state.second_moment.size() != n) {
    state.first_moment.setZero(n);
    state.second_moment.setZero(n);
    state.step = 0;
  }
  Rng rng(adam.seed);
  if (state.rng_state.size() == 4) rng.set_state(ToRngState(state.rng_state));

  Eigen::VectorXd lower(n), upper(n);
  problem.Bounds(lower.data(), upper.data());
  const bool bounded = problem.HasBounds();
  if (bounded) *x = x->cwiseMax(lower).cwiseMin(upper);

  Evaluator evaluator(options, problem);
  Eigen::VectorXd gradient(n);
  std::vector<std::int64_t> minibatch(static_cast<std::size_t>(batch));
  if (stochastic && adam.shuffle_epochs &&
      static_cast<std::int64_t>(state.epoch_order.size()) != samples) {
    state.epoch_order.resize(static_cast<std::size_t>(samples));
    std::iota(state.epoch_order.begin(), state.epoch_order.end(), 0);
    state.epoch_position = samples;  // shuffle before the first draw
  }

  summary->termination = TerminationType::kMaxIterations;
  summary->message = fmt::format("completed {} steps", options.max_iterations);
  // One minibatch of sample indices, from independent draws or the shuffled epochs.
  auto draw = [&] {
    for (std::int64_t& index : minibatch) {
      if (adam.shuffle_epochs) {
        if (state.epoch_position >= samples) {
          for (std::int64_t i = samples - 1; i > 0; --i) {
            std::swap(state.epoch_order[i],
                      state.epoch_order[rng.UniformInt(static_cast<std::uint64_t>(i + 1))]);
          }
          state.epoch_position = 0;
        }
        index = state.epoch_order[state.epoch_position++];
      } else {
        index = static_cast<std::int64_t>(rng.UniformInt(static_cast<std::uint64_t>(samples)));
      }
    }
  };
  // Without full evaluations at the ends (Minimize sets objectives_estimated), the summary's
  // objectives are the first minibatch's and the last minibatch's again at the final point.
  const bool estimate_ends = stochastic && summary->objectives_estimated;
  int iteration = 0;
  for (; iteration < options.max_iterations; ++iteration) {
    double objective = 0.0;
    bool ok;
    if (stochastic) {
      draw();
      ok = evaluator.Samples(x->data(), minibatch, &objective, gradient.data());
      if (ok && iteration == 0 && estimate_ends) summary->initial_objective = objective;
    } else {
      ok = evaluator.Objective(x->data(), &objective, gradient.data());
    }
    if (!ok) break;
    const double gradient_norm = gradient.norm();
    if (!stochastic && gradient_norm <= options.gradient_tolerance) {
      summary->termination = TerminationType::kConvergence;
      summary->message = fmt::format("gradient norm {:.3g} <= gradient_tolerance", gradient_norm);
      break;
    }
    if (adam.gradient_norm_clip > 0.0 && gradient_norm > adam.gradient_norm_clip) {
      gradient *= adam.gradient_norm_clip / gradient_norm;
    }
    ++state.step;
    state.first_moment = adam.beta1 * state.first_moment + (1.0 - adam.beta1) * gradient;
    state.second_moment =
        adam.beta2 * state.second_moment + (1.0 - adam.beta2) * gradient.cwiseAbs2();
    const double correction1 = 1.0 - std::pow(adam.beta1, static_cast<double>(state.step));
    const double correction2 = 1.0 - std::pow(adam.beta2, static_cast<double>(state.step));
    const double step_size = adam.learning_rate * std::sqrt(correction2) / correction1;
    x->array() -= step_size * state.first_moment.array() /
                  (state.second_moment.array().sqrt() + adam.epsilon * std::sqrt(correction2));
    if (bounded) *x = x->cwiseMax(lower).cwiseMin(upper);
    if (!evaluator.EndIteration(iteration + 1, objective, 0.0)) {
      ++iteration;
      break;
    }
  }
  if (estimate_ends && !evaluator.failed()) {
    if (iteration == 0) draw();  // no step taken: no minibatch drawn yet
    double objective = 0.0;
    if (evaluator.Samples(x->data(), minibatch, &objective, gradient.data())) {
      summary->final_objective = objective;
      if (iteration == 0) summary->initial_objective = objective;
    }
  }
  if (evaluator.failed() && evaluator.last_finite_x().size() == n) *x = evaluator.last_finite_x();
  evaluator.ReportStop(summary);
  summary->iterations = iteration;
  summary->evaluations = evaluator.evaluations();
  summary->native_status = 0;
  summary->native_status_name = stochastic ? fmt::format("minibatch {}", batch) : "full batch";
  const Rng::State& words = rng.state();
  state.rng_state.assign(words.begin(), words.end());
}

}  // namespace

std::unique_ptr<Minimizer> MakeAdam(BackendDescription description) {
  return std::make_unique<AdamMinimizer>(std::move(description));
}

}  // namespace rlsf::solvers::internal
