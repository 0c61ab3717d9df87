// The training configuration: every configs/ file loads and resolves, the resolved config.yaml
// reads back to itself, and bad input is refused with a message that names the key, the value
// and what was expected.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "algorithms/train_config.h"
#include "algorithms/trainers.h"
#include "core/error.h"
#include "core/run_dir.h"
#include "tests/algorithms/train_util.h"
#include "tests/testing/error_of.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;

using ::rlsf::testing::ErrorOf;

void ExpectError(const std::vector<std::string>& overrides, const std::vector<std::string>& pieces,
                 const std::string& config = "pendulum_constrained_ppo_lag.yaml") {
  const std::string message = ErrorOf([&] { Configure(ConfigPath(config), overrides); });
  for (const std::string& piece : pieces) {
    EXPECT_NE(message.find(piece), std::string::npos)
        << ::testing::PrintToString(overrides) << " -> " << message << "\n(missing: " << piece
        << ")";
  }
}

TEST(TrainConfigTest, EveryConfigFileLoadsAndItsResolvedYamlReadsBackToItself) {
  int files = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(RLSF_SOURCE_DIR) + "/configs")) {
    if (entry.path().extension() != ".yaml") continue;
    const std::string path = entry.path().string();
    const bool pendulum = entry.path().filename().string().rfind("pendulum", 0) == 0;
    if (!pendulum && !RLSF_HAVE_MUJOCO) continue;  // the MuJoCo tasks' files need MuJoCo
    SCOPED_TRACE(path);
    const ConfiguredTrainer trainer = Configure(path);
    const std::string yaml = trainer.ResolvedYaml();
    config::Source again;
    again.AddYamlText(yaml, "resolved");
    const ConfiguredTrainer reloaded = ConfigureTrainer(again);
    EXPECT_EQ(reloaded.ResolvedYaml(), yaml);
    EXPECT_TRUE(DifferingKeys(trainer, reloaded).empty());
    // Resolved: the task's limit replaces -1.
    EXPECT_EQ(yaml.find("cost_limit: -1.0"), std::string::npos) << yaml;
    ++files;
  }
  EXPECT_GE(files, 3);
}

// The paper table compares methods on the same policy settings: on every task, the PPO, the
// PPO-Lagrangian and the RLSF config resolve to the same env, run, policy, critic, normaliser,
// advantages and update values, and the PPO-Lagrangian and RLSF ones to the same multiplier.
TEST(TrainConfigTest, EveryTasksMethodsShareThePolicySettings) {
  const std::vector<std::string> shared = {
      "seed",    "threads",     "env.",        "run.",    "policy.",
      "critic.", "normalizer.", "advantages.", "update.", "constraint.cost_limit"};
  const auto values = [&](const ConfiguredTrainer& t, const std::vector<std::string>& prefixes) {
    std::map<std::string, std::string> kept;
    for (const auto& field : t.schema->fields()) {
      for (const std::string& prefix : prefixes) {
        if (field->key().rfind(prefix, 0) == 0) kept[field->key()] = field->Format();
      }
    }
    return kept;
  };
  int tasks = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(RLSF_SOURCE_DIR) + "/configs")) {
    const std::string file = entry.path().filename().string();
    const std::string suffix = "_ppo_lag.yaml";
    if (file.size() <= suffix.size() ||
        file.compare(file.size() - suffix.size(), suffix.size(), suffix) != 0) {
      continue;
    }
    const std::string task = file.substr(0, file.size() - suffix.size());
    const std::string ppo = ConfigPath(task + "_ppo.yaml"), rlsf = ConfigPath(task + "_rlsf.yaml");
    if (!std::filesystem::exists(ppo) || !std::filesystem::exists(rlsf)) continue;
    if (task.rfind("pendulum", 0) != 0 && !RLSF_HAVE_MUJOCO) continue;
    SCOPED_TRACE(task);
    const ConfiguredTrainer lagrangian = Configure(ConfigPath(file));
    const ConfiguredTrainer unconstrained = Configure(ppo);
    const ConfiguredTrainer learnt = Configure(rlsf);
    // PPO has no use for the cost's advantages.
    auto without_cost = [](std::map<std::string, std::string> kept) {
      std::erase_if(kept,
                    [](const auto& kv) { return kv.first.rfind("advantages.cost_", 0) == 0; });
      return kept;
    };
    EXPECT_EQ(without_cost(values(unconstrained, shared)),
              without_cost(values(lagrangian, shared)));
    EXPECT_EQ(values(learnt, shared), values(lagrangian, shared));
    EXPECT_EQ(values(learnt, {"multiplier."}), values(lagrangian, {"multiplier."}));
    ++tasks;
  }
  EXPECT_GE(tasks, 14);
}

