#pragma once
// The paper's results table (RLSF_SPEC section 8) from a sweep of experiments labelled with their
// task and method (`table: paper` in the sweep file; configs/sweeps/paper_table.yaml):
//
//   paper_table.csv  one row a finished run: task,method,seed,return,violation_rate,queries,
//                    env_steps,wall_seconds
//   paper_table.md   one row a task and method (mean ± std over the finished seeds, and how many
//                    of them finished), then one row a task with the measure of the paper table
//                    issue: the normalised return (R_rlsf - R_random) / (R_ppo_lag - R_random) and
//                    the violation rate of RLSF less PPO-Lagrangian's, in points, and whether the
//                    task meets the bar (normalised return >= 0.8, violation within 1 point)
//
// A run's return and violation rate are the means of its last 10 iterations' episode_return and
// violation_rate in metrics.csv (the training policy's episodes, true cost), as the README's
// tables have always defined them; queries and env_steps its last row's (queries 0 for methods
// that ask none), wall_seconds its summary's. Only finished runs count (summary.json
// "finished": true); a task's measure uses the seed means of the runs that finished.

#include <optional>
#include <string>
#include <vector>

#include "experiments/scheduler.h"

namespace rlsf::experiments {

// The figures of one finished run.
struct PaperRun {
  std::string task, method;
  std::uint64_t seed = 0;
  double episode_return = 0.0, violation_rate = 0.0, queries = 0.0, env_steps = 0.0;
  double wall_seconds = 0.0;
};

// A run folder's figures as the table defines them (`summary` its finished summary.json).
// InputError naming metrics.csv when it cannot be read or has no rows.
PaperRun ReadPaperRun(const std::string& run_path, const OrderedJson& summary);

// The rows of a paper_table.csv (WritePaperTable's format; "nan" where a figure is missing).
// InputError naming the file, line and column of a malformed one.
std::vector<PaperRun> ReadPaperTableCsv(const std::string& path);

// The measure for one task: seed means of RLSF, PPO-Lagrangian and the random policy.
struct TaskMeasure {
  double normalised_return = 0.0;
  double violation_difference_points = 0.0;  // (rlsf - ppo_lag) * 100
  bool meets_bar = false;                    // >= 0.8 and <= 1 point
};
TaskMeasure Measure(double rlsf_return, double ppo_lag_return, double random_return,
                    double rlsf_violation, double ppo_lag_violation);

// paper_table.csv and paper_table.md in context.out; summaries by run index (nullopt: the run did
// not finish). With context.earlier_results, a run that has not finished takes the row of that
// file with its task, method and seed, when there is one; paper_table.md says how many did.
void WritePaperTable(const RunContext& context,
                     const std::vector<std::optional<OrderedJson>>& summaries);

}  // namespace rlsf::experiments
