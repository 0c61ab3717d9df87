#include "notebooks_export/run_data.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "core/error.h"
#include "tests/notebooks_export/fake_runs.h"

namespace rlsf::notebooks_export {
namespace {

using testing::FakeRun;
using testing::FakeSweepRow;
using testing::TempFolder;
using testing::WriteRun;
using testing::WriteSweep;
using testing::WriteText;

// The message of the InputError `read` throws ("" when it throws none).
template <typename Read>
std::string ErrorOf(const Read& read) {
  try {
    read();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(RunData, ReadsConfigMetricsAndSummary) {
  TempFolder temp;
  FakeRun fake;
  fake.algorithm = "rlsf";
  fake.seed = 7;
  fake.rlsf_columns = true;
  fake.extra_config = "classifier:\n  solver: ipopt\n";
  fake.threshold_bonus = 0.25;
  WriteRun(temp.path() / "run", fake);
  const RunData run = ReadRun(temp / "run/");
  EXPECT_EQ(run.name, "run");
  EXPECT_EQ(run.path, temp / "run");
  EXPECT_EQ(run.config.algorithm, "rlsf");
  EXPECT_EQ(run.config.env_name, "pendulum_constrained");
  EXPECT_EQ(run.config.seed, "7");
  EXPECT_EQ(run.config.cost_limit, 5.0);
  ASSERT_TRUE(run.config.threshold_bonus.has_value());
  EXPECT_EQ(*run.config.threshold_bonus, 0.25);
  EXPECT_EQ(run.config.classifier_solver, "ipopt");
  EXPECT_EQ(run.config.update_solver, "adam");

  ASSERT_EQ(run.metrics.rows(), 3u);
  EXPECT_EQ(run.metrics.columns.front(), "iteration");
  EXPECT_EQ(run.metrics.columns.back(), "wall_seconds");
  ASSERT_NE(run.metrics.Find("queries"), nullptr);
  EXPECT_EQ((*run.metrics.Find("queries"))[2], 30.0);
  EXPECT_TRUE(std::isnan((*run.metrics.Find("lambda"))[0]));  // a nan cell
  EXPECT_TRUE(std::isnan((*run.metrics.Find("bias_estimate"))[1]));
  EXPECT_EQ(run.metrics.Find("no_such_column"), nullptr);
  EXPECT_FALSE(run.torn_last_row);

  EXPECT_TRUE(run.summary.present);
  EXPECT_TRUE(run.summary.finished);
  EXPECT_EQ(run.summary.Find("episode_return"), -700.0);
  EXPECT_TRUE(std::isnan(*run.summary.Find("lambda")));     // null
  EXPECT_FALSE(run.summary.Find("algorithm").has_value());  // a string
  // Final: summary.json's number, else (null or absent) the last metrics row's.
  EXPECT_EQ(run.Final("episode_return"), -700.0);
  EXPECT_EQ(run.Final("lambda"), 1.5);
  EXPECT_EQ(run.Final("queries"), 30.0);
  EXPECT_TRUE(std::isnan(run.Final("no_such_column")));
}

TEST(RunData, AnUnfinishedRunHasNoSummaryAndItsTornLastLineIsSkipped) {
  TempFolder temp;
  FakeRun fake;
  fake.summary = false;
  WriteRun(temp.path() / "run", fake);
  {
    std::ofstream metrics(temp / "run/metrics.csv", std::ios::app);
    metrics << "4,1600,-60";  // the row a crash interrupted
  }
  const RunData run = ReadRun(temp / "run");
  EXPECT_FALSE(run.summary.present);
  EXPECT_TRUE(run.torn_last_row);
  ASSERT_EQ(run.metrics.rows(), 3u);
  EXPECT_EQ(run.Final("episode_return"), -700.0);  // the last complete row

  // A short line anywhere else is an error that names the file and the line.
  {
    std::ofstream metrics(temp / "run/metrics.csv", std::ios::app);
    metrics << "\n5,2000,-50,5,0.025,5,2.5,0.5\n";
  }
  const std::string error = ErrorOf([&] { ReadRun(temp / "run"); });
  EXPECT_NE(error.find("metrics.csv:5: expected 8 columns"), std::string::npos) << error;
}

TEST(RunData, RunsThatDifferOnlyInTheSeedShareAnIdentity) {
  TempFolder temp;
  FakeRun a, b, c;
  b.seed = 2;
  c.cost_limit = 3.0;
  WriteRun(temp.path() / "a", a);
  WriteRun(temp.path() / "b", b);
  WriteRun(temp.path() / "c", c);
  const RunConfig ra = ReadRun(temp / "a").config, rb = ReadRun(temp / "b").config,
                  rc = ReadRun(temp / "c").config;
  EXPECT_EQ(ra.identity_without_seed, rb.identity_without_seed);
  EXPECT_NE(ra.identity_without_seed, rc.identity_without_seed);
  EXPECT_EQ(ra.identity_without_seed.find("seed="), std::string::npos);
  EXPECT_NE(ra.identity_without_seed.find("constraint.cost_limit=5"), std::string::npos);
}

TEST(RunData, AFolderThatIsNotARunIsAnErrorNamingWhatIsMissing) {
  TempFolder temp;
  EXPECT_NE(ErrorOf([&] { ReadRun(temp / "absent"); }).find(temp / "absent"), std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadRun(temp / "absent"); }).find("not found"), std::string::npos);

  WriteText(temp.path() / "only_metrics/metrics.csv", "iteration,env_steps\n1,10\n");
  std::string error = ErrorOf([&] { ReadRun(temp / "only_metrics"); });
  EXPECT_NE(error.find("--runs: got '" + temp / "only_metrics" + "'"), std::string::npos) << error;
  EXPECT_NE(error.find("config.yaml is missing"), std::string::npos) << error;

  WriteText(temp.path() / "only_config/config.yaml", "seed: 1\n");
  error = ErrorOf([&] { ReadRun(temp / "only_config"); });
  EXPECT_NE(error.find("metrics.csv is missing"), std::string::npos) << error;

  WriteText(temp.path() / "only_config/metrics.csv", "");
  error = ErrorOf([&] { ReadRun(temp / "only_config"); });
  EXPECT_NE(error.find("metrics.csv: got 'an empty file'"), std::string::npos) << error;

  WriteText(temp.path() / "only_config/metrics.csv", "iteration,episode_return\n1,-5\n");
  error = ErrorOf([&] { ReadRun(temp / "only_config"); });
  EXPECT_NE(error.find("metrics.csv:1: the header has no env_steps column"), std::string::npos)
      << error;

  WriteText(temp.path() / "only_config/metrics.csv", "iteration,env_steps\n1,10\n2,many\n");
  error = ErrorOf([&] { ReadRun(temp / "only_config"); });
  EXPECT_NE(error.find("metrics.csv:3: column 2 (env_steps): 'many' is not a number"),
            std::string::npos)
      << error;

  WriteText(temp.path() / "only_config/metrics.csv", "iteration,env_steps\n1,10\n");
  WriteText(temp.path() / "only_config/summary.json", "{\"episode_return\": ");
  error = ErrorOf([&] { ReadRun(temp / "only_config"); });
  EXPECT_NE(error.find("summary.json: got 'invalid JSON"), std::string::npos) << error;

  WriteText(temp.path() / "only_config/summary.json", "[1, 2]");
  error = ErrorOf([&] { ReadRun(temp / "only_config"); });
  EXPECT_NE(error.find("summary.json: got 'array', expected a JSON object"), std::string::npos)
      << error;
}

TEST(RunData, ClassifiesFolders) {
  TempFolder temp;
  WriteRun(temp.path() / "run");
  WriteSweep(temp.path() / "sweep", {}, {FakeSweepRow{}});
  WriteText(temp.path() / "other/notes.txt", "hello\n");
  WriteText(temp.path() / "file.txt", "hello\n");
  EXPECT_EQ(Classify(temp / "run"), FolderKind::kRun);
  EXPECT_EQ(Classify(temp / "sweep"), FolderKind::kSweep);
  EXPECT_EQ(Classify(temp / "other"), FolderKind::kNeither);
  EXPECT_EQ(Classify(temp / "file.txt"), FolderKind::kMissing);
  EXPECT_EQ(Classify(temp / "absent"), FolderKind::kMissing);
}

TEST(RunData, ParsesCells) {
  double value = 0.0;
  EXPECT_TRUE(ParseCell("1.5", &value));
  EXPECT_EQ(value, 1.5);
  EXPECT_TRUE(ParseCell("+2e3", &value));
  EXPECT_EQ(value, 2000.0);
  EXPECT_TRUE(ParseCell("nan", &value));
  EXPECT_TRUE(std::isnan(value));
  EXPECT_TRUE(ParseCell("-inf", &value));
  EXPECT_TRUE(std::isinf(value) && value < 0);
  EXPECT_TRUE(ParseCell("", &value));
  EXPECT_TRUE(std::isnan(value));
  EXPECT_TRUE(ParseCell("true", &value));
  EXPECT_EQ(value, 1.0);
  EXPECT_FALSE(ParseCell("adam", &value));
  EXPECT_FALSE(ParseCell("1.5x", &value));
}

TEST(RunData, SummarizesFiniteValues) {
  const Stats stats = Summarize({1.0, 3.0, kNaN, 5.0});
  EXPECT_EQ(stats.count, 3);
  EXPECT_DOUBLE_EQ(stats.mean, 3.0);
  EXPECT_DOUBLE_EQ(stats.std, 2.0);  // sample std
  const Stats one = Summarize({4.0});
  EXPECT_EQ(one.mean, 4.0);
  EXPECT_TRUE(std::isnan(one.std));
  EXPECT_EQ(Summarize({kNaN}).count, 0);
  EXPECT_TRUE(std::isnan(Summarize({}).mean));
}

TEST(SweepData, ReadsResultsAndTheRunsOfOkRows) {
  TempFolder temp;
  WriteSweep(temp.path() / "sweep", {"constraint.threshold_bonus", "update.solver"},
             {{{"0.1", "adam"}, 1, true, -100, 2, 0.01, 3.0},
              {{"0.1", "adam"}, 2, true, -120, 4, 0.03, 5.0},
              {{"0.2", "adam"}, 1, false},
              {{"0.2", "adam"}, 2, true, -90, 1, 0.02, 4.0}});
  const SweepData sweep = ReadSweep(temp / "sweep");
  EXPECT_EQ(sweep.name, "sweep");
  EXPECT_EQ(sweep.grid_keys,
            (std::vector<std::string>{"constraint.threshold_bonus", "update.solver"}));
  EXPECT_EQ(sweep.value_columns, (std::vector<std::string>{"episode_return", "episode_cost",
                                                           "violation_rate", "wall_seconds"}));
  ASSERT_EQ(sweep.rows.size(), 4u);
  EXPECT_EQ(sweep.rows[0].grid_values, (std::vector<std::string>{"0.1", "adam"}));
  EXPECT_EQ(sweep.rows[1].seed, "2");
  EXPECT_EQ(sweep.rows[1].values[0], -120.0);
  EXPECT_FALSE(sweep.rows[2].ok());
  EXPECT_TRUE(std::isnan(sweep.rows[2].values[0]));
  EXPECT_EQ(sweep.rows[3].line, 5);
  ASSERT_EQ(sweep.runs.size(), 3u);  // the failed row has no folder
  EXPECT_EQ(sweep.run_row, (std::vector<std::size_t>{0, 1, 3}));
  EXPECT_EQ(sweep.runs[2].config.seed, "2");
  EXPECT_EQ(sweep.GridKeyIndex("update.solver"), 1u);
  EXPECT_FALSE(sweep.ValueIndex("queries").has_value());

  const std::vector<GridCell> cells = GroupByCell(sweep);
  ASSERT_EQ(cells.size(), 2u);
  EXPECT_EQ(cells[0].ok_rows, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(cells[0].not_ok, 0);
  EXPECT_EQ(cells[1].grid_values, (std::vector<std::string>{"0.2", "adam"}));
  EXPECT_EQ(cells[1].ok_rows, (std::vector<std::size_t>{3}));
  EXPECT_EQ(cells[1].not_ok, 1);
}

TEST(SweepData, ReadsQuotedCellsAndTheGridKeysOfSweepJson) {
  TempFolder temp;
  // Grid values with commas and quotes, the run folders named after them (quoted in results.csv).
  WriteSweep(
      temp.path() / "sweep", {"policy.hidden_sizes", "env.name"},
      {{{"[64, 64]", "say \"hi\""}, 1, true, -100, 2, 0.01, 3.0}, {{"[16]", "plain"}, 1, false}});
  SweepData sweep = ReadSweep(temp / "sweep");
  ASSERT_EQ(sweep.rows.size(), 2u);
  EXPECT_EQ(sweep.rows[0].run, "runs/policy.hidden_sizes=[64, 64],env.name=say \"hi\"/seed_1");
  EXPECT_EQ(sweep.rows[0].grid_values, (std::vector<std::string>{"[64, 64]", "say \"hi\""}));
  EXPECT_EQ(sweep.rows[0].values[0], -100.0);
  ASSERT_EQ(sweep.runs.size(), 1u);

  // An undotted grid key is known from sweep.json.
  const std::string results = temp / "sweep/results.csv";
  WriteText(results, "run,status,seed,gamma,episode_return\nruns/a,failed,1,0.9,\n");
  EXPECT_EQ(ReadSweep(temp / "sweep").grid_keys, std::vector<std::string>{});
  WriteText(temp.path() / "sweep/sweep.json", R"({"grid": [{"key": "gamma", "values": ["0.9"]}]})");
  sweep = ReadSweep(temp / "sweep");
  EXPECT_EQ(sweep.grid_keys, std::vector<std::string>{"gamma"});
  EXPECT_EQ(sweep.value_columns, std::vector<std::string>{"episode_return"});

  WriteText(results, "run,status,seed\n\"runs/a,1,ok,1\n");
  const std::string error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("results.csv:2: a quoted cell is not closed"), std::string::npos) << error;
}

TEST(SweepData, BadResultsAreErrorsNamingTheFileAndLine) {
  TempFolder temp;
  const std::string results = temp / "sweep/results.csv";
  WriteText(results, "run,seed,status\n");
  std::string error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("results.csv:1: the header starts with 'run,seed,status'"),
            std::string::npos)
      << error;

