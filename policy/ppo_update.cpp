#include "policy/ppo_update.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <numeric>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"
#include "core/serialize.h"
#include "core/timer.h"
#include "solvers/kkt.h"

namespace rlsf::policy {
namespace {

// A constraint within this of its bound counts as active for the KKT multiplier estimate.
constexpr double kMultiplierActiveTolerance = 1e-5;

const std::vector<std::string>& KnownSolvers() {
  static const std::vector<std::string> names = {"adam",  "ceres-lbfgs", "nlopt-lbfgs",
                                                 "ipopt", "nlopt-mma",   "nlopt-slsqp"};
  return names;
}

std::int64_t StepsOf(const AdamSchedule& schedule, std::int64_t rows) {
  if (schedule.minibatch_size <= 0) return schedule.epochs;
  const std::int64_t per_epoch = (rows + schedule.minibatch_size - 1) / schedule.minibatch_size;
  return static_cast<std::int64_t>(schedule.epochs) * per_epoch;
}

std::int64_t StepsPerEpoch(const AdamSchedule& schedule, std::int64_t rows) {
  if (schedule.minibatch_size <= 0) return 1;
  return (rows + schedule.minibatch_size - 1) / schedule.minibatch_size;
}

void CheckSchedule(const char* field, const AdamSchedule& schedule) {
  auto fail = [&](const char* name, double value, const char* expected) {
    throw InputError(fmt::format("{}.{}", field, name), fmt::format("{}", value), expected);
  };
  if (!(schedule.learning_rate > 0.0) || !std::isfinite(schedule.learning_rate)) {
    fail("learning_rate", schedule.learning_rate, "a positive finite value");
  }
  if (schedule.epochs < 0) fail("epochs", schedule.epochs, "a value >= 0");
  if (schedule.minibatch_size < 0) {
    fail("minibatch_size", static_cast<double>(schedule.minibatch_size), "0 (full batch) or more");
  }
  if (!(schedule.gradient_norm_clip >= 0.0)) {
    fail("gradient_norm_clip", schedule.gradient_norm_clip, "a value >= 0 (0: none)");
  }
  if (!(schedule.beta1 >= 0.0 && schedule.beta1 < 1.0)) {
    fail("beta1", schedule.beta1, "a value in [0, 1)");
  }
  if (!(schedule.beta2 >= 0.0 && schedule.beta2 < 1.0)) {
    fail("beta2", schedule.beta2, "a value in [0, 1)");
  }
  if (!(schedule.epsilon > 0.0)) fail("epsilon", schedule.epsilon, "a positive value");
}

Rng::State ToRngState(const std::vector<std::uint64_t>& words) {
  Rng::State state{};
  std::copy(words.begin(), words.end(), state.begin());
  return state;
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

void WriteAdamState(BinaryWriter* writer, const solvers::AdamState& state) {
  writer->Tag("adam_state");
  writer->Vector(std::vector<double>(state.first_moment.data(),
                                     state.first_moment.data() + state.first_moment.size()));
  writer->Vector(std::vector<double>(state.second_moment.data(),
                                     state.second_moment.data() + state.second_moment.size()));
  writer->Pod<std::int64_t>(state.step);
  writer->Vector(state.rng_state);
  writer->Vector(state.epoch_order);
  writer->Pod<std::int64_t>(state.epoch_position);
}

void ReadAdamState(BinaryReader* reader, solvers::AdamState* state) {
  reader->ExpectTag("adam_state");
  const auto first = reader->Vector<double>("first_moment");
  const auto second = reader->Vector<double>("second_moment");
  if (first.size() != second.size()) reader->Corrupt("second_moment", "a different size");
  state->first_moment = Eigen::Map<const Eigen::VectorXd>(first.data(), first.size());
  state->second_moment = Eigen::Map<const Eigen::VectorXd>(second.data(), second.size());
  state->step = reader->Pod<std::int64_t>("step");
  state->rng_state = reader->Vector<std::uint64_t>("rng_state", 4);
  if (!state->rng_state.empty() && state->rng_state.size() != 4) {
    reader->Corrupt("rng_state", std::to_string(state->rng_state.size()) + " words");
  }
  state->epoch_order = reader->Vector<std::int64_t>("epoch_order");
  state->epoch_position = reader->Pod<std::int64_t>("epoch_position");
}

// A problem that remembers, among the points it evaluated, the one with the lowest objective whose
// mean KL stays within `bound` (the penalised form's KL guard).
class KlGuardedProblem : public solvers::Problem {
 public:
  KlGuardedProblem(const ClippedSurrogateProblem& inner, double bound)
      : inner_(inner), bound_(bound) {}
  std::string Name() const override { return inner_.Name() + " (KL guard)"; }
  int NumParameters() const override { return inner_.NumParameters(); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    const bool ok = inner_.Evaluate(x, objective, gradient);
    const ActorStatistics& s = inner_.last();
    last_kl_ = s.kl;
    if (ok && std::isfinite(*objective) && s.kl <= bound_ && *objective < best_objective_) {
      best_objective_ = *objective;
      best_x_.assign(x, x + NumParameters());
    }
    return ok;
  }
  double last_kl() const { return last_kl_; }
  double best_objective() const { return best_objective_; }
  const std::vector<double>& best_x() const { return best_x_; }

 private:
  const ClippedSurrogateProblem& inner_;
  double bound_;
  mutable double last_kl_ = 0.0;
  mutable double best_objective_ = std::numeric_limits<double>::infinity();
  mutable std::vector<double> best_x_;
};

// The largest alpha in [0, 1] (by bisection, `steps` halvings) with kl(theta_old + alpha (x -
// theta_old)) <= bound; the point is left in *point. kl(0) = 0 is assumed.
template <typename Measure>
double PullBack(const std::vector<double>& old_x, const Eigen::VectorXd& x, double bound, int steps,
                const Measure& measure_kl, Eigen::VectorXd* point) {
  const Eigen::Map<const Eigen::VectorXd> start(old_x.data(),
                                                static_cast<Eigen::Index>(old_x.size()));
  double low = 0.0, high = 1.0;
  Eigen::VectorXd probe(x.size());
  for (int k = 0; k < steps; ++k) {
    const double mid = 0.5 * (low + high);
    probe = start + mid * (x - start);
    if (measure_kl(probe) <= bound) {
      low = mid;
    } else {
      high = mid;
    }
  }
  *point = start + low * (x - start);
  return low;
}

}  // namespace

std::string UpdateFormName(UpdateForm form) {
  switch (form) {
    case UpdateForm::kAdam:
      return "adam";
    case UpdateForm::kPenalized:
      return "penalized";
    case UpdateForm::kTrustRegion:
      return "trust-region";
  }
  return "unknown";
}

UpdateForm FormForSolver(const std::string& solver, const std::string& field) {
  if (solver == "adam") return UpdateForm::kAdam;
  if (solver == "ceres-lbfgs" || solver == "nlopt-lbfgs") return UpdateForm::kPenalized;
  if (solver == "ipopt" || solver == "nlopt-mma" || solver == "nlopt-slsqp") {
    return UpdateForm::kTrustRegion;
  }
  const std::string nearest = NearestName(solver, KnownSolvers());
  throw InputError(field, solver,
                   "one of " + JoinNames(KnownSolvers()) +
                       (nearest.empty() ? "" : " (did you mean '" + nearest + "'?)"));
}

std::string AdamDriverName(AdamDriver driver) {
  return driver == AdamDriver::kDirect ? "direct" : "solver";
}

AdamDriver ParseAdamDriver(const std::string& name, const std::string& field) {
  if (name == "direct") return AdamDriver::kDirect;
  if (name == "solver") return AdamDriver::kSolver;
  throw InputError(field, name, "direct or solver");
}

solvers::Options DefaultUpdateSolverOptions() {
  solvers::Options options;
  options.max_iterations = 50;
  options.max_evaluations = 500;
  options.function_tolerance = 1e-8;
  options.gradient_tolerance = 1e-8;
  options.parameter_tolerance = 1e-8;
  options.constraint_tolerance = 1e-7;
  return options;
}

UpdateOptions ReferenceUpdateOptions() {
  UpdateOptions options;
  options.solver = "adam";
  options.clip_ratio = 0.2;
  options.entropy_coefficient = 1e-4;
  options.entropy = EntropyKind::kSampleEstimate;
  options.actor = AdamSchedule{1e-4, 160, 0, 1.0};
  options.target_kl = 0.05;
  options.critic = AdamSchedule{1e-4, 160, 0, 1.0};
  return options;
}

UpdateOptions OmniSafeUpdateOptions() {
  UpdateOptions options;
  options.solver = "adam";
  options.clip_ratio = 0.2;
  options.entropy_coefficient = 0.0;
  options.entropy = EntropyKind::kGaussian;
  options.actor = AdamSchedule{3e-4, 10, 64, 40.0};
  options.target_kl = 0.02;
  options.critic = AdamSchedule{3e-4, 10, 64, 40.0};
  return options;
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

// ---------------------------------------------------------------------------------------------

struct PpoLagrangianUpdater::Scratch {
  explicit Scratch(int threads) : workspace(MlpWorkspace::Options{threads, MlpKernel::kAuto}) {}
  PolicyWorkspace workspace;
  std::vector<float> cost_values;
};

PpoLagrangianUpdater::PpoLagrangianUpdater(const UpdateOptions& options, std::uint64_t seed)
    : options_(options), form_(FormForSolver(options.solver)), seed_(seed) {
  CheckSchedule("update.actor", options_.actor);
  CheckSchedule("update.critic", options_.critic);
  if (!(options_.clip_ratio > 0.0)) {
    throw InputError("update.clip_ratio", fmt::format("{}", options_.clip_ratio),
                     "a positive value");
  }
  if (!(options_.entropy_coefficient >= 0.0)) {
    throw InputError("update.entropy_coefficient", fmt::format("{}", options_.entropy_coefficient),
                     "a value >= 0");
  }
  if (!(options_.target_kl >= 0.0)) {
    throw InputError("update.target_kl", fmt::format("{}", options_.target_kl),
                     "a value >= 0 (0: no early stop)");
  }
  if (!(options_.kl_guard > 0.0)) {
    throw InputError("update.kl_guard", fmt::format("{}", options_.kl_guard), "a positive value");
  }
  if (!(options_.max_kl > 0.0)) {
    throw InputError("update.max_kl", fmt::format("{}", options_.max_kl), "a positive value");
  }
  if (!(options_.cost_surrogate_scale >= 0.0)) {
    throw InputError("update.cost_surrogate_scale",
                     fmt::format("{}", options_.cost_surrogate_scale),
                     "a value >= 0 (0: the mean episode length)");
  }
  if (!(options_.parameter_box >= 0.0)) {
    throw InputError("update.parameter_box", fmt::format("{}", options_.parameter_box),
                     "a value >= 0 (0: no bounds)");
  }
  if (options_.threads < 0) {
    throw InputError("update.threads", std::to_string(options_.threads), "0 (all cores) or more");
  }
  if (options_.critic_solver != "adam") {
    const auto minimizer = solvers::CreateMinimizer(options_.critic_solver);  // throws if unknown
    if (!minimizer->available()) {
      throw InputError("update.critic_solver", options_.critic_solver,
                       "an available backend: " + minimizer->unavailable_reason());
    }
  }
  if (form_ != UpdateForm::kAdam) {
    const auto minimizer = solvers::CreateMinimizer(options_.solver);
    if (!minimizer->available()) {
      throw InputError("update.solver", options_.solver,
                       "an available backend: " + minimizer->unavailable_reason());
    }
  }
  scratch_ = std::make_unique<Scratch>(options_.threads);
}

PpoLagrangianUpdater::~PpoLagrangianUpdater() = default;
PpoLagrangianUpdater::PpoLagrangianUpdater(PpoLagrangianUpdater&&) noexcept = default;
PpoLagrangianUpdater& PpoLagrangianUpdater::operator=(PpoLagrangianUpdater&&) noexcept = default;

std::span<const float> PpoLagrangianUpdater::last_cost_values() const {
  return scratch_->cost_values;
}

namespace {

struct CriticFit {
  double before = std::numeric_limits<double>::quiet_NaN();
  double after = std::numeric_limits<double>::quiet_NaN();
  int steps = 0;
  solvers::Summary summary;
};

CriticFit FitCritic(const UpdateOptions& options, ValueFunction* critic, const UpdateBatch& batch,
                    const float* targets, std::uint64_t seed, solvers::AdamState* state,
                    MlpWorkspace* workspace, const std::string& name,
                    std::vector<float>* values_after) {
  CriticFit fit;
  const Stopwatch stopwatch;
  ValueLossProblem problem(critic, batch.observations, targets, batch.rows, workspace, name);
  Eigen::VectorXd x(static_cast<Eigen::Index>(critic->num_parameters()));
  critic->network().GetParameters(std::span<double>(x.data(), x.size()));
  if (options.critic_solver == "adam") {
    const int steps = static_cast<int>(StepsOf(options.critic, batch.rows));
    if (options.driver == AdamDriver::kSolver) {
      const solvers::Options solver_options = SolverOptionsFor(options.critic, steps, seed, state);
      solvers::CreateMinimizer("adam")->Minimize(solver_options, problem, &x, &fit.summary);
      fit.before = fit.summary.initial_objective;
      fit.steps = fit.summary.iterations;
    } else {
      const bool full_batch = options.critic.minibatch_size <= 0;
      if (!full_batch || steps == 0) fit.before = problem.CurrentLoss();
      const DirectAdamResult result =
          RunDirectAdam(problem, options.critic, steps, seed, state, &x, nullptr);
      if (full_batch && steps > 0) fit.before = result.first_objective;
      fit.steps = result.steps;
      fit.summary = DirectSummary(result, fit.before, std::nan(""), 0.0, "");
    }
  } else {
    solvers::Options solver_options = options.solver_options;
    solver_options.max_iterations = options.critic_max_iterations;
    solver_options.callback = nullptr;
    solvers::CreateMinimizer(options.critic_solver)
        ->Minimize(solver_options, problem, &x, &fit.summary);
    fit.before = fit.summary.initial_objective;
    fit.steps = fit.summary.iterations;
  }
  critic->mutable_network().SetParameters(std::span<const double>(x.data(), x.size()));
  fit.after = problem.CurrentLoss();
  fit.summary.final_objective = fit.after;
  if (fit.summary.backend == "adam (direct)") fit.summary.wall_seconds = stopwatch.ElapsedSeconds();
  if (values_after != nullptr) {
    const std::span<const float> values = problem.last_values();
    values_after->assign(values.begin(), values.end());
  }
  return fit;
}

}  // namespace

UpdateReport PpoLagrangianUpdater::Update(const UpdateBatch& input, const UpdateContext& context,
                                          GaussianPolicy* policy, ValueFunction* critic,
                                          ValueFunction* cost_critic) {
  RLSF_CHECK(policy != nullptr && critic != nullptr);
  UpdateBatch batch = input;
  const bool use_cost = cost_critic != nullptr && batch.cost_advantages != nullptr;
  if (!use_cost) batch.cost_advantages = nullptr;
  if (batch.rows < 1) throw InputError("rollout", "no rows", "at least one step to learn from");
  if (!(context.lambda >= 0.0) || !std::isfinite(context.lambda)) {
    throw InputError("lambda", fmt::format("{}", context.lambda), "a finite value >= 0");
  }
  UpdateReport report;
  report.form = form_;
  report.solver = options_.solver;
  report.lambda = use_cost ? context.lambda : 0.0;
  PolicyWorkspace& workspace = scratch_->workspace;

  // Critics first (the reference's order); they do not depend on the actor's update.
  const Stopwatch critic_watch;
  const CriticFit value_fit =
      FitCritic(options_, critic, batch, batch.reward_returns, DeriveSeed(seed_, "critic"),
                &critic_state_, &workspace.mlp, "value loss", nullptr);
  report.value_loss_before = value_fit.before;
  report.value_loss_after = value_fit.after;
  report.critic_steps = value_fit.steps;
  report.critic_summary = value_fit.summary;
  scratch_->cost_values.clear();
  if (cost_critic != nullptr) {
    const CriticFit cost_fit = FitCritic(options_, cost_critic, batch, batch.cost_returns,
                                         DeriveSeed(seed_, "cost_critic"), &cost_critic_state_,
                                         &workspace.mlp, "cost value loss", &scratch_->cost_values);
    report.cost_value_loss_before = cost_fit.before;
    report.cost_value_loss_after = cost_fit.after;
    report.cost_critic_steps = cost_fit.steps;
    report.cost_critic_summary = cost_fit.summary;
  }
  report.critic_seconds = critic_watch.ElapsedSeconds();

  const Stopwatch actor_watch;
  const std::size_t n = policy->num_parameters();
  Eigen::VectorXd x(static_cast<Eigen::Index>(n));
  policy->GetParameters(std::span<double>(x.data(), x.size()));

  if (form_ == UpdateForm::kAdam || form_ == UpdateForm::kPenalized) {
    SurrogateOptions surrogate;
    surrogate.clip_ratio = options_.clip_ratio;
    surrogate.entropy_coefficient = options_.entropy_coefficient;
    surrogate.entropy = options_.entropy;
    surrogate.lambda = report.lambda;
    const ClippedSurrogateProblem problem(policy, batch, surrogate, &workspace);
    report.before = problem.Measure(x.data());
    report.actor_loss_before = report.before.objective;

    if (form_ == UpdateForm::kAdam) {
      const AdamSchedule& schedule = options_.actor;
      const int steps = static_cast<int>(StepsOf(schedule, batch.rows));
      const std::int64_t per_epoch = StepsPerEpoch(schedule, batch.rows);
      const bool full_batch = schedule.minibatch_size <= 0;
      double epoch_kl_sum = 0.0;
      // Called after step `step`: the statistics of the evaluation that made it are those at the
      // point before the step (the reference checks that KL before its next step).
      auto keep_going = [&](int step) {
        if (options_.target_kl <= 0.0) return true;
        if (full_batch) {
          const double kl = problem.last().approx_kl;
          if (kl > options_.target_kl) {
            report.stop_reason = fmt::format("approx-KL {:.4g} > {:.4g} after step {}", kl,
                                             options_.target_kl, step);
            return false;
          }
          return true;
        }
        epoch_kl_sum += problem.last().approx_kl;
        if (step % per_epoch != 0) return true;
        const double kl = epoch_kl_sum / static_cast<double>(per_epoch);
        epoch_kl_sum = 0.0;
        if (kl > options_.target_kl) {
          report.stop_reason = fmt::format("epoch mean approx-KL {:.4g} > {:.4g} after epoch {}",
                                           kl, options_.target_kl, step / per_epoch);
          return false;
        }
        return true;
      };
      const std::uint64_t seed = DeriveSeed(seed_, "actor");
      if (options_.driver == AdamDriver::kSolver) {
        solvers::Options solver_options = SolverOptionsFor(schedule, steps, seed, &actor_state_);
        solver_options.callback = [&](const solvers::IterationInfo& info) {
          return keep_going(info.iteration) ? solvers::CallbackResult::kContinue
                                            : solvers::CallbackResult::kStop;
        };
        solvers::CreateMinimizer("adam")->Minimize(solver_options, problem, &x,
                                                   &report.actor_summary);
        report.actor_steps = report.actor_summary.iterations;
        report.early_stopped =
            report.actor_summary.termination == solvers::TerminationType::kUserStop;
      } else {
        const DirectAdamResult result =
            RunDirectAdam(problem, schedule, steps, seed, &actor_state_, &x, keep_going);
        report.actor_steps = result.steps;
        report.early_stopped = result.stopped;
        report.actor_summary =
            DirectSummary(result, report.actor_loss_before, std::nan(""), 0.0, report.stop_reason);
      }
    } else {
      const KlGuardedProblem guarded(problem, options_.kl_guard);
      solvers::Options solver_options = options_.solver_options;
      solver_options.callback = [&](const solvers::IterationInfo&) {
        if (guarded.last_kl() > options_.kl_guard) {
          report.stop_reason =
              fmt::format("mean KL {:.4g} > kl_guard {:.4g}", guarded.last_kl(), options_.kl_guard);
          return solvers::CallbackResult::kStop;
        }
        return solvers::CallbackResult::kContinue;
      };
      solvers::CreateMinimizer(options_.solver)
          ->Minimize(solver_options, guarded, &x, &report.actor_summary);
      report.actor_steps = report.actor_summary.iterations;
      report.early_stopped = !report.stop_reason.empty();
      // The guard: the result must stay within kl_guard.
      const ActorStatistics at_x = problem.Measure(x.data());
      if (!(at_x.kl <= options_.kl_guard) || !std::isfinite(at_x.objective)) {
        Eigen::VectorXd pulled;
        PullBack(
            problem.old_parameters(), x, options_.kl_guard, 20,
            [&](const Eigen::VectorXd& p) { return problem.Measure(p.data()).kl; }, &pulled);
        const double pulled_objective = problem.Measure(pulled.data()).objective;
        if (!guarded.best_x().empty() && guarded.best_objective() < pulled_objective) {
          x = Eigen::Map<const Eigen::VectorXd>(guarded.best_x().data(), x.size());
        } else {
          x = pulled;
        }
        report.kl_backtracked = true;
      } else if (!guarded.best_x().empty() && guarded.best_objective() < at_x.objective) {
        x = Eigen::Map<const Eigen::VectorXd>(guarded.best_x().data(), x.size());
      }
    }
    policy->SetParameters(std::span<const double>(x.data(), x.size()));
    report.after = problem.Measure(x.data());
    report.actor_loss_after = report.after.objective;
    report.actor_summary.final_objective = report.actor_loss_after;
  } else {
    // The trust-region NLP.
    if (options_.solver == "nlopt-slsqp" &&
        static_cast<std::int64_t>(n) > options_.max_slsqp_parameters) {
      throw InputError("update.solver", "nlopt-slsqp",
                       fmt::format("ipopt or nlopt-mma for a policy of {} parameters (SLSQP's "
                                   "dense quasi-Newton matrix is for at most {})",
                                   n, options_.max_slsqp_parameters));
    }
    if (use_cost && !std::isfinite(context.episode_cost)) {
      // No episode finished in this rollout: no J_c(theta_old), so no cost constraint this time.
      batch.cost_advantages = nullptr;
      report.stop_reason = "no finished episode in the rollout: cost constraint left out";
    }
    const bool constrained = batch.cost_advantages != nullptr;
    TrustRegionOptions trust;
    trust.max_kl = options_.max_kl;
    trust.entropy_coefficient = options_.entropy_coefficient;
    trust.entropy = options_.entropy;
    trust.episode_cost = context.episode_cost;
    trust.cost_limit = context.cost_limit;
    trust.parameter_box = options_.parameter_box;
    if (trust.parameter_box == 0.0 && options_.solver != "nlopt-slsqp") trust.parameter_box = 1.0;
    double scale = options_.cost_surrogate_scale;
    if (scale == 0.0) scale = constrained ? context.mean_episode_length : 1.0;
    if (constrained && (!std::isfinite(scale) || !(scale > 0.0))) {
      throw InputError("mean episode length", fmt::format("{}", scale),
                       "a positive value (the cost surrogate's scale S; or set "
                       "update.cost_surrogate_scale)");
    }
    trust.cost_surrogate_scale = scale;
    report.cost_surrogate_scale = constrained ? scale : std::nan("");
    const auto minimizer = solvers::CreateMinimizer(options_.solver);
    solvers::Options solver_options = options_.solver_options;
    solver_options.callback = nullptr;

    const TrustRegionProblem problem(policy, batch, trust, &workspace);
    const std::vector<double> old_parameters = problem.old_parameters();
    report.before = problem.Measure(x.data());
    report.actor_loss_before = report.before.objective;
    // Never leave the trust region: a point beyond delta_KL (solver tolerances, or a budget that
    // ran out) is pulled back along the segment from theta_old.
    auto pull_back = [&](const TrustRegionProblem& measure) {
      const ActorStatistics at_x = measure.Measure(x.data());
      if (at_x.kl <= options_.max_kl && std::isfinite(at_x.objective)) return;
      Eigen::VectorXd pulled;
      PullBack(
          old_parameters, x, options_.max_kl, 30,
          [&](const Eigen::VectorXd& p) { return measure.Measure(p.data()).kl; }, &pulled);
      x = pulled;
      report.kl_backtracked = true;
    };
    // The solver's multipliers, or (when it gave none: no convergence, or infeasible by its own
    // tolerance before the pull-back) a least-squares KKT estimate at the final point.
    auto multipliers = [&](const TrustRegionProblem& measure, const solvers::Summary& summary) {
      Eigen::VectorXd values = summary.inequality_multipliers;
      report.multiplier_source = summary.multiplier_source;
      if (summary.multiplier_source == solvers::MultiplierSource::kNone ||
          values.size() != measure.NumInequalityConstraints()) {
        const solvers::PointAnalysis point = solvers::AnalyzePoint(measure, x);
        if (!point.evaluated) return values;
        values = solvers::EstimateMultipliers(point, x, kMultiplierActiveTolerance)
                     .inequality_multipliers;
        report.multiplier_source = solvers::MultiplierSource::kKktEstimate;
      }
      return values;
    };
    minimizer->Minimize(solver_options, problem, &x, &report.actor_summary);
    report.actor_steps = report.actor_summary.iterations;
    pull_back(problem);
    bool cost_infeasible = false;
    if (constrained) {
      const ActorStatistics at_x = problem.Measure(x.data());
      const double g1 = trust.episode_cost + scale * at_x.cost_surrogate - trust.cost_limit;
      cost_infeasible = g1 > std::max(solver_options.constraint_tolerance, 1e-6);
    }
    if (cost_infeasible && options_.recovery) {
      // CPO's recovery: the largest decrease of the cost surrogate within the KL ball.
      report.recovery = true;
      TrustRegionOptions recovery = trust;
      recovery.recovery = true;
      policy->SetParameters(old_parameters);
      const TrustRegionProblem recovery_problem(policy, batch, recovery, &workspace);
      x = Eigen::Map<const Eigen::VectorXd>(old_parameters.data(), x.size());
      minimizer->Minimize(solver_options, recovery_problem, &x, &report.recovery_summary);
      report.actor_steps += report.recovery_summary.iterations;
      pull_back(problem);
      const Eigen::VectorXd mu = multipliers(recovery_problem, report.recovery_summary);
      if (mu.size() >= 1) report.solver_kl_multiplier = mu[0];
    } else {
      const Eigen::VectorXd mu = multipliers(problem, report.actor_summary);
      if (mu.size() >= 1) report.solver_kl_multiplier = mu[0];
      if (constrained && mu.size() >= 2) {
        report.solver_cost_multiplier = mu[1];
        report.solver_lambda_equivalent = report.solver_cost_multiplier * scale;
      }
    }
    policy->SetParameters(std::span<const double>(x.data(), x.size()));
    report.after = problem.Measure(x.data());
    report.actor_loss_after = report.after.objective;
  }
  report.actor_seconds = actor_watch.ElapsedSeconds();
  if (report.actor_summary.backend == "adam (direct)") {
    report.actor_summary.wall_seconds = report.actor_seconds;
  }
  return report;
}

void PpoLagrangianUpdater::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("rlsf.ppo_lagrangian_updater.v1");
  writer.String(options_.solver);
  WriteAdamState(&writer, actor_state_);
  WriteAdamState(&writer, critic_state_);
  WriteAdamState(&writer, cost_critic_state_);
}

void PpoLagrangianUpdater::Read(std::istream& in) {
  BinaryReader reader(in, "policy updater");
  reader.ExpectTag("rlsf.ppo_lagrangian_updater.v1");
  const std::string solver = reader.String("solver");
  if (solver != options_.solver) {
    throw InputError("policy updater", "solver " + solver, "the configured " + options_.solver);
  }
  ReadAdamState(&reader, &actor_state_);
  ReadAdamState(&reader, &critic_state_);
  ReadAdamState(&reader, &cost_critic_state_);
}

}  // namespace rlsf::policy
