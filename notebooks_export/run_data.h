#pragma once
// What `rlsf train` and `rlsf sweep` leave on disk, read back for notebooks and plots:
//
//   run folder    config.yaml (the resolved config), metrics.csv (a header, then one row an
//                 iteration; cells may be nan), summary.json (the final figures; absent while a
//                 run is unfinished)
//   sweep folder  results.csv: run,status,seed,<grid keys>,<numeric summary keys>, one row a run,
//                 `run` the run's folder relative to the sweep folder, status ok, failed or
//                 incomplete; a cell with a comma or a quote is quoted ("runs/a=1,b=2/seed_1").
//                 Grid keys are the dotted columns after seed (and algorithm, preset, threads)
//
// Every error is an InputError naming the folder or file (and line, column) and what was expected.

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rlsf::notebooks_export {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Numeric columns of a CSV file: `nan`, `inf` and empty cells are kept as NaN / inf.
struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> values;  // (columns) x (rows)

  std::size_t rows() const { return values.empty() ? 0 : values.front().size(); }
  // The column named `name`; nullptr when the table has none.
  const std::vector<double>* Find(std::string_view name) const;
};

// The few keys of config.yaml that notebooks need.
struct RunConfig {
  std::string algorithm;  // "" when absent
  std::string env_name;
  std::string seed;
  double cost_limit = kNaN;
  std::optional<double> threshold_bonus;  // constraint.threshold_bonus (RLSF runs)
  std::string classifier_solver;          // classifier.solver (RLSF runs)
  std::string update_solver;              // update.solver
  // Every "key=value" of the file but seed, one a line: runs that differ only in their seed share
  // it.
  std::string identity_without_seed;
};

// summary.json: its numbers (null -> NaN, booleans -> 0 / 1) in file order.
struct RunSummary {
  bool present = false;
  bool finished = false;
  std::vector<std::pair<std::string, double>> numbers;

  std::optional<double> Find(std::string_view name) const;
};

struct RunData {
  std::string path;  // the folder as given, lexically normalised
  std::string name;  // the folder's own name
  RunConfig config;
  Table metrics;
  RunSummary summary;
  bool torn_last_row = false;  // metrics.csv ended in an incomplete line (skipped)

  // The final value of `key`: summary.json's number when it has one, else the last metrics row's
  // (an unfinished run); NaN when neither has it.
  double Final(std::string_view key) const;
};

struct SweepRow {
  std::string run;  // the run folder, relative to the sweep folder
  std::string status;
  std::string seed;
  std::vector<std::string> grid_values;  // (grid keys), as written
  std::vector<double> values;            // (value columns)
  int line = 0;                          // in results.csv
  bool ok() const { return status == "ok"; }
};

struct SweepData {
  std::string path;
  std::string name;
  std::vector<std::string> grid_keys;      // the config keys the sweep varies, in column order
  std::vector<std::string> value_columns;  // the numeric summary keys
  std::vector<SweepRow> rows;
  std::vector<RunData> runs;         // the run folder of every ok row
  std::vector<std::size_t> run_row;  // runs[i] is the folder of rows[run_row[i]]

  std::optional<std::size_t> GridKeyIndex(std::string_view key) const;
  std::optional<std::size_t> ValueIndex(std::string_view column) const;
};

// The rows of one combination of grid values (every seed of it).
struct GridCell {
  std::vector<std::string> grid_values;
  std::vector<std::size_t> ok_rows;  // indices into SweepData::rows
  int not_ok = 0;                    // failed or incomplete
};

// The cells in the order of their first row.
std::vector<GridCell> GroupByCell(const SweepData& sweep);

// Mean and sample standard deviation of the finite values; std is NaN below two values.
struct Stats {
  double mean = kNaN;
  double std = kNaN;
  int count = 0;
};
Stats Summarize(const std::vector<double>& values);

enum class FolderKind { kRun, kSweep, kNeither, kMissing };
// A run holds config.yaml or metrics.csv, a sweep holds results.csv.
FolderKind Classify(const std::string& path);

// `field` names where the path came from in error messages ("--runs").
RunData ReadRun(const std::string& path, const std::string& field = "--runs");
// Reads results.csv and the folder of every ok row.
SweepData ReadSweep(const std::string& path, const std::string& field = "--runs");

// A CSV cell as a number: "nan", "inf" and "" are accepted (NaN for the empty cell), as are
// "true" / "false" (1 / 0); false for anything else.
bool ParseCell(std::string_view cell, double* value);

}  // namespace rlsf::notebooks_export
