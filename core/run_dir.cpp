#include "core/run_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <sstream>

#include "core/check.h"
#include "core/error.h"
#include "core/io.h"

namespace rlsf {
namespace fs = std::filesystem;
namespace {

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buffer[8];
          std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
          out += buffer;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

std::string ShortestDouble(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

// Splits a CSV line into cells (our files have no quoting).
std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

constexpr const char* kCheckpointPrefix = "iteration_";
constexpr const char* kCheckpointSuffix = ".ckpt";

}  // namespace

// ---- JsonObject.

JsonObject& JsonObject::Add(const std::string& key, double value) {
  entries_.emplace_back(key, std::isfinite(value) ? ShortestDouble(value) : "null");
  return *this;
}
JsonObject& JsonObject::Add(const std::string& key, std::int64_t value) {
  entries_.emplace_back(key, std::to_string(value));
  return *this;
}
JsonObject& JsonObject::Add(const std::string& key, const std::string& value) {
  entries_.emplace_back(key, JsonString(value));
  return *this;
}
JsonObject& JsonObject::Add(const std::string& key, bool value) {
  entries_.emplace_back(key, value ? "true" : "false");
  return *this;
}
JsonObject& JsonObject::Add(const std::string& key, const JsonObject& value) {
  object_entry_.push_back(static_cast<int>(entries_.size()));
  entries_.emplace_back(key, "");
  objects_.emplace_back(key, value);
  return *this;
}

std::string JsonObject::Dump(int indent) const { return Dump(indent, 0) + "\n"; }

std::string JsonObject::Dump(int indent, int depth) const {
  if (entries_.empty()) return "{}";
  const std::string pad(static_cast<std::size_t>(indent * (depth + 1)), ' ');
  const std::string close_pad(static_cast<std::size_t>(indent * depth), ' ');
  std::string out = "{\n";
  std::size_t next_object = 0;
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    out += pad + JsonString(entries_[i].first) + ": ";
    if (next_object < object_entry_.size() && object_entry_[next_object] == static_cast<int>(i)) {
      out += objects_[next_object].second.Dump(indent, depth + 1);
      ++next_object;
    } else {
      out += entries_[i].second;
    }
    out += i + 1 < entries_.size() ? ",\n" : "\n";
  }
  return out + close_pad + "}";
}

// ---- Metrics.

double MetricsRow::Get(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return values_[i];
  }
  RLSF_CHECK(false) << "no metrics column '" << name << "'";
  return 0.0;
}

std::string FormatCsvNumber(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == std::floor(value) && std::fabs(value) < 9007199254740992.0) {
    if (value == 0.0 && std::signbit(value)) return "-0";
    return std::to_string(static_cast<std::int64_t>(value));
  }
  return ShortestDouble(value);
}

MetricsLog MetricsLog::Create(const std::string& path) {
  if (fs::exists(path)) throw InputError(path, "exists", "a metrics file that does not exist yet");
  MetricsLog log;
  log.path_ = path;
  log.out_.open(path, std::ios::out | std::ios::trunc);
  if (!log.out_) throw InputError(path, "unwritable", "a writable metrics file");
  return log;
}

MetricsLog MetricsLog::Resume(const std::string& path, std::int64_t keep_rows) {
  RLSF_CHECK(keep_rows >= 0);
  MetricsLog log;
  log.path_ = path;
  std::vector<std::string> kept;
  {
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot be opened", "the metrics.csv of the run to resume");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::size_t start = 0;
    // Complete lines only (ending in '\n'): a torn last line from a crash is dropped.
    while (start < text.size() && static_cast<std::int64_t>(kept.size()) < keep_rows + 1) {
      const std::size_t end = text.find('\n', start);
      if (end == std::string::npos) break;
      kept.push_back(text.substr(start, end - start));
      start = end + 1;
    }
  }
  if (keep_rows > 0 || !kept.empty()) {
    if (kept.empty()) throw InputError(path, "empty", "a header line and the rows to resume");
    if (static_cast<std::int64_t>(kept.size()) < keep_rows + 1) {
      throw InputError(
          path, std::to_string(kept.size() - 1) + " complete rows",
          "at least " + std::to_string(keep_rows) + " rows (the iterations of the checkpoint)");
    }
    log.columns_ = SplitCsv(kept.front());
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    for (const std::string& line : kept) out << line << '\n';
  });
  log.rows_ = keep_rows;
  log.out_.open(path, std::ios::out | std::ios::app);
  if (!log.out_) throw InputError(path, "unwritable", "a writable metrics file");
  return log;
}

void MetricsLog::Append(const MetricsRow& row) {
  RLSF_CHECK(out_.is_open()) << "MetricsLog not opened";
  if (columns_.empty()) {
    columns_ = row.names();
    std::string header;
    for (std::size_t i = 0; i < columns_.size(); ++i) header += (i ? "," : "") + columns_[i];
    out_ << header << '\n';
  }
  if (row.names() != columns_) {
    // A run resumed by another version of rlsf whose metrics differ (or a programming error):
    // refused before anything is written, naming what differs.
    const auto missing_from = [](const std::vector<std::string>& names,
                                 const std::vector<std::string>& in) {
      std::vector<std::string> out;
      for (const std::string& n : names) {
        if (std::find(in.begin(), in.end(), n) == in.end()) out.push_back(n);
      }
      return out.empty() ? std::string("none") : JoinNames(out);
    };
    throw InputError(
        path_, "columns this version does not write: " + missing_from(columns_, row.names()),
        "the columns of this version's rows (new here: " + missing_from(row.names(), columns_) +
            "): a run started by another version of rlsf is resumed by that version, "
            "or run again from the start");
  }
  std::string line;
  for (std::size_t i = 0; i < row.values().size(); ++i) {
    if (i) line += ',';
    line += FormatCsvNumber(row.values()[i]);
  }
  line += '\n';
  out_.write(line.data(), static_cast<std::streamsize>(line.size()));  // one write: one row
  out_.flush();
  if (!out_) throw InputError(path_, "write failed", "a file system with room for the metrics");
  ++rows_;
}

