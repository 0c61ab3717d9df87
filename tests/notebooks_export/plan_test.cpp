#include "notebooks_export/plan.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/notebooks_export/fake_runs.h"

namespace rlsf::notebooks_export {
namespace {

using testing::FakeRun;
using testing::FakeSweepRow;
using testing::TempFolder;
using testing::WriteRun;
using testing::WriteSweep;

std::vector<std::string> PanelFiles(const Plan& plan) {
  std::vector<std::string> files;
  for (const Panel& panel : plan.panels) files.push_back(panel.file_stem);
  return files;
}

TEST(Plan, RunsThatDifferOnlyInTheSeedAreOneLine) {
  TempFolder temp;
  FakeRun a1, a2, b;
  a2.seed = 2;
  a2.return_offset = 50.0;
  a2.iterations = 4;
  b.cost_limit = 3.0;
  WriteRun(temp.path() / "a1", a1);
  WriteRun(temp.path() / "a2", a2);
  WriteRun(temp.path() / "b", b);
  std::vector<RunData> runs;
  for (const char* name : {"a1", "b", "a2"}) runs.push_back(ReadRun(temp / name));
  const Plan plan = MakePlan(std::move(runs), {});
  ASSERT_EQ(plan.groups.size(), 2u);
  EXPECT_EQ(plan.groups[0].label, "a1 (2 seeds)");
  EXPECT_EQ(plan.groups[0].runs.size(), 2u);
  EXPECT_EQ(plan.groups[1].label, "b");

  // Mean, min and max at each iteration over the runs that have it; NaN cells are skipped.
  const Curve returns = GroupCurve(plan.groups[0], "episode_return");
  ASSERT_EQ(returns.mean.size(), 4u);
  EXPECT_EQ(returns.env_steps[0], 400.0);
  EXPECT_EQ(returns.mean[0], -900.0 + 25.0);
  EXPECT_EQ(returns.min[0], -900.0);
  EXPECT_EQ(returns.max[0], -850.0);
  EXPECT_EQ(returns.mean[3], -600.0 + 50.0);  // only a2 has a 4th iteration
  EXPECT_EQ(returns.env_steps[3], 1600.0);
  const Curve lambda = GroupCurve(plan.groups[0], "lambda");
  EXPECT_TRUE(std::isnan(lambda.mean[0]));  // nan in both runs
  EXPECT_EQ(lambda.mean[1], 1.0);
  EXPECT_TRUE(std::isnan(GroupCurve(plan.groups[0], "queries").mean[1]));  // no such column

  // PPO-Lagrangian runs: no inferred cost, queries or classifier accuracy to draw.
  EXPECT_EQ(PanelFiles(plan), (std::vector<std::string>{"return", "true_cost", "lambda"}));
  EXPECT_TRUE(plan.studies.empty());
  EXPECT_TRUE(plan.notes.empty());
}

// A sweep's run folders are named seed_N: a line takes its cell folder's name instead.
TEST(Plan, SeedFoldersAreLabelledByTheirCell) {
  TempFolder temp;
  FakeRun a1, a2, b;
  a2.seed = 2;
  b.cost_limit = 3.0;
  WriteRun(temp.path() / "sweep/surrogate/seed_1", a1);
  WriteRun(temp.path() / "sweep/surrogate/seed_2", a2);
  WriteRun(temp.path() / "sweep/mle/seed_1", b);
  WriteRun(temp.path() / "seed_x", b);  // not a seed folder: its own name
  std::vector<RunData> runs;
  for (const char* name :
       {"sweep/surrogate/seed_1", "sweep/surrogate/seed_2", "sweep/mle/seed_1"}) {
    runs.push_back(ReadRun(temp / name));
  }
  const Plan plan = MakePlan(std::move(runs), {});
  ASSERT_EQ(plan.groups.size(), 2u);
  EXPECT_EQ(plan.groups[0].label, "surrogate (2 seeds)");
  EXPECT_EQ(plan.groups[1].label, "mle");
  std::vector<RunData> other;
  other.push_back(ReadRun(temp / "seed_x"));
  EXPECT_EQ(MakePlan(std::move(other), {}).groups[0].label, "seed_x");
}

TEST(Plan, RlsfRunsHaveEveryPanel) {
  TempFolder temp;
  FakeRun rlsf;
  rlsf.algorithm = "rlsf";
  rlsf.rlsf_columns = true;
  WriteRun(temp.path() / "r", rlsf);
  std::vector<RunData> runs;
  runs.push_back(ReadRun(temp / "r"));
  const Plan plan = MakePlan(std::move(runs), {});
  EXPECT_EQ(PanelFiles(plan),
            (std::vector<std::string>{"return", "true_cost", "inferred_cost", "lambda", "queries",
                                      "classifier_accuracy", "false_positive_rate",
                                      "false_negative_rate"}));
  EXPECT_TRUE(plan.panels[1].show_cost_limit);
  EXPECT_FALSE(plan.panels[0].show_cost_limit);
}

TEST(Plan, ThresholdBonusSweepGivesOnePointADeltaInOrder) {
  TempFolder temp;
  const std::string key = "constraint.threshold_bonus";
  WriteSweep(temp.path() / "delta", {key},
             {{{"0.5"}, 1, true, -100, 1, 0.010, 2.0},
              {{"0.5"}, 2, true, -140, 1, 0.030, 2.0},
              {{"0"}, 1, true, -50, 9, 0.200, 2.0},
              {{"0.25"}, 1, true, -80, 4, 0.050, 2.0},
              {{"0.25"}, 2, false},
              {{"1"}, 1, false}});
  std::vector<SweepData> sweeps;
  sweeps.push_back(ReadSweep(temp / "delta"));
  const Plan plan = MakePlan({}, std::move(sweeps));

  ASSERT_EQ(plan.groups.size(), 3u);  // the cell with no ok run has no line
  EXPECT_EQ(plan.groups[0].label, "threshold_bonus=0.5 (2 seeds)");
  EXPECT_EQ(plan.groups[1].label, "threshold_bonus=0");
  EXPECT_EQ(plan.groups[2].runs.size(), 1u);

  ASSERT_EQ(plan.studies.size(), 1u);
  const Study& study = plan.studies[0];
  EXPECT_EQ(study.file_stem, "threshold_bonus");
  ASSERT_EQ(study.points.size(), 3u);
  EXPECT_EQ(study.points[0].label, "\u03b4=0");
  EXPECT_EQ(study.points[1].label, "\u03b4=0.25");
  EXPECT_EQ(study.points[2].label, "\u03b4=0.5");
  EXPECT_EQ(study.points[1].y.count, 1);  // the failed seed does not count
  EXPECT_DOUBLE_EQ(study.points[2].y.mean, -120.0);
  EXPECT_DOUBLE_EQ(study.points[2].y.std, std::sqrt(800.0));
  EXPECT_DOUBLE_EQ(study.points[2].x.mean, 0.02);
  EXPECT_EQ(study.points[0].series, "");
  EXPECT_TRUE(study.numeric_order);
  // Its runs are RLSF runs: every panel applies.
  EXPECT_EQ(plan.panels.size(), 8u);
}

TEST(Plan, SolverSweepGivesTheSolverStudyWithSeriesForOtherKeys) {
  TempFolder temp;
  WriteSweep(temp.path() / "solvers", {"update.solver", "classifier.solver", "env.name"},
             {{{"adam", "adam", "pendulum"}, 1, true, -100, 1, 0.01, 2.0},
              {{"ipopt", "adam", "pendulum"}, 1, true, -90, 1, 0.01, 9.0},
              {{"adam", "adam", "point_circle"}, 1, true, -10, 1, 0.01, 3.0}});
  std::vector<SweepData> sweeps;
  sweeps.push_back(ReadSweep(temp / "solvers"));
  const Plan plan = MakePlan({}, std::move(sweeps));
  // Two keys read "solver": the labels keep the full keys.
  EXPECT_EQ(plan.groups[1].label, "update.solver=ipopt, classifier.solver=adam, name=pendulum");
  ASSERT_EQ(plan.studies.size(), 1u);
  const Study& study = plan.studies[0];
  EXPECT_EQ(study.file_stem, "solver_study");
  EXPECT_EQ(study.x_column, "wall_seconds");
  ASSERT_EQ(study.points.size(), 3u);
  EXPECT_EQ(study.points[0].label, "classifier: adam, update: adam");
  EXPECT_EQ(study.points[0].series, "name=pendulum");
  EXPECT_EQ(study.points[1].label, "classifier: adam, update: ipopt");
  EXPECT_EQ(study.points[1].x.mean, 9.0);
  EXPECT_EQ(study.points[2].series, "name=point_circle");
}

TEST(Plan, AStudyWithoutItsColumnsIsSkippedWithANote) {
  TempFolder temp;
  WriteSweep(temp.path() / "delta", {"constraint.threshold_bonus"},
             {{{"0.1"}, 1, true, -100, 1, 0.01, 2.0}});
  // Drop the violation_rate column of results.csv.
  const std::string results = temp / "delta/results.csv";
  std::ifstream in(results);
  std::string header, row;
  std::getline(in, header);
  std::getline(in, row);
  in.close();
  testing::WriteText(results, "run,status,seed,constraint.threshold_bonus,episode_return\n" +
                                  row.substr(0, row.find(",-100") + 5) + "\n");
  std::vector<SweepData> sweeps;
  sweeps.push_back(ReadSweep(temp / "delta"));
  FakeRun plain;
  WriteRun(temp.path() / "plain", plain);
  std::vector<RunData> runs;
  runs.push_back(ReadRun(temp / "plain"));
  const Plan plan = MakePlan(std::move(runs), std::move(sweeps));
  EXPECT_TRUE(plan.studies.empty());
  ASSERT_EQ(plan.notes.size(), 1u);
  EXPECT_NE(plan.notes[0].find("threshold_bonus.png: "), std::string::npos);
  EXPECT_NE(plan.notes[0].find("results.csv has no violation_rate column"), std::string::npos)
      << plan.notes[0];
  // Two inputs: a sweep's lines carry its name.
  ASSERT_EQ(plan.groups.size(), 2u);
  EXPECT_EQ(plan.groups[1].label, "delta: threshold_bonus=0.1");
}

TEST(Plan, ShortKeys) {
  EXPECT_EQ(ShortKey("constraint.threshold_bonus"), "threshold_bonus");
  EXPECT_EQ(ShortKey("seed"), "seed");
}

}  // namespace
}  // namespace rlsf::notebooks_export
