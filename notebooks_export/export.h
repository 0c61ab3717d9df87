#pragma once
// `rlsf export`: run and sweep folders -> a Jupyter notebook and PNG plots of the same figures.
// Everything is read, checked and drawn before the first file is written: bad input (no folder, a
// missing one, one that is neither a run nor a sweep, an unwritable output) writes nothing; each
// file is then written through a temporary name and a rename.

#include <string>
#include <vector>

#include "notebooks_export/plan.h"

namespace rlsf::notebooks_export {

struct ExportOptions {
  std::vector<std::string> inputs;  // run folders and sweep folders (--runs)
  std::string notebook;             // OUT.ipynb; "" for none (--notebook)
  std::string plots_folder;         // PNG files go here (created if missing); "" for none (--plots)
};

struct WrittenFile {
  std::string path;
  std::string what;  // "notebook: 2 runs, 1 sweep", "learning curve of episode_return"
};

struct ExportReport {
  std::vector<WrittenFile> written;
  std::vector<std::string> notes;  // what was skipped and why
};

// Reads every input (run or sweep, each path once) into a plan; InputError naming "--runs".
Plan ReadInputs(const std::vector<std::string>& inputs);

ExportReport Export(const ExportOptions& options);

}  // namespace rlsf::notebooks_export
