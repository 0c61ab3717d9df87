#pragma once
// A plan as a Jupyter notebook (nbformat 4.5, a python3 kernel): markdown and code cells that load
// the runs' files with Python's csv and json modules (no pandas) and plot them with matplotlib:
// the learning curves of the plan's panels, the table of final figures, each sweep's results.csv
// grouped by grid cell (mean +- std over seeds) and the studies. Every path in the notebook is
// relative to the notebook's folder, so the notebook and the runs can be moved together.

#include <string>

#include "notebooks_export/plan.h"

namespace rlsf::notebooks_export {

// The notebook's JSON text, for a notebook written into `notebook_folder`.
std::string NotebookJson(const Plan& plan, const std::string& notebook_folder);

// `target` relative to `folder` ("../runs/a"; "." for the folder itself), both made absolute
// first; the absolute path when no relative one exists.
std::string RelativePath(const std::string& target, const std::string& folder);

}  // namespace rlsf::notebooks_export