TEST(TrainConfigTest, ResolvedConfigSpellsOutEveryDefault) {
  const ConfiguredTrainer trainer = Configure(ConfigPath("pendulum_ppo.yaml"));
  const std::string yaml = trainer.ResolvedYaml();
  for (const char* key :
       {"preset: default", "threads: auto", "cost_limit: 0.0", "checkpoint_every_iterations: 25",
        "  init:", "weight_init: xavier-uniform", "reward_normalization: standardize",
        "solver: adam", "gradient_norm_clip:", "max_kl:"}) {
    EXPECT_NE(yaml.find(key), std::string::npos) << key << " in\n" << yaml;
  }
  EXPECT_EQ(yaml.find("multiplier:"), std::string::npos) << "ppo has no multiplier section";
  const ConfiguredTrainer lagrangian = Configure(ConfigPath("pendulum_constrained_ppo_lag.yaml"));
  EXPECT_NE(lagrangian.ResolvedYaml().find("rule: gradient-ascent"), std::string::npos);
  // threads: auto is the machine's cores; a count is honoured; anything else names the key.
  EXPECT_EQ(Configure(ConfigPath("pendulum_ppo.yaml"), {"threads=3"})
                .ResolvedYaml()
                .find("threads: auto"),
            std::string::npos);
  try {
    Configure(ConfigPath("pendulum_ppo.yaml"), {"threads=many"});
    ADD_FAILURE() << "threads=many accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "threads");
    EXPECT_NE(std::string(e.what()).find("auto or an integer in [1, 1024]"), std::string::npos);
  }
  EXPECT_NE(lagrangian.ResolvedYaml().find("cost_limit: 5.0"), std::string::npos);
}

TEST(TrainConfigTest, AlgorithmAndPresetAreChosenByTheLastAssignment) {
  const ConfiguredTrainer t =
      Configure(ConfigPath("pendulum_ppo.yaml"), {"algorithm=ppo_lagrangian", "preset=reference"});
  EXPECT_NE(t.ResolvedYaml().find("algorithm: ppo_lagrangian"), std::string::npos);
  EXPECT_NE(t.ResolvedYaml().find("rule: softplus-adam"), std::string::npos);
  // The file's own keys still override the preset's.
  EXPECT_NE(t.ResolvedYaml().find("hidden_sizes: [64, 64]"), std::string::npos);
}

TEST(TrainConfigTest, UnknownKeyIsNamedWithTheNearestKnownOne) {
  ExpectError({"update.clip_ration=0.3"},
              {"--set: unknown key 'update.clip_ration'", "did you mean 'update.clip_ratio'"});
  ExpectError({"advantages.gama=0.9"}, {"unknown key 'advantages.gama'", "'advantages.gamma'"});
  // A key at the wrong level: the same name in its section.
  ExpectError({"gamma=0.9"}, {"unknown key 'gamma'", "did you mean 'advantages.gamma'"});
  // ppo has no multiplier.
  ExpectError({"multiplier.cap=3"}, {"unknown key 'multiplier.cap'"}, "pendulum_ppo.yaml");

  // In a file: the file and the line.
  const std::string path = FreshFolder("bad_key.yaml");
  std::ofstream(path) << "algorithm: ppo\nenv:\n  name: pendulum\n  num_env: 4\n";
  const std::string message = ErrorOf([&] { Configure(path); });
  EXPECT_NE(message.find(path + " line 4: unknown key 'env.num_env'"), std::string::npos)
      << message;
  EXPECT_NE(message.find("did you mean 'env.num_envs'"), std::string::npos) << message;
  std::filesystem::remove(path);
}

