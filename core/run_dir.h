#pragma once
// The run directory of DESIGN.md ("A run on disk"):
//
//   runs/NAME/
//     config.yaml          the resolved configuration (every key, defaults spelt out)
//     metrics.csv          one row an iteration, appended and flushed row by row
//     summary.json         the final figures, written atomically at the end (and on interrupt)
//     checkpoints/         iteration_00000042.ckpt: everything needed to resume exactly
//
// Nothing is ever half-written: config.yaml, summary.json and checkpoints go through a temporary
// file and a rename; a crash loses at most the metrics row being written. A new run refuses a
// path that already holds anything (never overwrites a run); resuming truncates metrics.csv back
// to the rows of the checkpoint it resumes from, so the rows after it are written once again.
// A training holds the folder's RunLock: a second writer is refused while the first runs.

#include <cstdint>
#include <fstream>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "core/io.h"

namespace rlsf {

// A JSON object with keys in insertion order: numbers (non-finite ones become null), integers,
// strings, booleans and nested objects. Enough for summary.json without a JSON library in core.
class JsonObject {
 public:
  JsonObject& Add(const std::string& key, double value);
  JsonObject& Add(const std::string& key, std::int64_t value);
  JsonObject& Add(const std::string& key, int value) {
    return Add(key, static_cast<std::int64_t>(value));
  }
  JsonObject& Add(const std::string& key, const std::string& value);
  JsonObject& Add(const std::string& key, const char* value) {
    return Add(key, std::string(value));
  }
  JsonObject& Add(const std::string& key, bool value);
  JsonObject& Add(const std::string& key, const JsonObject& value);
  std::string Dump(int indent = 2) const;

 private:
  std::string Dump(int indent, int depth) const;
  std::vector<std::pair<std::string, std::string>> entries_;  // key, JSON text of the value
  std::vector<std::pair<std::string, JsonObject>> objects_;   // nested, by entry index below
  std::vector<int> object_entry_;                             // entries_ index of each object
};

// One metrics.csv row: named numbers in column order.
class MetricsRow {
 public:
  MetricsRow& Add(std::string name, double value) {
    names_.push_back(std::move(name));
    values_.push_back(value);
    return *this;
  }
  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& values() const { return values_; }
  // The value of column `name` (aborts when absent: a programming error).
  double Get(const std::string& name) const;

 private:
  std::vector<std::string> names_;
  std::vector<double> values_;
};

// A number as metrics.csv writes it: integers without a fraction, other values in the shortest
// text that reads back to the same double, "nan" / "inf" / "-inf".
std::string FormatCsvNumber(double value);

// metrics.csv: the header comes from the first row; every later row must have the same columns.
class MetricsLog {
 public:
  MetricsLog() = default;
  // A new file at `path` (it must not exist).
  static MetricsLog Create(const std::string& path);
  // Continues `path` after its first `keep_rows` data rows: later rows (and a torn last line) are
  // dropped, atomically, before anything is appended. Throws InputError when the file holds fewer
  // complete rows than that.
  static MetricsLog Resume(const std::string& path, std::int64_t keep_rows);

  // Appends one row and flushes it.
  void Append(const MetricsRow& row);
  std::int64_t rows() const { return rows_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  std::string path_;
  std::vector<std::string> columns_;  // empty until the header is known
  std::int64_t rows_ = 0;
  std::ofstream out_;
};

class RunDirectory {
 public:
  // A new run at `path`: refused (InputError naming `field`) when the path exists and is anything
  // but an empty folder; creates the folder and checkpoints/.
  static RunDirectory CreateNew(const std::string& path, const std::string& field = "--out");
  // An existing run (resume, eval): the folder must hold config.yaml.
  static RunDirectory OpenExisting(const std::string& path, const std::string& field = "--run");

  const std::string& path() const { return path_; }
  std::string config_path() const { return path_ + "/config.yaml"; }
  std::string metrics_path() const { return path_ + "/metrics.csv"; }
  std::string summary_path() const { return path_ + "/summary.json"; }
  std::string checkpoints_path() const { return path_ + "/checkpoints"; }
  std::string CheckpointPath(std::int64_t iteration) const;

  // The iterations that have a checkpoint, ascending.
  std::vector<std::int64_t> CheckpointIterations() const;
  std::optional<std::int64_t> LatestCheckpointIteration() const;

  // Writes checkpoints/iteration_N.ckpt atomically, then removes all but the newest `keep` (>= 1).
  void WriteCheckpoint(std::int64_t iteration, const std::function<void(std::ostream&)>& write,
                       int keep) const;
  void WriteConfig(const std::string& yaml) const;
  void WriteSummary(const JsonObject& summary) const;
  std::string ReadConfig() const;

 private:
  explicit RunDirectory(std::string path) : path_(std::move(path)) {}
  std::string path_;
};

// One writer per run folder: an exclusive OS lock (flock) on `<run>/.lock`, held while the object
// lives and released by the kernel when the process dies (a kill -9 leaves no stale lock). The
// file holds the holder's process id, for the error a second writer gets.
class RunLock {
 public:
  static constexpr const char* kFileName = ".lock";
  // InputError naming `field` and the holder's process id when another process holds the lock,
  // or when the lock file cannot be opened.
  static RunLock Acquire(const std::string& run_path, const std::string& field = "--out");
  RunLock(RunLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  RunLock& operator=(RunLock&& other) noexcept;
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;
  ~RunLock();

 private:
  explicit RunLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

}  // namespace rlsf
