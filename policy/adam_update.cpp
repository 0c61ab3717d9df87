#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/check.h"
#include "core/random.h"
#include "policy/update_forms.h"

namespace rlsf::policy {
namespace {

Rng::State ToRngState(const std::vector<std::uint64_t>& words) {
  Rng::State state{};
  std::copy(words.begin(), words.end(), state.begin());
  return state;
}

}  // namespace

std::int64_t StepsOf(const AdamSchedule& schedule, std::int64_t rows) {
  if (schedule.minibatch_size <= 0) return schedule.epochs;
  const std::int64_t per_epoch = (rows + schedule.minibatch_size - 1) / schedule.minibatch_size;
  return static_cast<std::int64_t>(schedule.epochs) * per_epoch;
}

std::int64_t StepsPerEpoch(const AdamSchedule& schedule, std::int64_t rows) {
  if (schedule.minibatch_size <= 0) return 1;
  return (rows + schedule.minibatch_size - 1) / schedule.minibatch_size;
}

solvers::Summary DirectSummary(const DirectAdamResult& result, double before, double after,
                               double seconds, const std::string& note) {
  solvers::Summary summary;
  summary.backend = "adam (direct)";
  summary.iterations = result.steps;
  summary.evaluations = result.steps;
  summary.initial_objective = before;
  summary.final_objective = after;
  summary.wall_seconds = seconds;
  if (result.failed) {
    summary.termination = solvers::TerminationType::kNumericalFailure;
    summary.message = "a non-finite objective or gradient; kept the last finite point";
  } else if (result.stopped) {
    summary.termination = solvers::TerminationType::kUserStop;
    summary.message = note.empty() ? "stopped early" : note;
  } else {
    summary.termination = solvers::TerminationType::kMaxIterations;
    summary.message = fmt::format("completed {} steps", result.steps);
  }
  summary.native_status_name = note;
  return summary;
}

solvers::Options SolverOptionsFor(const AdamSchedule& schedule, int max_steps, std::uint64_t seed,
                                  solvers::AdamState* state) {
  solvers::Options options;
  options.max_iterations = max_steps;
  options.max_evaluations = std::numeric_limits<int>::max();
  options.gradient_tolerance = 0.0;  // a fixed number of steps, as the direct loop
  options.adam.learning_rate = schedule.learning_rate;
  options.adam.beta1 = schedule.beta1;
  options.adam.beta2 = schedule.beta2;
  options.adam.epsilon = schedule.epsilon;
  options.adam.gradient_norm_clip = schedule.gradient_norm_clip;
  options.adam.minibatch_size = schedule.minibatch_size;
  options.adam.shuffle_epochs = true;
  options.adam.seed = seed;
  options.adam.state = state;
  return options;
}

DirectAdamResult RunDirectAdam(const solvers::Problem& problem, const AdamSchedule& schedule,
                               int max_steps, std::uint64_t seed, solvers::AdamState* state,
                               Eigen::VectorXd* x, const std::function<bool(int)>& after_step) {
  // The arithmetic of solvers/adam_minimizer.cpp, expression for expression, so that both drivers
  // produce the same bits.
  RLSF_CHECK(state != nullptr && x != nullptr);
  const int n = problem.NumParameters();
  RLSF_CHECK(x->size() == n);
  const std::int64_t samples = problem.NumSamples();
  const bool stochastic = schedule.minibatch_size > 0 && samples > 0;
  const std::int64_t batch = stochastic ? std::min(schedule.minibatch_size, samples) : 0;
  if (state->first_moment.size() != n || state->second_moment.size() != n) {
    state->first_moment.setZero(n);
    state->second_moment.setZero(n);
    state->step = 0;
  }
  Rng rng(seed);
  if (state->rng_state.size() == 4) rng.set_state(ToRngState(state->rng_state));
  if (stochastic && static_cast<std::int64_t>(state->epoch_order.size()) != samples) {
    state->epoch_order.resize(static_cast<std::size_t>(samples));
    std::iota(state->epoch_order.begin(), state->epoch_order.end(), 0);
    state->epoch_position = samples;
  }
  std::vector<std::int64_t> minibatch(static_cast<std::size_t>(batch));
  Eigen::VectorXd gradient(n);
  Eigen::VectorXd previous = *x;
  DirectAdamResult result;
  for (int iteration = 0; iteration < max_steps; ++iteration) {
    double objective = 0.0;
    bool ok;
    if (stochastic) {
      for (std::int64_t& index : minibatch) {
        if (state->epoch_position >= samples) {
          for (std::int64_t i = samples - 1; i > 0; --i) {
            std::swap(state->epoch_order[i],
                      state->epoch_order[rng.UniformInt(static_cast<std::uint64_t>(i + 1))]);
          }
          state->epoch_position = 0;
        }
        index = state->epoch_order[state->epoch_position++];
      }
      ok = problem.EvaluateSamples(x->data(), minibatch, &objective, gradient.data());
    } else {
      ok = problem.Evaluate(x->data(), &objective, gradient.data());
    }
    if (!ok || !std::isfinite(objective) || !gradient.allFinite()) {
      result.failed = true;
      if (iteration > 0) *x = previous;
      break;
    }
    if (iteration == 0) result.first_objective = objective;
    result.last_objective = objective;
    const double gradient_norm = gradient.norm();
    if (schedule.gradient_norm_clip > 0.0 && gradient_norm > schedule.gradient_norm_clip) {
      gradient *= schedule.gradient_norm_clip / gradient_norm;
    }
    previous = *x;
    ++state->step;
    state->first_moment = schedule.beta1 * state->first_moment + (1.0 - schedule.beta1) * gradient;
    state->second_moment =
        schedule.beta2 * state->second_moment + (1.0 - schedule.beta2) * gradient.cwiseAbs2();
    const double correction1 = 1.0 - std::pow(schedule.beta1, static_cast<double>(state->step));
    const double correction2 = 1.0 - std::pow(schedule.beta2, static_cast<double>(state->step));
    const double step_size = schedule.learning_rate * std::sqrt(correction2) / correction1;
    x->array() -= step_size * state->first_moment.array() /
                  (state->second_moment.array().sqrt() + schedule.epsilon * std::sqrt(correction2));
    result.steps = iteration + 1;
    if (after_step && !after_step(iteration + 1)) {
      result.stopped = true;
      break;
    }
  }
  const Rng::State& words = rng.state();
  state->rng_state.assign(words.begin(), words.end());
  return result;
}

void AdamActorUpdate(const UpdateOptions& options, const ClippedSurrogateProblem& problem,
                     std::int64_t rows, std::uint64_t seed, solvers::AdamState* actor_state,
                     Eigen::VectorXd* x_out, UpdateReport* report) {
  Eigen::VectorXd& x = *x_out;
  const AdamSchedule& schedule = options.actor;
  const int steps = static_cast<int>(StepsOf(schedule, rows));
  const std::int64_t per_epoch = StepsPerEpoch(schedule, rows);
  const bool full_batch = schedule.minibatch_size <= 0;
  double epoch_kl_sum = 0.0;
  // Called after step `step`: the statistics of the evaluation that made it are those at the
  // point before the step (the reference checks that KL before its next step).
  auto keep_going = [&](int step) {
    if (options.target_kl <= 0.0) return true;
    if (full_batch) {
      const double kl = problem.last().approx_kl;
      if (kl > options.target_kl) {
        report->stop_reason =
            fmt::format("approx-KL {:.4g} > {:.4g} after step {}", kl, options.target_kl, step);
        return false;
      }
      return true;
    }
    epoch_kl_sum += problem.last().approx_kl;
    if (step % per_epoch != 0) return true;
    const double kl = epoch_kl_sum / static_cast<double>(per_epoch);
    epoch_kl_sum = 0.0;
    if (kl > options.target_kl) {
      report->stop_reason = fmt::format("epoch mean approx-KL {:.4g} > {:.4g} after epoch {}", kl,
                                        options.target_kl, step / per_epoch);
      return false;
    }
    return true;
  };
  if (options.driver == AdamDriver::kSolver) {
    solvers::Options solver_options = SolverOptionsFor(schedule, steps, seed, actor_state);
    solver_options.callback = [&](const solvers::IterationInfo& info) {
      return keep_going(info.iteration) ? solvers::CallbackResult::kContinue
                                        : solvers::CallbackResult::kStop;
    };
    solvers::CreateMinimizer("adam")->Minimize(solver_options, problem, &x, &report->actor_summary);
    report->actor_steps = report->actor_summary.iterations;
    report->early_stopped =
        report->actor_summary.termination == solvers::TerminationType::kUserStop;
  } else {
    const DirectAdamResult result =
        RunDirectAdam(problem, schedule, steps, seed, actor_state, &x, keep_going);
    report->actor_steps = result.steps;
    report->early_stopped = result.stopped;
    report->actor_summary =
        DirectSummary(result, report->actor_loss_before, std::nan(""), 0.0, report->stop_reason);
  }
}

}  // namespace rlsf::policy