TEST(TrainConfigTest, WrongTypeOrRangeNamesKeyValueAndRange) {
  ExpectError({"advantages.gamma=1.5"}, {"advantages.gamma", "'1.5'", "a number in [0, 1]"});
  ExpectError({"update.actor.epochs=two"},
              {"update.actor.epochs", "'two'", "an integer in [1, 1000000]"});
  ExpectError({"env.num_envs=0"}, {"env.num_envs", "'0'", "an integer in [1, 4096]"});
  ExpectError({"update.actor.learning_rate=-1e-3"},
              {"update.actor.learning_rate", "'-1e-3'", "a number > 0"});
  ExpectError({"normalizer.enabled=sometimes"},
              {"normalizer.enabled", "'sometimes'", "true or false"});
  ExpectError({"policy.hidden_sizes=[64, -1]"},
              {"policy.hidden_sizes", "'[64, -1]'", "a list of integers", "each in [1, 65536]"});
  ExpectError({"multiplier.rule=pdi"},
              {"multiplier.rule", "'pdi'", "one of: gradient-ascent, softplus-adam, pid",
               "did you mean 'pid'"});
  ExpectError({"update.solver=ipop"}, {"update.solver", "'ipop'", "did you mean 'ipopt'"});
  ExpectError({"constraint.cost_limit=-2"}, {"constraint.cost_limit", "'-2'", "a number >= -1"});
  ExpectError({"constraint.cost_limit=-0.5"},
              {"constraint.cost_limit", "'-0.5'", "or -1 for the task's default"});
  ExpectError({"constraint.learner_limit_offset=-6"},
              {"constraint.learner_limit_offset", "'-6.0'", "learner's limit >= 0"});
  ExpectError({"run.progress=fancy"}, {"run.progress", "'fancy'", "one of: auto, bar, lines, off"});
  ExpectError({"seed=1.5"}, {"seed", "'1.5'", "an integer"});
  ExpectError({"algorithm=ppo_lagrange"},
              {"algorithm", "'ppo_lagrange'", "did you mean 'ppo_lagrangian'"});
  ExpectError({"preset=refrence"}, {"preset", "'refrence'", "did you mean 'reference'"});
  ExpectError({"env.name=pendulm"}, {"env.name", "'pendulm'", "did you mean 'pendulum'"});
  EXPECT_NE(ErrorOf([] { Configure("", {"seed=1"}); }).find("algorithm: got 'missing'"),
            std::string::npos);
}

TEST(TrainConfigTest, ResumeMayChangeOnlyResumeSafeKeys) {
  const ConfiguredTrainer t = Configure(ConfigPath("pendulum_ppo.yaml"));
  config::Source ok;
  ok.AddOverride("run.iterations=100");
  ok.AddOverride("run.progress=off");
  EXPECT_NO_THROW(CheckResumeOverrides(t, ok));
  config::Source bad;
  bad.AddOverride("seed=2");
  const std::string message = ErrorOf([&] { CheckResumeOverrides(t, bad); });
  EXPECT_NE(message.find("--set seed"), std::string::npos) << message;
  EXPECT_NE(message.find("run.iterations"), std::string::npos) << message;

  const ConfiguredTrainer other = Configure(ConfigPath("pendulum_ppo.yaml"), {"seed=2"});
  EXPECT_EQ(DifferingKeys(t, other), std::vector<std::string>{"seed"});
  const ConfiguredTrainer longer =
      Configure(ConfigPath("pendulum_ppo.yaml"), {"run.iterations=1000"});
  EXPECT_TRUE(DifferingKeys(t, longer).empty());
}

TEST(TrainConfigTest, ExistingOutWithoutResumeIsRefused) {
  const std::string dir = FreshFolder("existing_out");
  const ConfiguredTrainer t = Configure(ConfigPath("pendulum_ppo.yaml"), {"run.iterations=1"});
  test_util::TrainInto(dir, t);
  const std::string before = ReadTextFile(dir + "/metrics.csv");
  const std::string message = ErrorOf([&] { test_util::TrainInto(dir, t); });
  EXPECT_NE(message.find("--out"), std::string::npos) << message;
  EXPECT_NE(message.find(dir), std::string::npos) << message;
  EXPECT_NE(message.find("--resume"), std::string::npos) << message;
  EXPECT_EQ(ReadTextFile(dir + "/metrics.csv"), before) << "nothing overwritten";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rlsf::algorithms