  WriteText(results, "run,status,seed,episode_return,constraint.threshold_bonus\n");
  error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("grid key 'constraint.threshold_bonus' after the summary keys"),
            std::string::npos)
      << error;

  WriteText(results, "run,status,seed,episode_return\nruns/a,done,1,5\n");
  error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("results.csv:2: column 2 (status): status 'done', expected ok, failed or "
                       "incomplete"),
            std::string::npos)
      << error;

  WriteText(results, "run,status,seed,episode_return\nruns/a,ok,1,5\n");
  error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("results.csv:2: column 1 (run): got 'runs/a', expected a run folder"),
            std::string::npos)
      << error;
  EXPECT_NE(error.find(temp / "sweep/runs/a"), std::string::npos) << error;

  WriteRun(temp.path() / "sweep/runs/a");
  WriteText(results, "run,status,seed,episode_return\nruns/a,ok,1,lots\nruns/b,failed,2,lots\n");
  error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("results.csv:2: column 4 (episode_return): 'lots' is not a number"),
            std::string::npos)
      << error;

  // A failed row's cells may hold anything, and its folder may be missing.
  WriteText(results, "run,status,seed,episode_return\nruns/a,ok,1,5\nruns/b,failed,2,lots\n");
  EXPECT_EQ(ReadSweep(temp / "sweep").runs.size(), 1u);

  std::filesystem::remove(results);
  error = ErrorOf([&] { ReadSweep(temp / "sweep"); });
  EXPECT_NE(error.find("results.csv is missing"), std::string::npos) << error;
}

}  // namespace
}  // namespace rlsf::notebooks_export
