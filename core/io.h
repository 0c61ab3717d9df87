#pragma once
// File helpers shared by every command that reads or writes user files: atomic writes (nothing
// half-written on failure), checksum files for what the library reads back, and a CSV reader whose
// errors name the file, the line and the column.

#include <fstream>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace rlsf {

// Writes through `write` into a temporary file beside `path`, fsyncs it, renames it over `path`
// and fsyncs the folder. On any exception (a full disk among them: InputError naming `path`) the
// temporary file is removed, `path` is left as it was, and the exception propagates.
void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write);

// The whole content of a file; InputError when it cannot be read.
std::string ReadTextFile(const std::string& path);

// A text file the library writes and later reads back (feedback and query files, a run's
// config.yaml and summary.json, a sweep's sweep.json) proves its integrity with a checksum file
// beside it, PATH.sum, and stays a plain file for people and their tools:
//   rlsf-checksum 1
//   format feedback-csv 1
//   bytes 48213
//   fnv1a64 9c1f0e4b7a2d3e61
// A file without PATH.sum is taken as made by hand and read as it is (deleting PATH.sum is how a
// deliberate edit is accepted).
struct FileFormat {
  std::string name;  // "feedback-csv"
  int version = 1;   // the version this build writes, and the newest it reads
};
std::string ChecksumPath(const std::string& path);  // PATH.sum

// The formats written with a checksum file (one list, so that every module names them alike).
inline const FileFormat kFeedbackFileFormat{"feedback-csv", 1};  // cost_learning/feedback.h
inline const FileFormat kQueryFileFormat{"query-csv", 1};        // cost_learning/evaluators.h
inline const FileFormat kLabelFileFormat{"labels-csv", 1};       // web/label_queue.h
inline const FileFormat kRunConfigFormat{"run-config", 1};       // a run's config.yaml
inline const FileFormat kRunSummaryFormat{"run-summary", 1};     // a run's summary.json
inline const FileFormat kSweepConfigFormat{"sweep-config", 1};   // a sweep's sweep.json

// WriteFileAtomically, then PATH.sum (also atomically). The old PATH.sum is removed first, so a
// crash in between leaves the new file without a checksum (read as hand-made), never beside a
// stale one.
void WriteFileWithChecksum(const std::string& path, const FileFormat& format,
                           const std::function<void(std::ostream&)>& write);

// Checks `path` against PATH.sum when there is one, before anything is parsed or written; returns
// whether it was checked. `formats`: the formats the caller reads. A file of a format in `edited`
// (one people are meant to edit, as a query file whose label column they fill in) is read as it
// is. Throws InputError naming the file and what is wrong: truncated or changed since it was
// written, a file of another format, a newer format version than the caller reads, or a garbled
// PATH.sum.
bool VerifyFileChecksum(const std::string& path, const std::vector<FileFormat>& formats,
                        const std::vector<std::string>& edited = {});

// Reads a comma-separated file line by line (no quoting: our files hold numbers and identifiers).
class CsvReader {
 public:
  explicit CsvReader(const std::string& path);  // throws InputError if it cannot be opened

  // The next non-empty line split into cells; false at the end of the file.
  bool Next();
  const std::vector<std::string_view>& cells() const { return cells_; }
  int line_number() const { return line_number_; }
  const std::string& path() const { return path_; }

  // Cell `column` (0-based) as a finite number; throws InputError "path:line: column N (name): ..."
  double Number(std::size_t column, std::string_view column_name = "") const;
  // Throws unless the line has exactly `count` cells.
  void ExpectCells(std::size_t count) const;
  // An InputError located at the current line (and column when >= 0).
  [[noreturn]] void Fail(const std::string& message, int column = -1,
                         std::string_view column_name = "") const;

 private:
  std::string path_;
  std::ifstream stream_;
  std::string line_;
  std::vector<std::string_view> cells_;
  int line_number_ = 0;
};

}  // namespace rlsf
