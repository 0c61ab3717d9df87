#include "algorithms/good_bad_config.h"

#include <utility>

#include "core/error.h"

namespace rlsf::algorithms {

using config::Fields;

GoodBadMode GoodBadModeOf(const std::string& algorithm) {
  if (algorithm == "sim") return GoodBadMode::kSim;
  if (algorithm == "simkc") return GoodBadMode::kSimkc;
  if (algorithm == "sdm") return GoodBadMode::kSdm;
  throw InputError("algorithm", algorithm, "sim, simkc or sdm");
}

void GoodBadClassifierConfig::DeclareFields(Fields& f) {
  f.Add("hidden_sizes", &hidden_sizes, "the (s, a) network's ReLU layers (the authors' 3 x 256)")
      .ItemMin(1)
      .ItemMax(65536);
  f.Add("solver", &solver, "the fit's backend (adam: minibatch, the authors'; or full batch)")
      .Choices({"adam", "ceres-lbfgs", "nlopt-lbfgs", "ipopt"});
  f.Add("steps", &steps, "Adam steps (or a full-batch solver's iterations) per iteration")
      .Range(1, 10000000);
  f.Add("minibatch_size", &minibatch_size, "adam: rows a step, drawn from the three groups").Min(1);
  f.Add("learning_rate", &learning_rate, "adam: step size").Above(0.0);
  f.Add("gradient_norm_clip", &gradient_norm_clip, "adam: 0: none").Min(0.0);
}

void GoodBadOptions::DeclareFields(Fields& f) {
  f.Add("min_good", &min_good,
        "sim, simkc: a good episode's return exceeds this (and its cost is within the limit)");
  f.Add("max_bad", &max_bad,
        "sim, simkc: an episode is bad if its return is below min(mean - max(1, std), max_bad) "
        "of this rollout's earlier episodes, or its cost over the limit");
  f.Add("dynamic_good", &dynamic_good,
        "sim, simkc: good above min(mean + 2 max(1, std), min_good) instead of min_good");
  f.Add("bonus_coefficient", &bonus_coefficient,
        "conf_coef: the reward bonus is this times sigmoid(l(s, a))");
  f.Add("start_bad_episodes", &start_bad_episodes,
        "the bonus is off until the bad buffer holds this many episodes' worth of steps")
      .Min(0);
  f.Add("reward_clip", &reward_clip, "the env reward is clamped to [-clip, clip]").Above(0.0);
  f.Add("good_capacity_rows", &good_capacity_rows, "good episodes' (s, a) rows kept (FIFO)");
  f.Add("bad_capacity_rows", &bad_capacity_rows, "bad episodes' (s, a) rows kept (FIFO)");
  f.Section("classifier", &classifier, "the density-ratio classifier's fit");
}

GoodBadTrainConfig::GoodBadTrainConfig(std::string algorithm_name, std::string preset_name) {
  algorithm = std::move(algorithm_name);
  preset = std::move(preset_name);
  ApplyPreset(preset, &env, &agent);
}

void GoodBadTrainConfig::DeclareFields(Fields& f) {
  // The constraint and multiplier keys are declared for every mode, so that a task's
  // PPO-Lagrangian config runs any of them; only SIMKC uses them.
  DeclareCommonFields(
      f, "a learning baseline of the paper: sim, simkc or sdm (RLSF_SPEC section 9)", true);
  f.Section("good_bad", &good_bad, "the baselines' episode labels, classifier and bonus");
}

void GoodBadTrainConfig::Resolve(const envs::Spec& spec) {
  ResolveThreads();
  if (constraint.cost_limit == -1.0) constraint.cost_limit = spec.default_cost_limit;
  const GoodBadMode m = mode();
  if (m != GoodBadMode::kSdm && !(good_bad.min_good > good_bad.max_bad)) {
    throw InputError("good_bad.min_good", config::FormatDouble(good_bad.min_good),
                     "a value above good_bad.max_bad (" + config::FormatDouble(good_bad.max_bad) +
                         "): an episode cannot be both good and bad");
  }
  if (!(good_bad.bonus_coefficient > 0.0)) {
    throw InputError("good_bad.bonus_coefficient", config::FormatDouble(good_bad.bonus_coefficient),
                     "a positive coefficient (without the bonus the classifier does nothing)");
  }
  for (const auto& [field, rows] :
       {std::pair{"good_bad.good_capacity_rows", good_bad.good_capacity_rows},
        std::pair{"good_bad.bad_capacity_rows", good_bad.bad_capacity_rows}}) {
    if (rows < spec.horizon) {
      throw InputError(field, std::to_string(rows),
                       "at least one episode's steps (" + std::to_string(spec.horizon) + " for " +
                           spec.name + ")");
    }
  }
  agent.use_cost = with_cost();
  agent.update.threads = threads;
  agent.acting_threads = 1;
}

}  // namespace rlsf::algorithms
