#include "core/config.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/testing/error_of.h"

namespace rlsf::config {
namespace {

enum class Rule { kAscent, kSoftplus, kPid };

struct UpdateOptions {
  double gamma = 0.99;
  int epochs = 10;
  double learning_rate = 3e-4;
  std::vector<int> hidden_sizes = {64, 64};
  Rule rule = Rule::kAscent;
  void DeclareFields(Fields& f) {
    f.Add("gamma", &gamma, "discount of rewards").Range(0.0, 1.0);
    f.Add("epochs", &epochs, "passes over a rollout").Range(1, 1000);
    f.Add("learning_rate", &learning_rate, "Adam step").Above(0.0);
    f.Add("hidden_sizes", &hidden_sizes, "widths").MinSize(1).ItemMin(1);
    f.AddEnum("rule", &rule,
              {{"ascent", Rule::kAscent}, {"softplus", Rule::kSoftplus}, {"pid", Rule::kPid}},
              "multiplier rule");
  }
};

// A struct that does not know config.h: declared by a free function.
struct External {
  double cost_limit = 25.0;
  bool enabled = true;
};
void DeclareExternal(Fields& f, External& e) {
  f.Add("cost_limit", &e.cost_limit, "per episode").Min(0.0);
  f.Add("enabled", &e.enabled, "");
}

struct Root {
  std::string env = "pendulum";
  std::uint64_t seed = 1;
  std::int64_t iterations = 100;
  double time_limit_seconds = std::numeric_limits<double>::infinity();
  UpdateOptions ppo;
  External lagrangian;
  void DeclareFields(Fields& f) {
    f.Add("env", &env, "task").NonEmpty();
    f.Add("seed", &seed, "run seed");
    f.Add("iterations", &iterations, "budget").Min(1).ResumeSafe();
    f.Add("time_limit_seconds", &time_limit_seconds, "").Above(0.0).AllowInfinity();
    f.Section("ppo", &ppo, "the PPO update");
    f.Section("lagrangian", &lagrangian, DeclareExternal, "the multiplier");
    f.Check([this, key = f.Key("iterations")] {
      if (iterations > 1000000 && ppo.epochs > 100) {
        throw InputError(key, std::to_string(iterations), "fewer iterations with many epochs");
      }
    });
  }
};

using ::rlsf::testing::ErrorOf;

TEST(ConfigTest, DefaultsStayWithoutInput) {
  Root root;
  Schema schema(&root);
  schema.Apply(Source());
  schema.Validate();
  EXPECT_EQ(root.ppo.gamma, 0.99);
  EXPECT_EQ(schema.Find("ppo.gamma")->default_text(), "0.99");
  EXPECT_EQ(schema.Find("lagrangian.cost_limit")->default_text(), "25.0");
  EXPECT_TRUE(schema.IsSection("ppo"));
  EXPECT_TRUE(schema.Find("iterations")->resume_safe());
  EXPECT_FALSE(schema.Find("seed")->resume_safe());
}

TEST(ConfigTest, YamlNestedAndDottedKeysAndOverrides) {
  Root root;
  Schema schema(&root);
  Source source;
  source.AddYamlText(
      "env: pendulum_constrained\nseed: 7\nppo:\n  gamma: 0.9\n  hidden_sizes: [32, 16]\n"
      "  rule: pid\nlagrangian.cost_limit: 5\n",
      "test.yaml");
  source.AddOverride("ppo.epochs=4");
  source.AddOverride("ppo={learning_rate: 1e-3}");
  source.AddOverride("lagrangian.enabled = false");
  schema.Apply(source);
  schema.Validate();
  EXPECT_EQ(root.env, "pendulum_constrained");
  EXPECT_EQ(root.seed, 7u);
  EXPECT_EQ(root.ppo.gamma, 0.9);
  EXPECT_EQ(root.ppo.epochs, 4);
  EXPECT_EQ(root.ppo.learning_rate, 1e-3);
  EXPECT_EQ(root.ppo.hidden_sizes, (std::vector<int>{32, 16}));
  EXPECT_EQ(root.ppo.rule, Rule::kPid);
  EXPECT_EQ(root.lagrangian.cost_limit, 5.0);
  EXPECT_FALSE(root.lagrangian.enabled);
  EXPECT_EQ(source.FindScalar("env").value(), "pendulum_constrained");
  EXPECT_FALSE(source.FindScalar("nothing").has_value());
}

TEST(ConfigTest, ResolvedYamlRoundTripsEveryValueExactly) {
  Root root;
  root.ppo.gamma = 0.1 + 0.2;  // not a short decimal
  root.ppo.learning_rate = 1e-5;
  root.lagrangian.cost_limit = 1.0 / 3.0;
  root.env = "a: b";  // needs quoting
  root.ppo.rule = Rule::kSoftplus;
  Schema schema(&root);
  const std::string yaml = schema.ToYaml("resolved\nconfig");
  EXPECT_NE(yaml.find("# resolved\n# config\n"), std::string::npos);
  EXPECT_NE(yaml.find("learning_rate: 1.0e-05"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("time_limit_seconds: .inf"), std::string::npos) << yaml;
  EXPECT_NE(yaml.find("ppo:  # the PPO update\n  gamma:"), std::string::npos) << yaml;

  Root loaded;
  loaded.ppo.hidden_sizes = {1};
  Schema loaded_schema(&loaded);
  Source source;
  source.AddYamlText(yaml, "resolved.yaml");
  loaded_schema.Apply(source);
  loaded_schema.Validate();
  EXPECT_EQ(loaded.ppo.gamma, root.ppo.gamma);
  EXPECT_EQ(loaded.ppo.learning_rate, root.ppo.learning_rate);
  EXPECT_EQ(loaded.lagrangian.cost_limit, root.lagrangian.cost_limit);
  EXPECT_EQ(loaded.env, root.env);
  EXPECT_EQ(loaded.ppo.rule, Rule::kSoftplus);
  EXPECT_EQ(loaded.ppo.hidden_sizes, root.ppo.hidden_sizes);
  EXPECT_TRUE(std::isinf(loaded.time_limit_seconds));
  EXPECT_EQ(loaded_schema.ToYaml(), schema.ToYaml());
}

TEST(ConfigTest, FormatDoubleRoundTrips) {
  for (double v : {0.0, 1.0, -2.5, 0.1, 1e-300, 123456789.0, 1e22, 3e-4, 0.30000000000000004}) {
    const std::string text = FormatDouble(v);
    EXPECT_EQ(std::stod(text), v) << text;
    EXPECT_TRUE(text.find('.') != std::string::npos) << text;
  }
}

TEST(ConfigTest, UnknownKeyNamesItAndSuggestsTheNearest) {
  Root root;
  Schema schema(&root);
  Source source;
  source.AddYamlText("seed: 1\nppo:\n  gama: 0.9\n", "run.yaml");
  const std::string message = ErrorOf([&] { schema.Apply(source); });
  EXPECT_NE(message.find("run.yaml line 3"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown key 'ppo.gama'"), std::string::npos) << message;
  EXPECT_NE(message.find("did you mean 'ppo.gamma'"), std::string::npos) << message;

  // A key at the wrong level: the same name in its section is suggested.
  Source misplaced;
  misplaced.AddOverride("epochs=3");
  const std::string misplaced_message = ErrorOf([&] { schema.Apply(misplaced); });
  EXPECT_NE(misplaced_message.find("--set: unknown key 'epochs'"), std::string::npos)
      << misplaced_message;
  EXPECT_NE(misplaced_message.find("did you mean 'ppo.epochs'"), std::string::npos)
      << misplaced_message;
}

TEST(ConfigTest, WrongTypeOrRangeNamesKeyValueAndRange) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> cases = {
      {"ppo.gamma=1.5", {"ppo.gamma", "'1.5'", "a number in [0, 1]"}},
      {"ppo.gamma=fast", {"ppo.gamma", "'fast'", "a number in [0, 1]"}},
      {"ppo.epochs=2.5", {"ppo.epochs", "'2.5'", "an integer in [1, 1000]"}},
      {"ppo.epochs=0", {"ppo.epochs", "'0'", "an integer in [1, 1000]"}},
      {"ppo.learning_rate=0", {"ppo.learning_rate", "'0'", "a number > 0"}},
      {"ppo.learning_rate=.inf", {"ppo.learning_rate", "'.inf'", "a number > 0"}},
      {"ppo.learning_rate=nan", {"ppo.learning_rate", "'nan'", "a number > 0"}},
      {"seed=-1", {"seed", "'-1'", "an integer"}},
      {"lagrangian.enabled=maybe", {"lagrangian.enabled", "'maybe'", "true or false"}},
      {"ppo.hidden_sizes=64", {"ppo.hidden_sizes", "'64'", "a list of integers"}},
      {"ppo.hidden_sizes=[64, 0]", {"ppo.hidden_sizes", "'[64, 0]'", "each >= 1"}},
      {"ppo.hidden_sizes=[]", {"ppo.hidden_sizes", "'[]'", "with at least 1 entry"}},
      {"ppo.rule=pdi",
       {"ppo.rule", "'pdi'", "one of: ascent, softplus, pid", "did you mean 'pid'"}},
      {"env=", {"env", "'null'", "a non-empty string"}},
      {"ppo=3", {"ppo", "'3'", "a section", "ppo.gamma"}},
      {"ppo.gamma.x=3", {"ppo.gamma", "a mapping", "a number in [0, 1]"}},
  };
  for (const auto& [assignment, pieces] : cases) {
    Root root;
    const Root before;
    Schema schema(&root);
    Source source;
    source.AddOverride(assignment);
    const std::string message = ErrorOf([&] { schema.Apply(source); });
    for (const std::string& piece : pieces) {
      EXPECT_NE(message.find(piece), std::string::npos)
          << assignment << " -> " << message << " (missing " << piece << ")";
    }
    EXPECT_EQ(root.ppo.gamma, before.ppo.gamma) << "a refused value must not be stored";
  }
}

TEST(ConfigTest, ValidateChecksValuesSetInCodeAndCrossFieldChecks) {
  Root root;
  Schema schema(&root);
  root.ppo.gamma = 2.0;
  EXPECT_NE(ErrorOf([&] { schema.Validate(); }).find("config: ppo.gamma: got '2.0'"),
            std::string::npos);
  root.ppo.gamma = 0.5;
  root.iterations = 2000000;
  root.ppo.epochs = 500;
  EXPECT_NE(ErrorOf([&] { schema.Validate(); }).find("fewer iterations"), std::string::npos);
}

TEST(ConfigTest, YamlFileErrorsNameFileAndLine) {
  const std::string path = ::testing::TempDir() + "/config_test_bad.yaml";
  {
    std::ofstream out(path);
    out << "seed: 1\nppo:\n  gamma: [0.9\n";
  }
  Source source;
  const std::string syntax = ErrorOf([&] { source.AddYamlFile(path); });
  EXPECT_NE(syntax.find(path), std::string::npos) << syntax;
  EXPECT_NE(syntax.find("YAML syntax error"), std::string::npos) << syntax;

  {
    std::ofstream out(path);
    out << "seed: 1\nseed: 2\n";
  }
  Source twice;
  EXPECT_NE(ErrorOf([&] { twice.AddYamlFile(path); }).find("given twice"), std::string::npos);

  Source missing;
  EXPECT_NE(ErrorOf([&] { missing.AddYamlFile(path + ".none"); }).find("cannot be opened"),
            std::string::npos);

  {
    std::ofstream out(path);
    out << "- 1\n- 2\n";
  }
  Source list;
  EXPECT_NE(ErrorOf([&] { list.AddYamlFile(path); }).find("a mapping of keys"), std::string::npos);
  std::filesystem::remove(path);

  Source no_equals;
  EXPECT_NE(ErrorOf([&] { no_equals.AddOverride("ppo.gamma"); }).find("key=value"),
            std::string::npos);
}

TEST(ConfigTest, DescribeListsEveryKey) {
  Root root;
  Schema schema(&root);
  const std::string text = schema.Describe();
  for (const std::string& key : schema.Keys()) EXPECT_NE(text.find(key + " = "), std::string::npos);
  EXPECT_NE(text.find("ppo.gamma = 0.99\n    a number in [0, 1]. discount of rewards"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace rlsf::config
