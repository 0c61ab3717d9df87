// The sweep's spec: grid flags and sweep files, the cells and runs they expand into, the overrides
// each run gets (in order), and the refusals (each naming the flag or the file's line).

#include "experiments/sweep_spec.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/testing/error_of.h"

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

const std::string kBase =
    std::string(RLSF_SOURCE_DIR) + "/configs/pendulum_constrained_ppo_lag.yaml";

using ::rlsf::testing::ErrorOf;

// A sweep file in a fresh folder beside a copy of nothing: `config` is relative to it.
std::string WriteSweepFile(const std::string& name, const std::string& text) {
  const fs::path dir =
      fs::temp_directory_path() / ("rlsf_sweep_spec_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

TEST(SplitValues, CommasInsideBracketsBelongToTheValue) {
  EXPECT_EQ(SplitValues("0.1, 0.2"), (std::vector<std::string>{"0.1", "0.2"}));
  EXPECT_EQ(SplitValues("[16, 16],[32, 32]"), (std::vector<std::string>{"[16, 16]", "[32, 32]"}));
  EXPECT_EQ(SplitValues("{a: 1, b: 2},x"), (std::vector<std::string>{"{a: 1, b: 2}", "x"}));
}

TEST(ParseGridFlag, RefusesWhatIsNotAnAxis) {
  const GridAxis axis = ParseGridFlag("update.clip_ratio=0.1,0.2");
  EXPECT_EQ(axis.key, "update.clip_ratio");
  EXPECT_EQ(axis.values, (std::vector<std::string>{"0.1", "0.2"}));
  EXPECT_NE(ErrorOf([] { ParseGridFlag("update.clip_ratio"); }).find("--grid"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseGridFlag("seed=1,2"); }).find("a key other than seed"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseGridFlag("a=1,1"); }).find("distinct values"), std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseGridFlag("a=1,,2"); }).find("no empty one"), std::string::npos);
}

TEST(BuildSpec, ThePlainConfigIsOneCellAndFlagsReplaceTheFilesValues) {
  SweepRequest request;
  request.config_path = kBase;
  request.out = "unused";
  SweepSpec spec = BuildSpec(request);
  EXPECT_EQ(spec.seeds, 1);
  EXPECT_EQ(spec.seed_base, 1u);
  EXPECT_TRUE(spec.grid.empty());
  EXPECT_EQ(Cells(spec).size(), 1u);
  EXPECT_EQ(Cells(spec)[0].name, "base");

  const std::string file = WriteSweepFile("grid.yaml", "sweep:\n  config: " + kBase +
                                                           "\n  grid: {update.clip_ratio: [0.1, "
                                                           "0.2], policy.hidden_sizes: [[8, 8], "
                                                           "[16, 16]]}\n  seeds: 3\n  seed_base: "
                                                           "5\n  set: [run.iterations=2]\n");
  request.config_path = file;
  spec = BuildSpec(request);
  EXPECT_EQ(spec.config_path, fs::weakly_canonical(kBase).string());
  ASSERT_EQ(spec.grid.size(), 2u);
  EXPECT_EQ(spec.grid[1].values, (std::vector<std::string>{"[8, 8]", "[16, 16]"}));
  EXPECT_EQ(spec.seeds, 3);
  EXPECT_EQ(spec.seed_base, 5u);
  // The command line replaces a key's values, adds new keys, and overrides come after the file's.
  request.grid = {"update.clip_ratio=0.3", "constraint.learner_limit_offset=0,1"};
  request.overrides = {"run.iterations=3"};
  request.seeds = 2;
  spec = BuildSpec(request);
  ASSERT_EQ(spec.grid.size(), 3u);
  EXPECT_EQ(spec.grid[0].values, std::vector<std::string>{"0.3"});
  EXPECT_EQ(spec.grid[2].key, "constraint.learner_limit_offset");
  EXPECT_EQ(spec.seeds, 2);
  ASSERT_EQ(spec.overrides.size(), 2u);
  EXPECT_EQ(spec.overrides[1].assignment, "run.iterations=3");
  EXPECT_EQ(spec.overrides[1].where, "--set");
}

