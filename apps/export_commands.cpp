// rlsf export --runs DIR [DIR ...] [--notebook OUT.ipynb] [--plots PLOTDIR]
//
// Run folders (rlsf train) and sweep folders (rlsf sweep) -> a Jupyter notebook that loads them by
// paths relative to its own folder, and the same plots as PNG files (return.png, true_cost.png,
// ..., threshold_bonus.png and solver_study.png when a sweep's grid applies). Nothing is written
// when any input or output is bad; see notebooks_export/export.h.

#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "notebooks_export/export.h"

namespace rlsf::apps {
namespace {

int RunExport(const notebooks_export::ExportOptions& options) {
  const notebooks_export::ExportReport report = notebooks_export::Export(options);
  for (const std::string& note : report.notes) fmt::print("note: {}\n", note);
  for (const notebooks_export::WrittenFile& file : report.written) {
    fmt::print("wrote {} ({})\n", file.path, file.what);
  }
  if (!options.notebook.empty()) {
    fmt::print(
        "execute it with: jupyter nbconvert --to notebook --execute --output executed.ipynb {}\n",
        options.notebook);
  }
  return 0;
}

}  // namespace

void AddExportCommands(CLI::App& app, Action& action) {
  auto options = std::make_shared<notebooks_export::ExportOptions>();
  CLI::App* command = app.add_subcommand(
      "export", "Write a Jupyter notebook and PNG plots of run folders and sweep folders");
  command->add_option("--runs", options->inputs, "Run folders (rlsf train) and sweep folders")
      ->expected(1, -1);
  command->add_option("--notebook", options->notebook,
                      "The notebook to write (.ipynb); its paths to the runs are relative");
  command->add_option("--plots", options->plots_folder,
                      "A folder for the PNG plots (created if missing)");
  command->callback([&action, options] { action = [options] { return RunExport(*options); }; });
}

}  // namespace rlsf::apps
