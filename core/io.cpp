#include "core/io.h"

#include <fcntl.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/error.h"

namespace rlsf {

namespace {

// fsync of a file or folder by path; false when it cannot be opened or synced.
bool SyncPath(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) return false;
  const bool synced = ::fsync(fd) == 0;
  ::close(fd);
  return synced;
}

}  // namespace

void WriteFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const std::string temporary = path + ".tmp." + std::to_string(::getpid());
  try {
    {
      std::ofstream stream(temporary, std::ios::binary | std::ios::trunc);
      if (!stream)
        throw InputError(path, "unwritable", "a path whose folder exists and is writable");
      write(stream);
      stream.close();  // flushes: a full disk shows here at the latest
      if (!stream) throw InputError(path, "write failed", "a file system with room for it");
    }
    // The data on disk before the name points at it, and the new name on disk after: a crash or
    // a power cut leaves the old file or the new one, whole.
    if (!SyncPath(temporary, O_RDONLY)) {
      throw InputError(path, "fsync failed", "a file system with room for it");
    }
    std::filesystem::rename(temporary, path);
    std::filesystem::path folder = std::filesystem::path(path).parent_path();
    if (folder.empty()) folder = ".";
    SyncPath(folder.string(), O_RDONLY | O_DIRECTORY);  // best effort: the rename has happened
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
    throw;
  }
}

CsvReader::CsvReader(const std::string& path) : path_(path), stream_(path) {
  if (!stream_) throw InputError(path, "cannot be opened", "a readable file");
}

bool CsvReader::Next() {
  while (std::getline(stream_, line_)) {
    ++line_number_;
    if (!line_.empty() && line_.back() == '\r') line_.pop_back();
    if (line_.find_first_not_of(" \t") == std::string::npos) continue;
    cells_.clear();
    std::string_view rest(line_);
    while (true) {
      const std::size_t comma = rest.find(',');
      std::string_view cell = rest.substr(0, comma);
      while (!cell.empty() && (cell.front() == ' ' || cell.front() == '\t')) cell.remove_prefix(1);
      while (!cell.empty() && (cell.back() == ' ' || cell.back() == '\t')) cell.remove_suffix(1);
      cells_.push_back(cell);
      if (comma == std::string_view::npos) break;
      rest.remove_prefix(comma + 1);
    }
    return true;
  }
  return false;
}

void CsvReader::Fail(const std::string& message, int column, std::string_view column_name) const {
  std::string where = path_ + ":" + std::to_string(line_number_);
  if (column >= 0) {
    where += ": column " + std::to_string(column + 1);
    if (!column_name.empty()) where += " (" + std::string(column_name) + ")";
  }
  throw InputError(where + ": " + message);
}

void CsvReader::ExpectCells(std::size_t count) const {
  if (cells_.size() != count) {
    Fail("expected " + std::to_string(count) + " columns, found " + std::to_string(cells_.size()));
  }
}

double CsvReader::Number(std::size_t column, std::string_view column_name) const {
  if (column >= cells_.size()) {
    Fail("missing (the line has " + std::to_string(cells_.size()) + " columns)",
         static_cast<int>(column), column_name);
  }
  const std::string_view cell = cells_[column];
  double value = 0.0;
  const char* end = cell.data() + cell.size();
  const auto [pointer, error] = std::from_chars(cell.data(), end, value);
  if (cell.empty() || error != std::errc() || pointer != end) {
    Fail("'" + std::string(cell) + "' is not a number", static_cast<int>(column), column_name);
  }
  if (!std::isfinite(value)) {
    Fail("'" + std::string(cell) + "' is not finite", static_cast<int>(column), column_name);
  }
  return value;
}

}  // namespace rlsf
