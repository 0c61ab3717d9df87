#pragma once
// File helpers shared by every command that reads or writes user files: atomic writes (nothing
// half-written on failure) and a CSV reader whose errors name the file, the line and the column.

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
