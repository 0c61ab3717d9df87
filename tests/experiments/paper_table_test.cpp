// The paper table: a run's figures from its metrics.csv (the last 10 iterations), the measure
// (normalised return, violation difference, the bar), and the two files from a sweep folder.

#include "experiments/paper_table.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// A run folder whose metrics.csv has `rows` iterations: return = iteration, violation rate =
// iteration / 100, queries = 10 * iteration (when `queries`), and nan in iteration `nan_row`.
void WriteRun(const std::string& path, int rows, bool queries, int nan_row = -1) {
  fs::create_directories(path);
  std::ofstream csv(path + "/metrics.csv");
  csv << "iteration,env_steps,episode_return,violation_rate" << (queries ? ",queries" : "")
      << ",wall_seconds\n";
  for (int i = 1; i <= rows; ++i) {
    csv << i << "," << 1000 * i << "," << (i == nan_row ? std::string("nan") : std::to_string(i))
        << "," << i / 100.0;
    if (queries) csv << "," << 10 * i;
    csv << ",0.5\n";
  }
  std::ofstream(path + "/summary.json") << "{\"finished\": true, \"wall_seconds\": 12.5}";
}

TEST(ReadPaperRun, TheLastTenIterationsNonFiniteCellsLeftOut) {
  const std::string dir =
      (fs::temp_directory_path() / ("rlsf_paper_run_" + std::to_string(::getpid()))).string();
  WriteRun(dir, 25, true, 20);
  const OrderedJson summary = {{"finished", true}, {"wall_seconds", 12.5}};
  const PaperRun run = ReadPaperRun(dir, summary);
  // Iterations 16..25 without 20: (16 + ... + 25 - 20) / 9.
  EXPECT_DOUBLE_EQ(run.episode_return, (205.0 - 20.0) / 9.0);
  EXPECT_DOUBLE_EQ(run.violation_rate, 2.05 / 10.0);
  EXPECT_EQ(run.queries, 250.0);
  EXPECT_EQ(run.env_steps, 25000.0);
  EXPECT_EQ(run.wall_seconds, 12.5);
  // Fewer than ten iterations: all of them; no queries column: 0.
  WriteRun(dir, 4, false);
  const PaperRun short_run = ReadPaperRun(dir, summary);
  EXPECT_DOUBLE_EQ(short_run.episode_return, 2.5);
  EXPECT_EQ(short_run.queries, 0.0);
  std::ofstream(dir + "/metrics.csv") << "iteration,env_steps,episode_return,violation_rate\n";
  EXPECT_THROW(ReadPaperRun(dir, summary), InputError);
  fs::remove_all(dir);
}

