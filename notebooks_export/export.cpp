#include "notebooks_export/export.h"

#include <unistd.h>

#include <filesystem>
#include <ostream>
#include <set>

#include "core/error.h"
#include "core/io.h"
#include "notebooks_export/notebook.h"
#include "notebooks_export/plot.h"

namespace rlsf::notebooks_export {
namespace {

namespace fs = std::filesystem;

struct PendingFile {
  std::string path;
  std::string contents;
  std::string what;
  std::string field;  // the flag that named it
};

fs::path FolderOf(const fs::path& file) {
  return file.has_parent_path() ? file.parent_path() : fs::path(".");
}

bool Writable(const fs::path& folder) { return ::access(folder.c_str(), W_OK | X_OK) == 0; }

void CheckNotebookPath(const std::string& notebook) {
  const fs::path path(notebook);
  if (path.extension() != ".ipynb" || path.stem().empty()) {
    throw InputError("--notebook", notebook, "a file name ending in .ipynb");
  }
  std::error_code error;
  if (fs::is_directory(path, error)) {
    throw InputError("--notebook", notebook, "a file name ending in .ipynb, not a folder");
  }
  const fs::path folder = FolderOf(path);
  if (!fs::is_directory(folder, error)) {
    throw InputError("--notebook", notebook,
                     "a path in an existing folder ('" + folder.string() + "' is not a folder)");
  }
  if (!Writable(folder)) {
    throw InputError("--notebook", notebook,
                     "a path in a writable folder ('" + folder.string() + "' is not writable)");
  }
}

// An existing writable folder, or a new one in an existing writable folder.
void CheckPlotsFolder(const std::string& plots) {
  const fs::path path(plots);
  std::error_code error;
  if (fs::exists(path, error)) {
    if (!fs::is_directory(path, error)) {
      throw InputError("--plots", plots, "a folder for the PNG files (it is a file)");
    }
    if (!Writable(path)) throw InputError("--plots", plots, "a writable folder");
    return;
  }
  const fs::path parent = FolderOf(path.lexically_normal());
  if (!fs::is_directory(parent, error) || !Writable(parent)) {
    throw InputError("--plots", plots,
                     "an existing writable folder, or a new one in an existing writable folder ('" +
                         parent.string() + "' is not)");
  }
}

std::string Plural(std::size_t count, const std::string& word) {
  return std::to_string(count) + " " + word + (count == 1 ? "" : "s");
}

}  // namespace

Plan ReadInputs(const std::vector<std::string>& inputs) {
  if (inputs.empty()) {
    throw InputError("--runs", "missing", "one or more run folders or sweep folders");
  }
  std::vector<RunData> runs;
  std::vector<SweepData> sweeps;
  std::set<fs::path> seen;
  for (const std::string& input : inputs) {
    std::error_code error;
    switch (Classify(input)) {
      case FolderKind::kMissing:
        if (fs::exists(input, error)) {
          throw InputError("--runs", input, "a run or sweep folder, not a file");
        }
        throw InputError("--runs", input, "an existing run or sweep folder (not found)");
      case FolderKind::kNeither:
        throw InputError("--runs", input,
                         "a run folder (config.yaml, metrics.csv, summary.json) or a sweep folder "
                         "(results.csv); it holds neither");
      case FolderKind::kRun:
      case FolderKind::kSweep:
        break;
    }
    if (!seen.insert(fs::weakly_canonical(fs::absolute(input), error)).second) {
      throw InputError("--runs", input, "each folder once (it is given twice)");
    }
    if (Classify(input) == FolderKind::kRun) {
      runs.push_back(ReadRun(input, "--runs"));
    } else {
      sweeps.push_back(ReadSweep(input, "--runs"));
    }
  }
  return MakePlan(std::move(runs), std::move(sweeps));
}

ExportReport Export(const ExportOptions& options) {
  if (options.notebook.empty() && options.plots_folder.empty()) {
    throw InputError("--notebook", "missing", "--notebook OUT.ipynb, --plots FOLDER, or both");
  }
  const Plan plan = ReadInputs(options.inputs);
  if (!options.notebook.empty()) CheckNotebookPath(options.notebook);
  if (!options.plots_folder.empty()) CheckPlotsFolder(options.plots_folder);

  ExportReport report;
  report.notes = plan.notes;
  std::vector<PendingFile> pending;
  if (!options.plots_folder.empty()) {
    const fs::path folder(options.plots_folder);
    for (const Panel& panel : plan.panels) {
      pending.push_back({(folder / (panel.file_stem + ".png")).string(),
                         RenderPng(PanelChart(plan, panel)), "learning curves of " + panel.column,
                         "--plots"});
    }
    for (const Study& study : plan.studies) {
      pending.push_back({(folder / (study.file_stem + ".png")).string(),
                         RenderPng(StudyChart(study)),
                         study.y_column + " against " + study.x_column + ", " +
                             Plural(study.points.size(), "grid cell"),
                         "--plots"});
    }
    if (pending.empty()) report.notes.push_back("no plots: no run has a metrics row");
  }
  if (!options.notebook.empty()) {
    const fs::path folder = FolderOf(fs::path(options.notebook));
    const std::size_t plots = plan.panels.size() + plan.studies.size();
    pending.push_back({options.notebook, NotebookJson(plan, folder.string()),
                       "notebook: " + Plural(plan.runs.size(), "run") + ", " +
                           Plural(plan.sweeps.size(), "sweep") + ", " + Plural(plots, "plot"),
                       "--notebook"});
  }

  if (!options.plots_folder.empty()) {
    std::error_code error;
    fs::create_directory(options.plots_folder, error);
    if (error) {
      throw InputError("--plots", options.plots_folder,
                       "a folder that can be created (" + error.message() + ")");
    }
  }
  for (const PendingFile& file : pending) {
    try {
      WriteFileAtomically(file.path, [&](std::ostream& out) {
        out.write(file.contents.data(), static_cast<std::streamsize>(file.contents.size()));
      });
    } catch (const InputError& e) {
      throw InputError(file.field, file.path, e.expected().empty() ? e.what() : e.expected());
    }
    report.written.push_back({file.path, file.what});
  }
  return report;
}

}  // namespace rlsf::notebooks_export
