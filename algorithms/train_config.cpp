#include "algorithms/train_config.h"

#include <charconv>

#include "algorithms/trainers.h"

#include <cmath>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/thread_pool.h"

namespace rlsf::algorithms {
namespace {

using config::Fields;

template <typename E>
std::vector<std::pair<std::string, E>> Named(std::initializer_list<E> values,
                                             std::string (*name)(E)) {
  std::vector<std::pair<std::string, E>> named;
  for (E value : values) named.emplace_back(name(value), value);
  return named;
}

std::string WeightInitName(WeightInit init) {
  switch (init) {
    case WeightInit::kXavierUniform:
      return "xavier-uniform";
    case WeightInit::kHeUniform:
      return "he-uniform";
    case WeightInit::kOrthogonal:
      return "orthogonal";
  }
  return "?";
}

void DeclareInit(Fields& f, MlpInitOptions& init) {
  f.AddEnum("weight_init", &init.weight_init,
            Named({WeightInit::kXavierUniform, WeightInit::kHeUniform, WeightInit::kOrthogonal},
                  WeightInitName),
            "weight initialisation");
  f.Add("bias", &init.bias, "every bias starts at this constant");
  f.Add("hidden_gain", &init.hidden_gain, "weight scale of the hidden layers").Above(0.0);
  f.Add("output_gain", &init.output_gain, "weight scale of the output layer").Above(0.0);
}

const std::vector<std::pair<std::string, Activation>>& Activations() {
  static const auto* activations = new std::vector<std::pair<std::string, Activation>>(
      Named({Activation::kRelu, Activation::kTanh, Activation::kIdentity}, ActivationName));
  return *activations;
}

void DeclarePolicy(Fields& f, policy::GaussianPolicyOptions& p) {
  f.Add("hidden_sizes", &p.hidden_sizes, "widths of the mean network's hidden layers")
      .ItemMin(1)
      .ItemMax(65536);
  f.AddEnum("activation", &p.activation, Activations(), "hidden activation");
  f.AddEnum(
      "squash", &p.squash,
      Named({policy::ActionSquash::kTanh, policy::ActionSquash::kClip}, policy::ActionSquashName),
      "how a Gaussian sample maps into the action box");
  f.Add("initial_std", &p.initial_std,
        "sigma at the start, in normalised action units (the box mapped to [-1, 1])")
      .Above(0.0);
  f.Section("init", &p.init, DeclareInit, "the mean network's initialisation");
}

void DeclareCritic(Fields& f, policy::ValueFunctionOptions& c) {
  f.Add("hidden_sizes", &c.hidden_sizes, "widths of the hidden layers (both critics)")
      .ItemMin(1)
      .ItemMax(65536);
  f.AddEnum("activation", &c.activation, Activations(), "hidden activation");
  f.Section("init", &c.init, DeclareInit, "initialisation");
}

void DeclareNormalizer(Fields& f, policy::NormalizerOptions& n) {
  f.Add("enabled", &n.enabled, "running mean/variance normalisation of observations");
  f.Add("clip", &n.clip, "|normalised observation| <= clip; 0: no clipping").Min(0.0);
  f.Add("epsilon", &n.epsilon, "added to the variance").Above(0.0);
}

void DeclareAdvantages(Fields& f, policy::AdvantageOptions& a) {
  const auto normalizations =
      Named({policy::AdvantageNormalization::kNone, policy::AdvantageNormalization::kCenter,
             policy::AdvantageNormalization::kStandardize},
            policy::AdvantageNormalizationName);
  f.Add("gamma", &a.gamma, "discount of rewards").Range(0.0, 1.0);
  f.Add("lambda", &a.lambda, "GAE lambda of rewards").Range(0.0, 1.0);
  f.Add("cost_gamma", &a.cost_gamma, "discount of costs").Range(0.0, 1.0);
  f.Add("cost_lambda", &a.cost_lambda, "GAE lambda of costs").Range(0.0, 1.0);
  f.AddEnum("reward_normalization", &a.reward_normalization, normalizations,
            "of the reward advantages");
  f.AddEnum("cost_normalization", &a.cost_normalization, normalizations, "of the cost advantages");
  f.Add("reward_clip", &a.reward_clip, "> 0: rewards clipped to +-reward_clip before GAE").Min(0.0);
}

void DeclareSchedule(Fields& f, policy::AdamSchedule& s) {
  f.Add("learning_rate", &s.learning_rate, "Adam step size").Above(0.0);
  f.Add("epochs", &s.epochs, "full batch: Adam steps; minibatch: passes over the rollout")
      .Range(1, 1000000);
  f.Add("minibatch_size", &s.minibatch_size, "rows a step; 0: full batch").Min(0);
  f.Add("gradient_norm_clip", &s.gradient_norm_clip, "of the whole gradient; 0: none").Min(0.0);
  f.Add("beta1", &s.beta1, "Adam").Range(0.0, 1.0);
  f.Add("beta2", &s.beta2, "Adam").Range(0.0, 1.0);
  f.Add("epsilon", &s.epsilon, "Adam").Above(0.0);
}

void DeclareSolverOptions(Fields& f, solvers::Options& o) {
  f.Add("max_iterations", &o.max_iterations, "iterations of a full-batch solve").Min(1);
  f.Add("max_evaluations", &o.max_evaluations, "objective evaluations of a solve").Min(1);
  f.Add("function_tolerance", &o.function_tolerance, "relative change of the objective").Min(0.0);
  f.Add("gradient_tolerance", &o.gradient_tolerance, "gradient norm").Min(0.0);
  f.Add("parameter_tolerance", &o.parameter_tolerance, "relative change of x").Min(0.0);
  f.Add("constraint_tolerance", &o.constraint_tolerance, "max violation accepted as feasible")
      .Above(0.0);
  f.Add("lbfgs_memory", &o.lbfgs.memory, "stored L-BFGS correction pairs").Range(1, 1000);
}

void DeclareUpdate(Fields& f, policy::UpdateOptions& u) {
  f.Add("solver", &u.solver,
        "the actor's solver, which selects the form: adam (minibatch or full-batch Adam), "
        "ceres-lbfgs / nlopt-lbfgs (full-batch L-BFGS with a KL guard), ipopt / nlopt-mma / "
        "nlopt-slsqp (the trust-region NLP)")
      .Choices({"adam", "ceres-lbfgs", "nlopt-lbfgs", "ipopt", "nlopt-mma", "nlopt-slsqp"});
  f.AddEnum(
      "driver", &u.driver,
      Named({policy::AdamDriver::kDirect, policy::AdamDriver::kSolver}, policy::AdamDriverName),
      "Adam loops: direct (same arithmetic, fewer evaluations) or the solvers' backend");
  f.Add("clip_ratio", &u.clip_ratio, "PPO's epsilon").Range(0.0, 1.0);
  f.Add("entropy_coefficient", &u.entropy_coefficient, "weight of the entropy bonus").Min(0.0);
  f.AddEnum("entropy", &u.entropy,
            Named({policy::EntropyKind::kGaussian, policy::EntropyKind::kSampleEstimate},
                  policy::EntropyKindName),
            "entropy definition");
  f.Section("actor", &u.actor, DeclareSchedule, "form adam: the actor's Adam schedule");
  f.Add("target_kl", &u.target_kl, "form adam: early stop on the approx-KL; 0: never").Min(0.0);
  f.Section("critic", &u.critic, DeclareSchedule, "both critics' Adam schedule");
  f.Add("critic_solver", &u.critic_solver, "the critics' solver")
      .Choices({"adam", "ceres-lbfgs", "nlopt-lbfgs"});
  f.Add("critic_max_iterations", &u.critic_max_iterations, "for a non-Adam critic_solver").Min(1);
  f.Section("solver_options", &u.solver_options, DeclareSolverOptions,
            "forms penalized and trust-region: budget and tolerances");
  f.Add("kl_guard", &u.kl_guard, "form penalized: the largest mean KL accepted").Above(0.0);
  f.Add("max_kl", &u.max_kl, "form trust-region: delta_KL").Above(0.0);
  f.Add("cost_surrogate_scale", &u.cost_surrogate_scale,
        "form trust-region: S of the cost surrogate; 0: the rollout's mean episode length")
      .Min(0.0);
  f.Add("recovery", &u.recovery, "form trust-region: recovery solve when infeasible");
  f.Add("parameter_box", &u.parameter_box, "form trust-region: bounds theta_old +- box; 0: none")
      .Min(0.0);
  f.Add("max_slsqp_parameters", &u.max_slsqp_parameters, "nlopt-slsqp: largest policy").Min(1);
}

void DeclareMultiplier(Fields& f, policy::MultiplierOptions& m) {
  f.AddEnum("rule", &m.rule,
            Named({policy::MultiplierRule::kGradientAscent, policy::MultiplierRule::kSoftplusAdam,
                   policy::MultiplierRule::kPid},
                  policy::MultiplierRuleName),
            "gradient-ascent (projected ascent on J - d), softplus-adam (the reference), pid");
  f.Add("cap", &m.cap, "lambda is kept in [0, cap]").Above(0.0);
  f.Add("gradient_ascent_learning_rate", &m.gradient_ascent_learning_rate, "rule gradient-ascent")
      .Above(0.0);
  f.Add("initial_lambda", &m.initial_lambda, "rules gradient-ascent").Min(0.0);
  f.Add("initial_rho", &m.initial_rho, "rule softplus-adam: lambda = softplus(rho)");
  f.Add("rho_learning_rate", &m.rho_learning_rate, "rule softplus-adam").Above(0.0);
  f.Add("rho_beta1", &m.rho_beta1, "rule softplus-adam").Range(0.0, 1.0);
  f.Add("rho_beta2", &m.rho_beta2, "rule softplus-adam").Range(0.0, 1.0);
  f.Add("rho_epsilon", &m.rho_epsilon, "rule softplus-adam").Above(0.0);
  f.Add("kp", &m.kp, "rule pid").Min(0.0);
  f.Add("ki", &m.ki, "rule pid").Min(0.0);
  f.Add("kd", &m.kd, "rule pid").Min(0.0);
  f.Add("d_delay", &m.d_delay, "rule pid: updates of cost history").Min(1);
  f.Add("p_ema_alpha", &m.p_ema_alpha, "rule pid").Range(0.0, 1.0);
  f.Add("d_ema_alpha", &m.d_ema_alpha, "rule pid").Range(0.0, 1.0);
  f.Add("initial_integral", &m.initial_integral, "rule pid").Min(0.0);
}

}  // namespace

void EnvOptions::DeclareFields(Fields& f) {
  f.Add("name", &name, "the task (rlsf envs list)").NonEmpty();
  f.Add("num_envs", &num_envs, "environments stepped together").Range(1, 4096);
  f.Add("steps_per_env", &steps_per_env, "rollout steps of each env per iteration")
      .Range(1, 100000000);
}

void ConstraintOptions::DeclareFields(Fields& f, bool with_offset) {
  f.Add("cost_limit", &cost_limit, "per episode (undiscounted true cost); -1: the task's default")
      .Min(-1.0);
  if (with_offset && offset_is_threshold_bonus) {
    f.Add("threshold_bonus", &learner_limit_offset,
          "delta: the learner constrains its inferred cost by cost_limit + delta, offsetting the "
          "learnt cost's over-estimation (RLSF_SPEC corollary 1)")
        .Min(0.0);
  } else if (with_offset) {
    f.Add("learner_limit_offset", &learner_limit_offset,
          "the learner's limit is cost_limit + this (< 0: a safety margin)");
  }
  if (with_offset && with_adaptive_bonus) {
    f.Section(
        "adaptive_bonus", &adaptive_bonus,
        [](Fields& a, cost_learning::OverestimationOptions& o) {
          a.Add("query_share", &o.query_share,
                "state-level queries per segment query, spent on states of segments labelled "
                "unsafe to estimate the learnt cost's over-estimation (0: off, the paper's fixed "
                "bonus alone)")
              .Range(0.0, 0.5);
          a.AddEnum(
              "form", &o.form,
              {{"additive", cost_learning::BonusForm::kAdditive},
               {"ratio", cost_learning::BonusForm::kRatio},
               {"rollout", cost_learning::BonusForm::kRollout}},
              "additive: the learner's limit is cost_limit + b_hat + threshold_bonus "
              "(b_hat the estimated bias per episode); ratio: rho_hat * cost_limit + "
              "threshold_bonus; rollout: cost_limit + b_hat + threshold_bonus, b_hat from states "
              "of the current rollout the learner's cost calls unsafe");
          a.Add("window_iterations", &o.window_iterations,
                "the estimate reads the last this many iterations that asked queries")
              .Min(1);
          a.Add("min_labels", &o.min_labels,
                "state labels in the window before the estimate departs from no correction")
              .Min(0);
        },
        "the adaptive threshold bonus (docs/overestimation.md)");
  }
  f.Check([this, key = f.Key("cost_limit")] {
    if (cost_limit < 0.0 && cost_limit != -1.0) {
      throw InputError(key, config::FormatDouble(cost_limit),
                       "a number >= 0, or -1 for the task's default");
    }
  });
}

void RunOptions::DeclareFields(Fields& f) {
  f.Add("iterations", &iterations, "iterations in the whole run (a resumed run may raise it)")
      .Min(1)
      .ResumeSafe();
  f.Add("checkpoint_every_iterations", &checkpoint_every_iterations,
        "0: a checkpoint only at the end and on interrupt")
      .Min(0)
      .ResumeSafe();
  f.Add("keep_checkpoints", &keep_checkpoints, "the newest checkpoints kept").Min(1).ResumeSafe();
  f.AddEnum("progress", &progress,
            {{"auto", ProgressMode::kAuto},
             {"bar", ProgressMode::kBar},
             {"lines", ProgressMode::kLines},
             {"off", ProgressMode::kOff}},
            "a bar on a terminal, plain lines otherwise (auto)")
      .ResumeSafe();
  f.Add("progress_line_seconds", &progress_line_seconds, "plain lines: least time between two")
      .Min(0.0)
      .ResumeSafe();
}

void DeclareAgentFields(Fields& f, policy::AgentOptions* agent, bool with_cost) {
  f.Section("policy", &agent->policy, DeclarePolicy, "the Gaussian policy");
  f.Section("critic", &agent->critic, DeclareCritic, "the reward and cost critics");
  f.Section("normalizer", &agent->normalizer, DeclareNormalizer, "observation normalisation");
  f.Section("advantages", &agent->advantages, DeclareAdvantages, "GAE");
  f.Section("update", &agent->update, DeclareUpdate, "the PPO(-Lagrangian) update");
  if (with_cost) {
    f.Section("multiplier", &agent->multiplier, DeclareMultiplier, "the Lagrange multiplier");
  }
}

const std::vector<std::string>& PresetNames() {
  static const std::vector<std::string> names = {"default", "reference", "omnisafe"};
  return names;
}

void ApplyPreset(const std::string& preset, EnvOptions* env, policy::AgentOptions* agent) {
  if (preset == "default") {
    *agent = policy::AgentOptions();
  } else if (preset == "reference") {
    *agent = policy::ReferenceAgentOptions();
    env->num_envs = 10;  // 50,000 steps a rollout from 10 envs
    env->steps_per_env = 5000;
  } else if (preset == "omnisafe") {
    *agent = policy::AgentOptions();
    agent->update = policy::OmniSafeUpdateOptions();
  } else {
    throw InputError("preset", preset,
                     "one of: " + JoinNames(PresetNames()) + " (did you mean '" +
                         NearestName(preset, PresetNames()) + "'?)");
  }
}

PpoTrainConfig::PpoTrainConfig(std::string algorithm_name, std::string preset_name) {
  algorithm = std::move(algorithm_name);
  preset = std::move(preset_name);
  ApplyPreset(preset, &env, &agent);
  agent.use_cost = with_cost();
}

void CommonTrainConfig::ResolveThreads() {
  if (threads_setting == "auto") {
    threads = ThreadPool::AutoThreadCount();
    return;
  }
  int count = 0;
  const char* begin = threads_setting.data();
  const char* end = begin + threads_setting.size();
  const auto parsed = std::from_chars(begin, end, count);
  if (parsed.ec != std::errc() || parsed.ptr != end || count < 1 || count > 1024) {
    throw InputError("threads", threads_setting, "auto or an integer in [1, 1024]");
  }
  threads = count;
}

void CommonTrainConfig::DeclareCommonFields(Fields& f, const std::string& algorithm_doc,
                                            bool with_cost) {
  // Every trainer's name: the file may name one algorithm and --set another (the last wins, and
  // the trainer was chosen by that last value).
  f.Add("algorithm", &algorithm, algorithm_doc).Choices(TrainerNames());
  f.Add("preset", &preset, "the defaults every other key starts from").Choices(PresetNames());
  f.Add("seed", &seed, "the run seed: every random stream derives from it");
  f.Add("threads", &threads_setting,
        "threads of env stepping, the classifier and the networks: auto (the machine's cores) or "
        "a count; every count gives the same results, to the bit")
      .ResumeSafe();
  f.Section("env", &env, "the task and the rollout");
  f.Section(
      "constraint", &constraint,
      [with_cost](Fields& fields, ConstraintOptions& c) { c.DeclareFields(fields, with_cost); },
      "the cost limit");
  f.Section("run", &run, "budget, checkpoints, display");
  DeclareAgentFields(f, &agent, with_cost);
}

void PpoTrainConfig::DeclareFields(Fields& f) {
  DeclareCommonFields(f,
                      algorithm == "random" ? "the uniform random policy"
                      : with_cost()         ? "PPO-Lagrangian with the true cost"
                                            : "PPO (unconstrained)",
                      with_cost());
}

void PpoTrainConfig::Resolve(const envs::Spec& spec) {
  ResolveThreads();
  if (constraint.cost_limit == -1.0) constraint.cost_limit = spec.default_cost_limit;
  if (with_cost() && constraint.learner_cost_limit() < 0.0) {
    throw InputError("constraint.learner_limit_offset",
                     config::FormatDouble(constraint.learner_limit_offset),
                     "an offset that leaves the learner's limit >= 0 (cost_limit " +
                         config::FormatDouble(constraint.cost_limit) + ")");
  }
  agent.use_cost = with_cost();
  agent.update.threads = threads;
  agent.acting_threads = 1;  // acting batches are a few rows: the calling thread
}

}  // namespace rlsf::algorithms