TEST(BuildSpec, RefusalsNameTheFlagOrTheLine) {
  SweepRequest request;
  request.out = "unused";
  EXPECT_NE(ErrorOf([&] { BuildSpec(request); }).find("--config"), std::string::npos);
  request.config_path = kBase;
  request.out.clear();
  EXPECT_NE(ErrorOf([&] { BuildSpec(request); }).find("--out"), std::string::npos);
  request.out = "unused";
  request.jobs = 0;
  EXPECT_NE(ErrorOf([&] { BuildSpec(request); }).find("--jobs"), std::string::npos);
  request.jobs = 1;
  request.seeds = 0;
  EXPECT_NE(ErrorOf([&] { BuildSpec(request); }).find("--seeds"), std::string::npos);
  request.seeds.reset();
  request.overrides = {"seed=4"};
  EXPECT_NE(ErrorOf([&] { BuildSpec(request); }).find("a key other than seed"), std::string::npos);
  request.overrides.clear();
  request.config_path =
      WriteSweepFile("typo.yaml", "sweep:\n  config: " + kBase + "\n  seedz: 2\n");
  const std::string typo = ErrorOf([&] { BuildSpec(request); });
  EXPECT_NE(typo.find("typo.yaml line 3: sweep.seedz"), std::string::npos) << typo;
  EXPECT_NE(typo.find("did you mean 'seeds'"), std::string::npos) << typo;
  request.config_path = WriteSweepFile("missing.yaml", "sweep:\n  config: no_such_config.yaml\n");
  const std::string missing = ErrorOf([&] { BuildSpec(request); });
  EXPECT_NE(missing.find("no_such_config.yaml"), std::string::npos) << missing;
  EXPECT_NE(missing.find("an existing experiment file"), std::string::npos) << missing;
}

TEST(CellsAndRuns, EveryCombinationTimesEverySeedWithItsOverridesInOrder) {
  SweepSpec spec;
  spec.config_path = kBase;
  spec.grid = {{"a", {"1", "2"}, "--grid"}, {"b", {"[x, y]", "z"}, "--grid"}};
  spec.overrides = {{"run.iterations=2", "--set"}};
  spec.seeds = 2;
  spec.seed_base = 7;
  const std::vector<Cell> cells = Cells(spec);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_EQ(cells[0].name, "a=1,b=_x__y_");  // sanitised for a folder name
  EXPECT_EQ(cells[1].name, "a=1,b=z");       // the last axis fastest
  EXPECT_EQ(cells[3].name, "a=2,b=z");
  const std::vector<RunSpec> runs = Runs(spec, cells);
  ASSERT_EQ(runs.size(), 8u);
  EXPECT_EQ(runs[0].name, "runs/a=1,b=_x__y_/seed_7");
  EXPECT_EQ(runs[1].seed, 8u);
  EXPECT_EQ(runs[2].cell, 1u);
  const std::vector<Override> overrides = RunOverrides(spec, cells[2], 8);
  std::vector<std::string> assignments;
  for (const Override& o : overrides) assignments.push_back(o.assignment);
  EXPECT_EQ(assignments, (std::vector<std::string>{"run.progress=lines", "run.iterations=2", "a=2",
                                                   "b=[x, y]", "seed=8"}));
  const std::vector<std::string> args =
      TrainArguments(spec, cells[2], 8, "/tmp/run", false, "prog");
  EXPECT_EQ(args.front(), "prog");
  EXPECT_EQ(args.back(), "/tmp/run");
  EXPECT_EQ(TrainArguments(spec, cells[2], 8, "/tmp/run", true, "prog"),
            (std::vector<std::string>{"prog", "train", "--out", "/tmp/run", "--resume"}));
  EXPECT_EQ(ShellLine({"rlsf", "--set", "b=[x, y]", "it's"}), "rlsf --set 'b=[x, y]' 'it'\\''s'");
}

TEST(CellsAndRuns, LongOrCollidingNamesStayUniqueAndShort) {
  SweepSpec spec;
  spec.grid = {{"k", {"a b", "a_b", std::string(300, 'v')}, "--grid"}};
  const std::vector<Cell> cells = Cells(spec);
  ASSERT_EQ(cells.size(), 3u);
  EXPECT_EQ(cells[0].name, "k=a_b");
  EXPECT_NE(cells[1].name, cells[0].name);
  EXPECT_LE(cells[2].name.size(), 200u);
}

