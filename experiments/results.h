#pragma once
// A sweep's results, rewritten from its run folders at the end of every invocation:
//   results.csv  one row a run: its name, status (ok, failed, incomplete), seed, grid values,
//                every number of its summary.json, and return_last10, violation_rate_last10 (the
//                means of its last 10 iterations in metrics.csv, as the paper table defines them)
//   results.md   one row a cell: the grid values, finished seeds of all, and the mean ± std over
//                the finished seeds of the return, cost and violation rate (and, when some run
//                has them, inferred cost, queries, classifier accuracy, wall time)
//   with `table: paper`, also paper_table.md and paper_table.csv (experiments/paper_table.h)
// A run counts only when its summary.json says it finished: a half-written run is "incomplete".

#include <string>
#include <vector>

#include "experiments/scheduler.h"

namespace rlsf::experiments {

struct ResultCounts {
  int ok = 0, failed = 0, incomplete = 0;
  std::vector<std::string> failed_runs;
};

// outcomes: by run index (kFailed marks a run that failed in this invocation).
ResultCounts WriteResults(const RunContext& context, const std::vector<int>& outcomes);

// "mean ± std" (sample std, 4 significant digits), the value alone for one, "n/a" for none.
std::string MeanStd(const std::vector<double>& values);

}  // namespace rlsf::experiments