// ---- RunLock.

RunLock RunLock::Acquire(const std::string& run_path, const std::string& field) {
  const std::string path = run_path + "/" + kFileName;
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw InputError(
        field, run_path,
        "a run folder whose lock file can be opened (" + path + ": " + std::strerror(errno) + ")");
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    char holder[32] = {};
    const ssize_t n = ::pread(fd, holder, sizeof(holder) - 1, 0);
    ::close(fd);
    std::string pid = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "unknown";
    while (!pid.empty() && (pid.back() == '\n' || pid.back() == ' ')) pid.pop_back();
    if (error == EWOULDBLOCK) {
      throw InputError(field, run_path,
                       "a run folder no other process is writing (process " + pid +
                           " holds it; wait for it to end or stop it)");
    }
    throw InputError(field, run_path,
                     std::string("a lockable run folder (") + std::strerror(error) + ")");
  }
  const std::string pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd, 0) != 0 ||
      ::pwrite(fd, pid.data(), pid.size(), 0) != static_cast<ssize_t>(pid.size())) {
    ::close(fd);
    throw InputError(field, run_path, "a run folder whose lock file can be written");
  }
  return RunLock(fd);
}

RunLock& RunLock::operator=(RunLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor releases the flock
}

// ---- RunDirectory.

RunDirectory RunDirectory::CreateNew(const std::string& path, const std::string& field) {
  if (path.empty()) throw InputError(field, "", "a folder for the run");
  std::error_code error;
  if (fs::exists(path, error)) {
    if (!fs::is_directory(path, error)) {
      throw InputError(field, path, "a path that does not exist yet (it is a file)");
    }
    // Empty but for the lock file of a run that died before writing anything.
    bool empty = true;
    for (const auto& entry : fs::directory_iterator(path, error)) {
      if (entry.path().filename() != RunLock::kFileName) empty = false;
    }
    if (!empty) {
      throw InputError(field, path,
                       "a folder that does not exist yet; it holds a run already: add --resume to "
                       "continue it, or choose another --out (nothing was overwritten)");
    }
  }
  fs::create_directories(path + "/checkpoints", error);
  if (error)
    throw InputError(field, path, "a folder that can be created (" + error.message() + ")");
  return RunDirectory(path);
}

RunDirectory RunDirectory::OpenExisting(const std::string& path, const std::string& field) {
  std::error_code error;
  if (!fs::is_directory(path, error)) {
    throw InputError(field, path, "the folder of an existing run (written by rlsf train)");
  }
  RunDirectory run(path);
  if (!fs::exists(run.config_path(), error)) {
    throw InputError(field, path, "a run folder holding config.yaml (written by rlsf train)");
  }
  VerifyFileChecksum(run.config_path(), {kRunConfigFormat});
  fs::create_directories(run.checkpoints_path(), error);
  return run;
}

std::string RunDirectory::CheckpointPath(std::int64_t iteration) const {
  char name[64];
  std::snprintf(name, sizeof(name), "%s%08lld%s", kCheckpointPrefix,
                static_cast<long long>(iteration), kCheckpointSuffix);
  return checkpoints_path() + "/" + name;
}

std::vector<std::int64_t> RunDirectory::CheckpointIterations() const {
  std::vector<std::int64_t> iterations;
  std::error_code error;
  if (!fs::is_directory(checkpoints_path(), error)) return iterations;
  const std::string prefix = kCheckpointPrefix, suffix = kCheckpointSuffix;
  for (const auto& entry : fs::directory_iterator(checkpoints_path(), error)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size() || name.rfind(prefix, 0) != 0 ||
        name.substr(name.size() - suffix.size()) != suffix) {
      continue;
    }
    const std::string digits =
        name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    std::int64_t iteration = 0;
    const auto result = std::from_chars(digits.data(), digits.data() + digits.size(), iteration);
    if (result.ec == std::errc() && result.ptr == digits.data() + digits.size()) {
      iterations.push_back(iteration);
    }
  }
  std::sort(iterations.begin(), iterations.end());
  return iterations;
}

std::optional<std::int64_t> RunDirectory::LatestCheckpointIteration() const {
  const auto iterations = CheckpointIterations();
  if (iterations.empty()) return std::nullopt;
  return iterations.back();
}

void RunDirectory::WriteCheckpoint(std::int64_t iteration,
                                   const std::function<void(std::ostream&)>& write,
                                   int keep) const {
  RLSF_CHECK(keep >= 1) << "keep " << keep;
  WriteFileAtomically(CheckpointPath(iteration), write);
  const auto iterations = CheckpointIterations();
  for (std::size_t i = 0; i + static_cast<std::size_t>(keep) < iterations.size(); ++i) {
    if (iterations[i] == iteration) continue;
    std::error_code ignored;
    fs::remove(CheckpointPath(iterations[i]), ignored);
  }
}

void RunDirectory::WriteConfig(const std::string& yaml) const {
  WriteFileWithChecksum(config_path(), kRunConfigFormat, [&](std::ostream& out) { out << yaml; });
}

void RunDirectory::WriteSummary(const JsonObject& summary) const {
  WriteFileWithChecksum(summary_path(), kRunSummaryFormat,
                        [&](std::ostream& out) { out << summary.Dump(); });
}

std::string RunDirectory::ReadConfig() const { return ReadTextFile(config_path()); }

}  // namespace rlsf