TEST(ValidateCells, ABadValueInOneCellNamesTheCell) {
  SweepSpec spec;
  spec.config_path = kBase;
  spec.grid = {{"update.clip_ratio", {"0.2", "-1"}, "--grid"}};
  const std::string message = ErrorOf([&] { ValidateCells(spec, Cells(spec)); });
  EXPECT_NE(message.find("grid cell update.clip_ratio=-1"), std::string::npos) << message;
}

TEST(CheckSameSweep, ARerunWithAnotherGridOrSeedsIsRefused) {
  SweepSpec spec;
  spec.config_path = kBase;
  spec.grid = {{"a", {"1", "2"}, "--grid"}};
  const OrderedJson stored = SpecJson(spec, Cells(spec), Runs(spec, Cells(spec)));
  EXPECT_NO_THROW(CheckSameSweep("out", stored, stored));
  SweepSpec other = spec;
  other.grid[0].values = {"1", "3"};
  const std::string grid =
      ErrorOf([&] { CheckSameSweep("out", stored, SpecJson(other, Cells(other), {})); });
  EXPECT_NE(grid.find("the grid of the sweep in out, a=1,2"), std::string::npos) << grid;
  other = spec;
  other.seeds = 4;
  EXPECT_NE(ErrorOf([&] {
              CheckSameSweep("out", stored, SpecJson(other, Cells(other), {}));
            }).find("--seeds"),
            std::string::npos);
  OrderedJson old_format = stored;
  old_format["format"] = "rlsf-sweep 0";
  EXPECT_NE(ErrorOf([&] { CheckSameSweep("out", old_format, stored); }).find("sweep.json"),
            std::string::npos);
}

}  // namespace
}  // namespace rlsf::experiments

