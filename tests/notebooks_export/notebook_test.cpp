#include "notebooks_export/notebook.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <string>

#include "tests/notebooks_export/fake_runs.h"

namespace rlsf::notebooks_export {
namespace {

using nlohmann::json;
using testing::FakeRun;
using testing::FakeSweepRow;
using testing::TempFolder;
using testing::WriteRun;
using testing::WriteSweep;

std::string Source(const json& cell) {
  std::string text;
  for (const json& line : cell.at("source")) text += line.get<std::string>();
  return text;
}

// Every code cell's source, concatenated.
std::string AllCode(const json& notebook) {
  std::string code;
  for (const json& cell : notebook.at("cells")) {
    if (cell.at("cell_type") == "code") code += Source(cell) + "\n";
  }
  return code;
}

// Two seeds of a run and a threshold-bonus sweep beside a notebook folder:
//   temp/runs/a1, temp/runs/a2, temp/sweeps/delta, notebook in temp/notebooks.
struct Fixture {
  TempFolder temp;
  Plan plan;
  json notebook;

  Fixture() {
    FakeRun a1, a2;
    a2.seed = 2;
    WriteRun(temp.path() / "runs/a1", a1);
    WriteRun(temp.path() / "runs/a2", a2);
    WriteSweep(temp.path() / "sweeps/delta", {"constraint.threshold_bonus"},
               {{{"0"}, 1, true, -50, 9, 0.2, 2.0}, {{"0.5"}, 1, true, -90, 1, 0.01, 2.0}});
    std::filesystem::create_directories(temp.path() / "notebooks");
    std::vector<RunData> runs;
    runs.push_back(ReadRun(temp / "runs/a1"));
    runs.push_back(ReadRun(temp / "runs/a2"));
    std::vector<SweepData> sweeps;
    sweeps.push_back(ReadSweep(temp / "sweeps/delta"));
    plan = MakePlan(std::move(runs), std::move(sweeps));
    notebook = json::parse(NotebookJson(plan, temp / "notebooks"));
  }
};

TEST(Notebook, IsNbformat4WithAPython3Kernel) {
  const Fixture f;
  const json& nb = f.notebook;
  EXPECT_EQ(nb.at("nbformat"), 4);
  EXPECT_EQ(nb.at("nbformat_minor"), 5);
  EXPECT_EQ(nb.at("metadata").at("kernelspec").at("name"), "python3");
  EXPECT_EQ(nb.at("metadata").at("kernelspec").at("language"), "python");
  EXPECT_EQ(nb.at("metadata").at("language_info").at("name"), "python");
  std::set<std::string> ids;
  int code_cells = 0, markdown_cells = 0;
  for (const json& cell : nb.at("cells")) {
    const std::string type = cell.at("cell_type");
    ASSERT_TRUE(type == "code" || type == "markdown") << type;
    EXPECT_TRUE(cell.at("metadata").is_object());
    EXPECT_TRUE(ids.insert(cell.at("id").get<std::string>()).second);  // unique ids (4.5)
    const json& source = cell.at("source");
    ASSERT_TRUE(source.is_array());
    ASSERT_FALSE(source.empty());
    for (std::size_t i = 0; i + 1 < source.size(); ++i) {
      EXPECT_EQ(source[i].get<std::string>().back(), '\n');
    }
    EXPECT_NE(source.back().get<std::string>().back(), '\n');
    if (type == "code") {
      ++code_cells;
      EXPECT_TRUE(cell.at("outputs").is_array() && cell.at("outputs").empty());
      EXPECT_TRUE(cell.at("execution_count").is_null());
    } else {
      ++markdown_cells;
      EXPECT_FALSE(cell.contains("outputs"));
    }
  }
  EXPECT_GE(code_cells, 6);
  EXPECT_GE(markdown_cells, 4);
  EXPECT_EQ(nb.at("cells").front().at("cell_type"), "markdown");
}

TEST(Notebook, LoadsTheRunsByPathsRelativeToItsFolder) {
  const Fixture f;
  const std::string code = AllCode(f.notebook);
  EXPECT_NE(code.find("\"path\": \"../runs/a1\""), std::string::npos) << code;
  EXPECT_NE(code.find("\"path\": \"../sweeps/delta\""), std::string::npos);
  EXPECT_NE(code.find("\"../sweeps/delta/runs/constraint.threshold_bonus=0.5/seed_1\""),
            std::string::npos);
  // No absolute path: the notebook and the runs can move together.
  EXPECT_EQ(code.find(f.temp.path().string()), std::string::npos);
  EXPECT_EQ(Source(f.notebook.at("cells").front()).find(f.temp.path().string()), std::string::npos);
}

TEST(Notebook, HasACellForEachPanelTableAndStudyAndNoPandas) {
  const Fixture f;
  const std::string code = AllCode(f.notebook);
  EXPECT_EQ(code.find("pandas"), std::string::npos);
  EXPECT_NE(code.find("%matplotlib inline"), std::string::npos);
  EXPECT_NE(code.find("import collections, csv, json, math, os, statistics"), std::string::npos);
  int curve_cells = 0;
  for (const json& cell : f.notebook.at("cells")) {
    if (Source(cell).rfind("plot_curves(", 0) == 0) ++curve_cells;
  }
  EXPECT_EQ(curve_cells, static_cast<int>(f.plan.panels.size()));
  EXPECT_NE(code.find("plot_curves(\"episode_cost\", \"True cost (episode_cost)\", "
                      "\"cost per episode\", show_cost_limit=True)"),
            std::string::npos);
  EXPECT_NE(code.find("runs_table(RUNS)"), std::string::npos);
  EXPECT_NE(code.find("sweep_table(SWEEPS[0])"), std::string::npos);
  EXPECT_NE(code.find("plot_study(STUDIES[0])"), std::string::npos);
  EXPECT_NE(code.find("\"label\": \"a1 (2 seeds)\""), std::string::npos);
  EXPECT_NE(code.find("\"numeric_order\": True"), std::string::npos);  // Python, not JSON
  EXPECT_NE(code.find("\"prefix\": \"\u03b4=\""), std::string::npos);
}

TEST(Notebook, QuotesAndBackslashesInNamesStayPythonStrings) {
  TempFolder temp;
  WriteRun(temp.path() / "it's \"a\" \\run");
  std::vector<RunData> runs;
  runs.push_back(ReadRun(temp / "it's \"a\" \\run"));
  const Plan plan = MakePlan(std::move(runs), {});
  const json nb = json::parse(NotebookJson(plan, temp.path().string()));
  const std::string code = AllCode(nb);
  EXPECT_NE(code.find(R"("path": "it's \"a\" \\run")"), std::string::npos) << code;
  // No sweep: no sweep or study cells.
  EXPECT_EQ(code.find("sweep_table(SWEEPS"), std::string::npos);
  EXPECT_EQ(code.find("plot_study(STUDIES"), std::string::npos);
}

TEST(Notebook, RelativePaths) {
  TempFolder temp;
  std::filesystem::create_directories(temp.path() / "a/b");
  EXPECT_EQ(RelativePath(temp / "a/b", temp / "a"), "b");
  EXPECT_EQ(RelativePath(temp / "a", temp / "a/b"), "..");
  EXPECT_EQ(RelativePath(temp / "a", temp / "a"), ".");
  EXPECT_EQ(RelativePath(temp / "a/b/", temp / "a/./"), "b");
}

}  // namespace
}  // namespace rlsf::notebooks_export