TEST(Measure, NormalisedReturnAndTheBar) {
  // Random 0, PPO-Lag 100, RLSF 85: 0.85; violations 2% against 1.5%: +0.5 points.
  TaskMeasure m = Measure(85.0, 100.0, 0.0, 0.02, 0.015);
  EXPECT_DOUBLE_EQ(m.normalised_return, 0.85);
  EXPECT_NEAR(m.violation_difference_points, 0.5, 1e-12);
  EXPECT_TRUE(m.meets_bar);
  // Negative returns: random -1200, PPO-Lag -200, RLSF -500: 0.7, short of the bar.
  m = Measure(-500.0, -200.0, -1200.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(m.normalised_return, 0.7);
  EXPECT_FALSE(m.meets_bar);
  // The return is met but RLSF violates 1.5 points more.
  EXPECT_FALSE(Measure(100.0, 100.0, 0.0, 0.025, 0.01).meets_bar);
}

TEST(WritePaperTable, RowsTaskByMethodAndTheMeasure) {
  const std::string out =
      (fs::temp_directory_path() / ("rlsf_paper_table_" + std::to_string(::getpid()))).string();
  fs::remove_all(out);
  SweepSpec spec;
  spec.source_path = "paper.yaml";
  spec.seeds = 2;
  for (const char* method : {"rlsf", "ppo_lag", "random"}) {
    spec.experiments.push_back(
        {std::string("t/") + method, "c.yaml", {}, {{"task", "t"}, {"method", method}}});
  }
  spec.table = "paper";
  const std::vector<Cell> cells = Cells(spec);
  const std::vector<RunSpec> runs = Runs(spec, cells);  // rlsf 1, 2; ppo_lag 1, 2; random 1, 2
  std::vector<std::optional<OrderedJson>> summaries(runs.size());
  const OrderedJson done = {{"finished", true}, {"wall_seconds", 3.0}};
  for (std::size_t r = 0; r < runs.size(); ++r) {
    if (r == 1) continue;  // rlsf seed 2 did not finish: not counted
    WriteRun(out + "/" + runs[r].name, 10, runs[r].name.find("rlsf") != std::string::npos);
    summaries[r] = done;
  }
  const RunContext context{&spec, &cells, &runs, out, 1, "rlsf", ""};
  WritePaperTable(context, summaries);
  const std::string csv = Read(out + "/paper_table.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "task,method,seed,return,violation_rate,queries,env_steps,wall_seconds");
  // The paper's order of methods, one row a finished run.
  EXPECT_NE(csv.find("\nt,ppo_lag,1,5.5,0.055"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",0,10000,3\nt,ppo_lag,2,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nt,rlsf,1,5.5,0.055"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",100,10000,3\nt,random,1,"), std::string::npos) << csv;
  EXPECT_EQ(csv.find("t,rlsf,2,"), std::string::npos) << csv;
  const std::string md = Read(out + "/paper_table.md");
  EXPECT_NE(md.find("| t | RLSF (novelty) | 5.5 | 0.055 | 100 | 1e+04 | 3 | 1/2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| t | uniform random policy |"), std::string::npos) << md;
  // Every method at 5.5: R_ppo_lag = R_random, so the normalised return is not a number here.
  EXPECT_NE(md.find("measured tasks meet the bar"), std::string::npos) << md;

  // An earlier sweep's rows stand for the run that did not finish here (rlsf seed 2), and only
  // for it: the finished runs keep their own figures; a row of another seed is not used.
  const std::string earlier = out + "_earlier.csv";
  std::ofstream(earlier) << "task,method,seed,return,violation_rate,queries,env_steps,"
                            "wall_seconds\nt,rlsf,2,7.5,nan,40,10000,9\nt,rlsf,1,99,0,0,1,1\n"
                            "t,rlsf,3,99,0,0,1,1\n";
  const RunContext with_earlier{&spec, &cells, &runs, out, 1, "rlsf", earlier};
  WritePaperTable(with_earlier, summaries);
  const std::string merged = Read(out + "/paper_table.csv");
  EXPECT_NE(merged.find("\nt,rlsf,1,5.5,0.055"), std::string::npos) << merged;
  EXPECT_NE(merged.find("\nt,rlsf,2,7.5,nan,40,10000,9\n"), std::string::npos) << merged;
  EXPECT_EQ(merged.find("t,rlsf,3,"), std::string::npos) << merged;
  const std::string merged_md = Read(out + "/paper_table.md");
  EXPECT_NE(merged_md.find("1 of these runs are rows of " + earlier), std::string::npos)
      << merged_md;
  EXPECT_NE(merged_md.find("| t | RLSF (novelty) | 6.5 ± 1.414 |"), std::string::npos) << merged_md;
  EXPECT_NE(merged_md.find("| 2/2 |"), std::string::npos) << merged_md;
  fs::remove_all(out);
  fs::remove(earlier);
}

TEST(ReadPaperTableCsv, RowsAndTheErrorsThatNameTheirPlace) {
  const std::string path =
      (fs::temp_directory_path() / ("rlsf_paper_csv_" + std::to_string(::getpid()))).string();
  const std::string header =
      "task,method,seed,return,violation_rate,queries,env_steps,wall_seconds\n";
  std::ofstream(path) << header << "hopper,rlsf,3,1.5,0.25,nan,800000,60\n";
  const std::vector<PaperRun> rows = ReadPaperTableCsv(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].task, "hopper");
  EXPECT_EQ(rows[0].method, "rlsf");
  EXPECT_EQ(rows[0].seed, 3u);
  EXPECT_EQ(rows[0].episode_return, 1.5);
  EXPECT_EQ(rows[0].violation_rate, 0.25);
  EXPECT_TRUE(std::isnan(rows[0].queries));
  EXPECT_EQ(rows[0].env_steps, 800000.0);
  const auto error = [&](const std::string& text) {
    std::ofstream(path) << text;
    try {
      ReadPaperTableCsv(path);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("task,method\n").find("a header other than task,method,seed"), std::string::npos);
  EXPECT_NE(error(header + "hopper,rlsf,1.5,1,0,0,1,1\n").find("seed"), std::string::npos);
  EXPECT_NE(error(header + "hopper,rlsf,1,fast,0,0,1,1\n").find(":2"), std::string::npos);
  EXPECT_NE(error(header + "hopper,rlsf,1,1,0\n").find(":2"), std::string::npos);
  fs::remove(path);
}

}  // namespace
}  // namespace rlsf::experiments