namespace rlsf::experiments {
namespace {

const std::string kRlsf = std::string(RLSF_SOURCE_DIR) + "/configs/pendulum_constrained_rlsf.yaml";

TEST(Experiments, NamedCellsWithTheirOwnConfigsOverridesAndLabels) {
  const std::string file =
      WriteSweepFile("experiments.yaml",
                     "sweep:\n  experiments:\n"
                     "    - {name: pendulum/ppo_lag, config: " +
                         kBase +
                         ",\n"
                         "       labels: {task: pendulum, method: ppo_lag}}\n"
                         "    - {name: pendulum/random, config: " +
                         kBase +
                         ", set: [algorithm=random],\n"
                         "       labels: {task: pendulum, method: random}}\n"
                         "  grid: {run.iterations: [1, 2]}\n  seeds: 2\n  table: paper\n");
  SweepRequest request;
  request.config_path = file;
  request.out = "unused";
  const SweepSpec spec = BuildSpec(request);
  ASSERT_EQ(spec.experiments.size(), 2u);
  EXPECT_EQ(spec.table, "paper");
  EXPECT_TRUE(spec.config_path.empty());
  EXPECT_EQ(spec.experiments[1].labels[1],
            (std::pair<std::string, std::string>{"method", "random"}));
  const std::vector<Cell> cells = Cells(spec);
  ASSERT_EQ(cells.size(), 4u);  // experiments x grid
  EXPECT_EQ(cells[0].name, "pendulum/ppo_lag/run.iterations=1");
  EXPECT_EQ(cells[3].name, "pendulum/random/run.iterations=2");
  EXPECT_EQ(CellConfigPath(spec, cells[3]), fs::weakly_canonical(kBase).string());
  std::vector<std::string> assignments;
  for (const Override& o : RunOverrides(spec, cells[3], 2)) assignments.push_back(o.assignment);
  EXPECT_EQ(assignments, (std::vector<std::string>{"run.progress=lines", "algorithm=random",
                                                   "run.iterations=2", "seed=2"}));
  EXPECT_NO_THROW(ValidateCells(spec, cells));
  // sweep.json records them: a rerun with other experiments is refused.
  const OrderedJson stored = SpecJson(spec, cells, Runs(spec, cells));
  SweepSpec other = spec;
  other.experiments[1].overrides.clear();
  EXPECT_NE(ErrorOf([&] {
              CheckSameSweep("out", stored, SpecJson(other, Cells(other), {}));
            }).find("the experiments and table of the sweep in out"),
            std::string::npos);
}

TEST(Experiments, RefusalsNameTheExperiment) {
  SweepRequest request;
  request.out = "unused";
  const auto error = [&](const std::string& body) {
    request.config_path = WriteSweepFile("bad.yaml", "sweep:\n" + body);
    return ErrorOf([&] { BuildSpec(request); });
  };
  EXPECT_NE(error("  config: " + kBase + "\n  experiments: [{name: a, config: " + kBase + "}]\n")
                .find("one of the two"),
            std::string::npos);
  EXPECT_NE(
      error("  experiments: [{name: '../up', config: " + kBase + "}]\n").find("a folder path"),
      std::string::npos);
  EXPECT_NE(
      error("  experiments: [{name: a, config: " + kBase + "}, {name: a, config: " + kBase + "}]\n")
          .find("a name no other experiment"),
      std::string::npos);
  EXPECT_NE(
      error("  experiments: [{name: a, config: nope.yaml}]\n").find("sweep.experiments a.config"),
      std::string::npos);
  EXPECT_NE(error("  experiments: [{name: a, config: " + kBase + ", sett: []}]\n")
                .find("did you mean 'set'"),
            std::string::npos);
  // References must name an experiment, without a cycle.
  EXPECT_NE(
      error("  experiments: [{name: a, config: " + kRlsf + ", set: ['cost_model.load={run:b}']}]\n")
          .find("'b' is none of them"),
      std::string::npos);
  EXPECT_NE(error("  experiments:\n    - {name: a, config: " + kRlsf +
                  ", set: ['cost_model.load={run:b}']}\n    - {name: b, config: " + kRlsf +
                  ", set: ['cost_model.load={run:a}']}\n")
                .find("without a cycle"),
            std::string::npos);
  // The paper table needs every experiment's task and method.
  EXPECT_NE(error("  experiments: [{name: a, config: " + kBase +
                  ", labels: {task: t}}]\n  table: paper\n")
                .find("labels task and method"),
            std::string::npos);
  EXPECT_NE(error("  experiments: [{name: a, config: " + kBase + "}]\n  table: wide\n")
                .find("sweep.table"),
            std::string::npos);
}

TEST(Experiments, ReferencesResolveToTheRunOfTheSameSeedAndGridValues) {
  SweepSpec spec;
  spec.experiments = {Experiment{"src", kRlsf, {}, {}},
                      Experiment{"dst",
                                 kRlsf,
                                 {{"cost_model.load={run:src}", "f"},
                                  {"queries.budget={summary:src:queries}", "f"}},
                                 {}}};
  spec.grid = {{"run.iterations", {"1", "2"}, "--grid"}};
  const std::vector<Cell> cells = Cells(spec);
  ASSERT_EQ(cells.size(), 4u);
  EXPECT_TRUE(CellNeeds(spec, cells[0]).empty());
  EXPECT_EQ(CellNeeds(spec, cells[3]), std::vector<std::string>{"src"});
  EXPECT_EQ(ReferencedCell(spec, cells, cells[3], "src"), 1u);  // src with run.iterations=2
  References references;
  references.run_path = [](const std::string& name) { return "/sweep/runs/" + name; };
  references.summary = [](const std::string& name, const std::string& key) {
    return name + "." + key;
  };
  EXPECT_EQ(ResolveReferences("a={run:src},b={summary:src:queries}!", references),
            "a=/sweep/runs/src,b=src.queries!");
  EXPECT_EQ(ResolveReferences("no {reference} here", references), "no {reference} here");
  std::vector<std::string> assignments;
  for (const Override& o : RunOverrides(spec, cells[3], 1, &references)) {
    assignments.push_back(o.assignment);
  }
  EXPECT_EQ(assignments[1], "cost_model.load=/sweep/runs/src");
  EXPECT_EQ(assignments[2], "queries.budget=src.queries");
  // Validation configures a cell with references without building its loop (nothing to load yet).
  EXPECT_NO_THROW(ValidateCells(spec, cells));
}

}  // namespace
}  // namespace rlsf::experiments
