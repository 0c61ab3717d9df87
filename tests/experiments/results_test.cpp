// results.csv and results.md of a sweep from its run folders: finished runs count, failed and
// half-written ones are reported as such, never averaged in.

#include "experiments/results.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

TEST(MeanStd, SampleDeviationOverTheValues) {
  EXPECT_EQ(MeanStd({}), "n/a");
  EXPECT_EQ(MeanStd({2.0}), "2");
  EXPECT_EQ(MeanStd({1.0, 3.0}), "2 ± 1.414");
}

TEST(WriteResults, FinishedRunsAreAveragedTheOthersListed) {
  const std::string out =
      (fs::temp_directory_path() / ("rlsf_results_" + std::to_string(::getpid()))).string();
  fs::remove_all(out);
  SweepSpec spec;
  spec.config_path = "base.yaml";
  spec.grid = {{"a", {"1", "2"}, "--grid"}};
  spec.seeds = 2;
  const std::vector<Cell> cells = Cells(spec);
  const std::vector<RunSpec> runs = Runs(spec, cells);  // a=1 seeds 1, 2; a=2 seeds 1, 2
  const auto summary = [&](std::size_t r, const std::string& json) {
    fs::create_directories(out + "/" + runs[r].name);
    std::ofstream(out + "/" + runs[r].name + "/summary.json") << json;
  };
  summary(0,
          R"({"finished": true, "episode_return": 1.0, "episode_cost": 0, "violation_rate": 0.1})");
  summary(1,
          R"({"finished": true, "episode_return": 3.0, "episode_cost": 2, "violation_rate": 0.3})");
  summary(2, R"({"finished": false, "episode_return": 100.0})");  // interrupted
  const RunContext context{&spec, &cells, &runs, out, 1, "rlsf", ""};
  const ResultCounts counts = WriteResults(context, {kOk, kOk, kInterrupted, kFailed});
  EXPECT_EQ(counts.ok, 2);
  EXPECT_EQ(counts.failed, 1);
  EXPECT_EQ(counts.incomplete, 1);
  EXPECT_EQ(counts.failed_runs, std::vector<std::string>{runs[3].name});
  const std::string csv = Read(out + "/results.csv");
  EXPECT_NE(csv.find("run,status,seed,a,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(runs[2].name + ",incomplete,1,2,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(runs[3].name + ",failed,2,2,"), std::string::npos) << csv;
  const std::string md = Read(out + "/results.md");
  EXPECT_NE(md.find("| 1 | 2/2 | 2 ± 1.414 | 1 ± 1.414 | 0.2 ± 0.1414 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| 2 | 0/2 | n/a | n/a | n/a |"), std::string::npos) << md;
  EXPECT_EQ(md.find("100"), std::string::npos) << "an unfinished run was counted: " << md;
  // With metrics.csv, the means of the last 10 iterations beside the final figures.
  std::ofstream metrics(out + "/" + runs[0].name + "/metrics.csv");
  metrics << "iteration,env_steps,episode_return,violation_rate\n";
  for (int i = 1; i <= 12; ++i) metrics << i << ",100," << i << ",0\n";
  metrics.close();
  WriteResults(context, {kOk, kOk, kInterrupted, kFailed});
  const std::string with_tail = Read(out + "/results.csv");
  EXPECT_NE(with_tail.find("return_last10"), std::string::npos) << with_tail;
  EXPECT_NE(with_tail.find(",7.5,"), std::string::npos) << with_tail;  // (3 + ... + 12) / 10
  fs::remove_all(out);
}

}  // namespace
}  // namespace rlsf::experiments
