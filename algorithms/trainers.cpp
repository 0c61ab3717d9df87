#include "algorithms/trainers.h"

#include <utility>

#include "algorithms/good_bad.h"
#include "algorithms/ppo_lagrangian.h"
#include "algorithms/random_policy.h"
#include "algorithms/rlsf.h"
#include "core/error.h"
#include "core/run_dir.h"
#include "envs/registry.h"

namespace rlsf::algorithms {
namespace {

// A trainer of a loop and its configuration: PPO / PPO-Lagrangian / random (PpoTrainConfig) and
// RLSF (RlsfTrainConfig).
template <typename Config, typename MakeLoopFn>
class ConfigTrainer : public Trainer {
 public:
  ConfigTrainer(Config config, MakeLoopFn make_loop)
      : config_(std::move(config)), make_loop_(std::move(make_loop)) {}
  void DeclareFields(config::Fields& f) override { config_.DeclareFields(f); }
  void Resolve() override {
    const auto env = envs::MakeEnvironment(config_.env.name, "env.name");
    config_.Resolve(env->spec());
  }
  const RunOptions& run() const override { return config_.run; }
  std::unique_ptr<TrainingLoop> MakeLoop() const override { return make_loop_(config_); }

 private:
  Config config_;
  MakeLoopFn make_loop_;
};

std::unique_ptr<Trainer> MakePpoTrainer(const std::string& algorithm, const std::string& preset) {
  auto make = [](const PpoTrainConfig& config) -> std::unique_ptr<TrainingLoop> {
    if (config.algorithm == "random") return std::make_unique<RandomPolicyLoop>(config);
    return std::make_unique<PpoLagrangianLoop>(config);
  };
  return std::make_unique<ConfigTrainer<PpoTrainConfig, decltype(make)>>(
      PpoTrainConfig(algorithm, preset), make);
}

std::unique_ptr<Trainer> MakeGoodBadTrainer(const std::string& algorithm,
                                            const std::string& preset) {
  auto make = [](const GoodBadTrainConfig& config) -> std::unique_ptr<TrainingLoop> {
    return std::make_unique<GoodBadLoop>(config);
  };
  return std::make_unique<ConfigTrainer<GoodBadTrainConfig, decltype(make)>>(
      GoodBadTrainConfig(algorithm, preset), make);
}

std::unique_ptr<Trainer> MakeRlsfTrainer(const std::string& preset) {
  auto make = [](const RlsfTrainConfig& config) -> std::unique_ptr<TrainingLoop> {
    return std::make_unique<RlsfLoop>(config);
  };
  return std::make_unique<ConfigTrainer<RlsfTrainConfig, decltype(make)>>(RlsfTrainConfig(preset),
                                                                          make);
}

}  // namespace

const std::vector<TrainerEntry>& Trainers() {
  static const auto* trainers = new std::vector<TrainerEntry>{
      {"ppo", "PPO, unconstrained (the cost is only measured)",
       [](const std::string& preset) { return MakePpoTrainer("ppo", preset); }},
      {"ppo_lagrangian", "PPO-Lagrangian with the true cost (the upper bound for RLSF)",
       [](const std::string& preset) { return MakePpoTrainer("ppo_lagrangian", preset); }},
      {"random",
       "the uniform random policy (nothing learnt; the floor of the normalised return), with a "
       "PPO config's env and run settings",
       [](const std::string& preset) { return MakePpoTrainer("random", preset); }},
      {"sim",
       "SIM (the paper's baseline): a density-ratio bonus learnt from episodes labelled good or "
       "bad by their return and true cost; the policy learns only the bonus",
       [](const std::string& preset) { return MakeGoodBadTrainer("sim", preset); }},
      {"simkc",
       "SIMKC (the paper's baseline, known cost): SIM's labels and bonus, PPO-Lagrangian on the "
       "true cost and the reward plus the bonus",
       [](const std::string& preset) { return MakeGoodBadTrainer("simkc", preset); }},
      {"sdm",
       "SDM (the paper's baseline): episodes good within the cost limit, bad over it; PPO on "
       "the reward plus the bonus",
       [](const std::string& preset) { return MakeGoodBadTrainer("sdm", preset); }},
      {"rlsf",
       "RLSF: PPO-Lagrangian on a cost learnt from safety feedback (or, with cost_model.load, on "
       "a frozen learnt cost)",
       [](const std::string& preset) { return MakeRlsfTrainer(preset); }},
  };
  return *trainers;
}

std::vector<std::string> TrainerNames() {
  std::vector<std::string> names;
  for (const TrainerEntry& entry : Trainers()) names.push_back(entry.name);
  return names;
}

std::string ConfiguredTrainer::ResolvedYaml() const {
  return schema->ToYaml(
      "Resolved configuration written by rlsf train: every key, defaults spelt out.\n"
      "Load it back with rlsf train --config config.yaml (or continue the run with --resume).");
}

ConfiguredTrainer ConfigureTrainer(const config::Source& source) {
  const auto algorithm = source.FindScalar("algorithm");
  if (!algorithm) {
    throw InputError("algorithm", "missing", "one of: " + JoinNames(TrainerNames()));
  }
  const TrainerEntry* entry = nullptr;
  for (const TrainerEntry& candidate : Trainers()) {
    if (candidate.name == *algorithm) entry = &candidate;
  }
  if (entry == nullptr) {
    throw InputError("algorithm", *algorithm,
                     "one of: " + JoinNames(TrainerNames()) + " (did you mean '" +
                         NearestName(*algorithm, TrainerNames()) + "'?)");
  }
  const std::string preset = source.FindScalar("preset").value_or("default");
  ConfiguredTrainer configured;
  configured.trainer = entry->make(preset);
  configured.schema = std::make_unique<config::Schema>(
      [trainer = configured.trainer.get()](config::Fields& f) { trainer->DeclareFields(f); });
  configured.schema->Apply(source);
  configured.schema->Validate();
  configured.trainer->Resolve();
  return configured;
}

void CheckResumeOverrides(const ConfiguredTrainer& trainer, const config::Source& overrides) {
  std::vector<std::string> allowed;
  for (const auto& field : trainer.schema->fields()) {
    if (field->resume_safe()) allowed.push_back(field->key());
  }
  for (const config::Assignment& a : overrides.assignments()) {
    const config::Field* field = trainer.schema->Find(a.key);
    if (field == nullptr || !field->resume_safe()) {
      throw InputError(a.where + " " + a.key, a.value.Text(),
                       "with --resume, only a key a resumed run may change (" + JoinNames(allowed) +
                           "): the rest is the run's config.yaml");
    }
  }
}

std::vector<std::string> DifferingKeys(const ConfiguredTrainer& a, const ConfiguredTrainer& b) {
  std::vector<std::string> keys;
  for (const auto& field : a.schema->fields()) {
    if (field->resume_safe()) continue;
    const config::Field* other = b.schema->Find(field->key());
    if (other == nullptr || other->Format() != field->Format()) keys.push_back(field->key());
  }
  for (const auto& field : b.schema->fields()) {
    if (!field->resume_safe() && a.schema->Find(field->key()) == nullptr) {
      keys.push_back(field->key());
    }
  }
  return keys;
}

SessionResult TrainNewRun(const config::Source& source, const std::string& out,
                          SessionOptions session, const std::string& out_field) {
  const ConfiguredTrainer trainer = ConfigureTrainer(source);
  std::unique_ptr<TrainingLoop> loop = trainer.trainer->MakeLoop();
  const RunDirectory run_dir = RunDirectory::CreateNew(out, out_field);
  const RunLock lock = RunLock::Acquire(out, out_field);
  run_dir.WriteConfig(trainer.ResolvedYaml());
  session.run = trainer.trainer->run();
  session.resume = false;
  return RunTrainingSession(loop.get(), run_dir, session);
}

}  // namespace rlsf::algorithms
