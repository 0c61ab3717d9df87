#include "notebooks_export/export.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "core/error.h"
#include "tests/notebooks_export/fake_runs.h"

namespace rlsf::notebooks_export {
namespace {

namespace fs = std::filesystem;
using testing::FakeRun;
using testing::FakeSweepRow;
using testing::TempFolder;
using testing::WriteRun;
using testing::WriteSweep;
using testing::WriteText;

std::string ErrorOf(const ExportOptions& options) {
  try {
    Export(options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Nothing but the inputs in `temp`: no notebook, no plots folder, no temporary file.
void ExpectNothingWritten(const TempFolder& temp) {
  for (const auto& entry : fs::directory_iterator(temp.path())) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "run" || name == "sweep" || name == "other" || name == "file.txt" ||
                name == "out")
        << name;
  }
  if (fs::exists(temp.path() / "out")) {
    EXPECT_TRUE(fs::is_empty(temp.path() / "out"));
  }
}

struct Inputs {
  TempFolder temp;
  Inputs() {
    FakeRun rlsf;
    rlsf.algorithm = "rlsf";
    rlsf.rlsf_columns = true;
    WriteRun(temp.path() / "run", rlsf);
    WriteSweep(temp.path() / "sweep", {"constraint.threshold_bonus", "classifier.solver"},
               {{{"0", "adam"}, 1, true, -50, 9, 0.2, 2.0},
                {{"0.5", "ipopt"}, 1, true, -90, 1, 0.01, 7.0}});
    WriteText(temp.path() / "other/notes.txt", "not a run\n");
    WriteText(temp.path() / "file.txt", "not a folder\n");
    fs::create_directory(temp.path() / "out");
  }
};

TEST(Export, WritesTheNotebookAndAPngAQuantity) {
  const Inputs in;
  ExportOptions options;
  options.inputs = {in.temp / "run", in.temp / "sweep"};
  options.notebook = in.temp / "out/runs.ipynb";
  options.plots_folder = in.temp / "out/plots";  // created
  const ExportReport report = Export(options);
  std::vector<std::string> names;
  for (const WrittenFile& file : report.written) {
    EXPECT_TRUE(fs::is_regular_file(file.path)) << file.path;
    EXPECT_GT(fs::file_size(file.path), 1000u) << file.path;
    names.push_back(fs::path(file.path).filename().string());
  }
  EXPECT_EQ(names,
            (std::vector<std::string>{"return.png", "true_cost.png", "inferred_cost.png",
                                      "lambda.png", "queries.png", "classifier_accuracy.png",
                                      "false_positive_rate.png", "false_negative_rate.png",
                                      "threshold_bonus.png", "solver_study.png", "runs.ipynb"}));
  EXPECT_EQ(report.written.back().what, "notebook: 1 run, 1 sweep, 10 plots");
  const nlohmann::json nb = nlohmann::json::parse(std::ifstream(options.notebook));
  EXPECT_EQ(nb.at("nbformat"), 4);
  // Only the written files: no temporary names left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(in.temp / "out/plots"), fs::directory_iterator()),
            10);

  // Again into the same places: the files are replaced.
  EXPECT_EQ(Export(options).written.size(), 11u);
}

TEST(Export, PlotsOnlyOrNotebookOnly) {
  const Inputs in;
  ExportOptions options;
  options.inputs = {in.temp / "run"};
  options.plots_folder = in.temp / "out";
  EXPECT_EQ(Export(options).written.size(), 8u);
  options.plots_folder.clear();
  options.notebook = in.temp / "out/only.ipynb";
  const ExportReport report = Export(options);
  ASSERT_EQ(report.written.size(), 1u);
  EXPECT_EQ(report.written[0].path, options.notebook);
}

TEST(Export, BadInputWritesNothing) {
  const Inputs in;
  ExportOptions options;
  options.notebook = in.temp / "out/runs.ipynb";
  options.plots_folder = in.temp / "out/plots";

  std::string error = ErrorOf(options);
  EXPECT_NE(error.find("--runs: got 'missing'"), std::string::npos) << error;

  options.inputs = {in.temp / "run", in.temp / "absent"};
  error = ErrorOf(options);
  EXPECT_NE(error.find("--runs: got '" + in.temp / "absent" + "'"), std::string::npos) << error;
  EXPECT_NE(error.find("not found"), std::string::npos) << error;

  options.inputs = {in.temp / "other"};
  error = ErrorOf(options);
  EXPECT_NE(error.find("--runs: got '" + in.temp / "other" + "'"), std::string::npos) << error;
  EXPECT_NE(error.find("it holds neither"), std::string::npos) << error;

  options.inputs = {in.temp / "file.txt"};
  EXPECT_NE(ErrorOf(options).find("not a file"), std::string::npos);

  options.inputs = {in.temp / "run", in.temp / "run/"};
  EXPECT_NE(ErrorOf(options).find("given twice"), std::string::npos);

  options.inputs = {in.temp / "run"};
  options.notebook = in.temp / "file.txt/runs.ipynb";  // its folder is a file
  error = ErrorOf(options);
  EXPECT_NE(error.find("--notebook: got '" + in.temp / "file.txt/runs.ipynb" + "'"),
            std::string::npos)
      << error;
  options.notebook = in.temp / "out/runs.json";
  EXPECT_NE(ErrorOf(options).find("a file name ending in .ipynb"), std::string::npos);
  options.notebook = in.temp / "out/runs.ipynb";

  options.plots_folder = in.temp / "file.txt";
  error = ErrorOf(options);
  EXPECT_NE(error.find("--plots: got '" + in.temp / "file.txt" + "'"), std::string::npos) << error;
  options.plots_folder = in.temp / "absent/plots";
  EXPECT_NE(ErrorOf(options).find("--plots"), std::string::npos);

  options.plots_folder.clear();
  options.notebook.clear();
  EXPECT_NE(ErrorOf(options).find("--notebook: got 'missing'"), std::string::npos);
  ExpectNothingWritten(in.temp);
}

TEST(Export, ABrokenRunInsideASweepWritesNothing) {
  const Inputs in;
  fs::remove(in.temp.path() /
             "sweep/runs/constraint.threshold_bonus=0.5,classifier.solver=ipopt/"
             "seed_1/metrics.csv");
  ExportOptions options;
  options.inputs = {in.temp / "run", in.temp / "sweep"};
  options.notebook = in.temp / "out/runs.ipynb";
  options.plots_folder = in.temp / "out/plots";
  const std::string error = ErrorOf(options);
  EXPECT_NE(error.find("metrics.csv is missing"), std::string::npos) << error;
  EXPECT_NE(error.find("results.csv:3"), std::string::npos) << error;
  ExpectNothingWritten(in.temp);
}

}  // namespace
}  // namespace rlsf::notebooks_export
