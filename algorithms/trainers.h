#pragma once
// The algorithms `rlsf train` can run, by the name in the config's `algorithm` key. Each is a
// Trainer: its configuration (a root Options struct declared for core/config.h) and a factory of
// its TrainingLoop. A later loop (RLSF, cost transfer) adds one entry to Trainers() in
// trainers.cpp and brings its own config struct, which may reuse env/run/policy/... through
// DeclareCommonFields (algorithms/train_config.h) and add its own sections; nothing else changes.
//
//   config::Source source;  source.AddYamlFile(path);  source.AddOverride("seed=3");
//   ConfiguredTrainer t = ConfigureTrainer(source);    // picks, loads, validates, resolves
//   run_dir.WriteConfig(t.ResolvedYaml());
//   std::unique_ptr<TrainingLoop> loop = t.trainer->MakeLoop();

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "algorithms/train_config.h"
#include "algorithms/training.h"
#include "core/config.h"

namespace rlsf::algorithms {

class Trainer {
 public:
  virtual ~Trainer() = default;
  // The whole configuration, at the root of config.yaml.
  virtual void DeclareFields(config::Fields& f) = 0;
  // After loading and validation: values that depend on the task (a cost limit of -1, ...);
  // InputError naming the key when the combination is not usable.
  virtual void Resolve() = 0;
  virtual const RunOptions& run() const = 0;
  virtual std::unique_ptr<TrainingLoop> MakeLoop() const = 0;
};

struct TrainerEntry {
  std::string name;         // the value of `algorithm`
  std::string description;  // one line for listings
  // A trainer whose defaults come from `preset` (one of PresetNames()).
  std::function<std::unique_ptr<Trainer>(const std::string& preset)> make;
};

// ppo, ppo_lagrangian (and the later loops), in listing order.
const std::vector<TrainerEntry>& Trainers();
std::vector<std::string> TrainerNames();

// A trainer bound to its schema (the schema points into the trainer's config).
struct ConfiguredTrainer {
  std::unique_ptr<Trainer> trainer;
  std::unique_ptr<config::Schema> schema;
  // The resolved config.yaml: every key, defaults spelt out.
  std::string ResolvedYaml() const;
};

// Reads `algorithm` (required) and `preset` (default "default") from the source, makes that
// trainer, applies the source, validates and resolves. InputError for an unknown algorithm or
// preset (with a suggestion), an unknown key, a bad value.
ConfiguredTrainer ConfigureTrainer(const config::Source& source);

// For --resume: every assignment of `overrides` must be a key a resumed run may change
// (run.iterations, checkpoint cadence, display); InputError naming the first other key.
void CheckResumeOverrides(const ConfiguredTrainer& trainer, const config::Source& overrides);

// The keys (other than resume-safe ones) whose values differ between two configurations of the
// same algorithm: a --config given with --resume must match the run's config.yaml.
std::vector<std::string> DifferingKeys(const ConfiguredTrainer& a, const ConfiguredTrainer& b);

// A new run of `source` in the folder `out`, which must be new or empty (`out_field` names it in
// errors): the trainer configured and its loop built before anything is written (a bad option
// leaves no folder behind), then the folder created and locked (RunLock), config.yaml written and
// the session run. `session.run` and `session.resume` are set here; the rest is the caller's
// (stop request, callback, progress stream).
SessionResult TrainNewRun(const config::Source& source, const std::string& out,
                          SessionOptions session, const std::string& out_field = "--out");

}  // namespace rlsf::algorithms
