#include "policy/ppo_update.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <future>
#include <istream>
#include <numeric>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"
#include "core/serialize.h"
#include "core/timer.h"
#include "policy/update_forms.h"

namespace rlsf::policy {
namespace {

const std::vector<std::string>& KnownSolvers() {
  static const std::vector<std::string> names = {"adam",  "ceres-lbfgs", "nlopt-lbfgs",
                                                 "ipopt", "nlopt-mma",   "nlopt-slsqp"};
  return names;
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

// ---------------------------------------------------------------------------------------------

struct PpoLagrangianUpdater::Scratch {
  explicit Scratch(int threads) : workspace(MlpWorkspace::Options{threads, MlpKernel::kAuto}) {}
  PolicyWorkspace workspace;
  std::vector<float> cost_values;
  // The two critics' own workspaces on half the threads each, for fitting them at the same time;
  // made on the first update that does.
  std::unique_ptr<MlpWorkspace> value_half, cost_half;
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

  // Critics first (the reference's order); they do not depend on the actor's update, nor on each
  // other. With 2 threads or more and Adam, the two critics are fitted at the same time, each on
  // half the threads: two independent problems of the same size scale better than each small
  // minibatch split in two (point_circle's 500 rows). A fit's arithmetic does not depend on its
  // thread count (fixed blocks), so the result is the same to the bit. Adam only: another
  // backend may keep state that two fits at once would share. The price: each critic's own
  // activations (value_half, cost_half) beside the actor's workspace.
  const Stopwatch critic_watch;
  const int threads = workspace.mlp.num_threads();
  const bool concurrent =
      cost_critic != nullptr && threads >= 2 && options_.critic_solver == "adam";
  if (concurrent && scratch_->value_half == nullptr) {
    scratch_->value_half =
        std::make_unique<MlpWorkspace>(MlpWorkspace::Options{threads / 2, MlpKernel::kAuto});
    scratch_->cost_half = std::make_unique<MlpWorkspace>(
        MlpWorkspace::Options{threads - threads / 2, MlpKernel::kAuto});
  }
  scratch_->cost_values.clear();
  auto fit_cost = [&](MlpWorkspace* mlp) {
    return FitCritic(options_, cost_critic, batch, batch.cost_returns,
                     DeriveSeed(seed_, "cost_critic"), &cost_critic_state_, mlp, "cost value loss",
                     &scratch_->cost_values);
  };
  // The future's destructor waits for the fit, so nothing outlives this scope, also on a throw.
  std::future<CriticFit> cost_future;
  if (concurrent) {
    cost_future = std::async(std::launch::async, fit_cost, scratch_->cost_half.get());
  }
  const CriticFit value_fit = FitCritic(
      options_, critic, batch, batch.reward_returns, DeriveSeed(seed_, "critic"), &critic_state_,
      concurrent ? scratch_->value_half.get() : &workspace.mlp, "value loss", nullptr);
  report.value_loss_before = value_fit.before;
  report.value_loss_after = value_fit.after;
  report.critic_steps = value_fit.steps;
  report.critic_summary = value_fit.summary;
  if (cost_critic != nullptr) {
    const CriticFit cost_fit = concurrent ? cost_future.get() : fit_cost(&workspace.mlp);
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
      AdamActorUpdate(options_, problem, batch.rows, DeriveSeed(seed_, "actor"), &actor_state_, &x,
                      &report);
    } else {
      PenalizedActorUpdate(options_, problem, &x, &report);
    }
    policy->SetParameters(std::span<const double>(x.data(), x.size()));
    report.after = problem.Measure(x.data());
    report.actor_loss_after = report.after.objective;
    report.actor_summary.final_objective = report.actor_loss_after;
  } else {
    TrustRegionActorUpdate(options_, context, batch, policy, &workspace, &x, &report);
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
