#include "core/io.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "core/serialize.h"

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

std::string ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be opened", "a readable file");
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

namespace {

constexpr const char* kChecksumHeader = "rlsf-checksum 1";

std::string ChecksumText(const FileFormat& format, const std::string& content) {
  char hash[17];
  std::snprintf(hash, sizeof(hash), "%016llx",
                static_cast<unsigned long long>(Fnv1a64(content.data(), content.size())));
  return std::string(kChecksumHeader) + "\nformat " + format.name + " " +
         std::to_string(format.version) + "\nbytes " + std::to_string(content.size()) +
         "\nfnv1a64 " + hash + "\n";
}

}  // namespace

std::string ChecksumPath(const std::string& path) { return path + ".sum"; }

void WriteFileWithChecksum(const std::string& path, const FileFormat& format,
                           const std::function<void(std::ostream&)>& write) {
  std::ostringstream content;  // written once, hashed from memory rather than read back
  write(content);
  const std::string bytes = content.str();
  std::error_code ignored;
  std::filesystem::remove(ChecksumPath(path), ignored);
  WriteFileAtomically(path, [&](std::ostream& out) { out << bytes; });
  const std::string checksum = ChecksumText(format, bytes);
  WriteFileAtomically(ChecksumPath(path), [&](std::ostream& out) { out << checksum; });
}

bool VerifyFileChecksum(const std::string& path, const std::vector<FileFormat>& formats,
                        const std::vector<std::string>& edited) {
  const std::string sum_path = ChecksumPath(path);
  std::error_code error;
  if (!std::filesystem::exists(sum_path, error)) return false;
  const std::string sum = ReadTextFile(sum_path);
  // The checksum file itself: four lines in a fixed shape, or it is not ours.
  std::istringstream lines(sum);
  std::string header, format_word, name, bytes_word, hash_word, hash;
  long long version = -1, bytes = -1;
  std::getline(lines, header);
  lines >> format_word >> name >> version >> bytes_word >> bytes >> hash_word >> hash;
  if (header != kChecksumHeader || format_word != "format" || bytes_word != "bytes" ||
      hash_word != "fnv1a64" || !lines || version < 1 || bytes < 0 || hash.size() != 16) {
    throw InputError(sum_path, "not a checksum file this build reads",
                     std::string("'") + kChecksumHeader +
                         "' then lines format, bytes and fnv1a64 (delete it to read " + path +
                         " as a hand-made file)");
  }
  if (std::find(edited.begin(), edited.end(), name) != edited.end()) return false;
  const auto format = std::find_if(formats.begin(), formats.end(),
                                   [&](const FileFormat& f) { return f.name == name; });
  if (format == formats.end()) {
    std::string expected;
    for (const FileFormat& f : formats) expected += (expected.empty() ? "a " : " or a ") + f.name;
    throw InputError(path, "a " + name + " file (says " + sum_path + ")", expected + " file");
  }
  if (version > format->version) {
    throw InputError(
        path, "format " + name + " version " + std::to_string(version) + " (says " + sum_path + ")",
        "version " + std::to_string(format->version) +
            " or older: it was written by a newer rlsf; read it with that one");
  }
  const std::string content = ReadTextFile(path);
  const std::string what_to_do = "; restore it, write it again, or delete " + sum_path +
                                 " to accept it as it is (nothing was changed)";
  if (static_cast<long long>(content.size()) < bytes) {
    throw InputError(path + ": truncated since rlsf wrote it (" + std::to_string(content.size()) +
                     " bytes where " + sum_path + " records " + std::to_string(bytes) + ")" +
                     what_to_do);
  }
  if (ChecksumText(FileFormat{name, static_cast<int>(version)}, content) != sum) {
    throw InputError(path + ": changed since rlsf wrote it (its content does not match " +
                     sum_path + ")" + what_to_do);
  }
  return true;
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
