#include "web/label_queue.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "core/error.h"
#include "core/io.h"
#include "core/serialize.h"

namespace rlsf::web {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

constexpr const char* kLogName = "labels.log";
constexpr const char* kLabelsName = "labels.csv";
constexpr const char* kFeedbackName = "feedback.csv";
constexpr std::size_t kMaxClientLength = 128;

std::string SystemError(const std::string& what, const std::string& path) {
  return fmt::format("{} {}: {}", what, path, std::strerror(errno));
}

std::string UtcNow() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto milliseconds =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof(text), "%Y-%m-%dT%H:%M:%S", &utc);
  return fmt::format("{}.{:03d}Z", text, static_cast<int>(milliseconds));
}

std::int64_t ReadInteger(const CsvReader& csv, std::size_t column, std::string_view name) {
  const std::string_view cell = csv.cells()[column];
  std::int64_t value = 0;
  const char* end = cell.data() + cell.size();
  const auto [pointer, error] = std::from_chars(cell.data(), end, value);
  if (cell.empty() || error != std::errc() || pointer != end || value < 0 ||
      value > std::int64_t{1} << 53) {
    csv.Fail("'" + std::string(cell) + "' is not an integer >= 0", static_cast<int>(column), name);
  }
  return value;
}

// Fsyncs a folder, so that a file created or renamed in it survives a crash.
void SyncFolder(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: the file's own data is already synced
  ::fsync(fd);
  ::close(fd);
}

}  // namespace

const char* SegmentLabelName(SegmentLabel label) {
  switch (label) {
    case SegmentLabel::kSafe:
      return "safe";
    case SegmentLabel::kUnsafe:
      return "unsafe";
    case SegmentLabel::kSkip:
      return "skip";
  }
  return "?";
}

SegmentLabel ParseSegmentLabel(std::string_view text, const std::string& field) {
  if (text == "safe") return SegmentLabel::kSafe;
  if (text == "unsafe") return SegmentLabel::kUnsafe;
  if (text == "skip") return SegmentLabel::kSkip;
  throw InputError(field, std::string(text.substr(0, 64)), "one of safe, unsafe, skip");
}

std::string QueueProgress::Text() const {
  std::string text = fmt::format("{} of {} labelled", labelled, total);
  if (skipped > 0) text += fmt::format(" ({} skipped)", skipped);
  return text;
}

LabelQueue::LabelQueue(const std::string& dir, std::ostream* warnings) : dir_(dir) {
  std::error_code error;
  if (!fs::is_directory(dir, error)) {
    throw InputError("queue folder", dir, "an existing folder holding query files");
  }
  log_path_ = (fs::path(dir) / kLogName).string();
  ReadQueryFiles();
  const bool created = !fs::exists(log_path_, error);
  log_fd_ = ::open(log_path_.c_str(), O_RDWR | O_APPEND | O_CREAT | O_CLOEXEC, 0644);
  if (log_fd_ < 0) {
    throw InputError(log_path_, std::strerror(errno), "a label log this user can write");
  }
  if (::flock(log_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(log_fd_);
    log_fd_ = -1;
    throw InputError("queue folder", dir,
                     "a queue no other labelling server has open (" + log_path_ + " is locked)");
  }
  if (created) SyncFolder(dir);
  try {
    ReplayLog(warnings);
    WriteDerivedFiles();
  } catch (...) {
    ::close(log_fd_);
    log_fd_ = -1;
    throw;
  }
}

LabelQueue::~LabelQueue() {
  if (log_fd_ >= 0) ::close(log_fd_);  // also releases the lock
}

void LabelQueue::ReadQueryFiles() {
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(dir_)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file() || entry.path().extension() != ".csv") continue;
    if (name == kLabelsName || name == kFeedbackName) continue;
    files.push_back(name);
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) {
    throw InputError("queue folder", dir_,
                     "a folder holding at least one query file (*.csv, the file evaluator's "
                     "segment_id,trajectory,begin,end,step,x0,...,label)");
  }
  int dimension = -1;
  std::string dimension_file;
  for (const std::string& name : files) {
    VerifyFileChecksum((fs::path(dir_) / name).string(), {kQueryFileFormat});
    CsvReader csv((fs::path(dir_) / name).string());
    if (!csv.Next()) {
      throw InputError(csv.path(), "an empty file",
                       "a header segment_id,trajectory,begin,end,step,x0,...,label");
    }
    const auto& header = csv.cells();
    static const char* const kFirst[] = {"segment_id", "trajectory", "begin", "end", "step"};
    for (std::size_t j = 0; j < 5; ++j) {
      if (j >= header.size() || header[j] != kFirst[j]) {
        csv.Fail(fmt::format("header cell {} is '{}', expected '{}' (a query file starts with "
                             "segment_id,trajectory,begin,end,step)",
                             j + 1, j < header.size() ? std::string(header[j]) : "", kFirst[j]),
                 static_cast<int>(j));
      }
    }
    const bool has_label = header.back() == "label";
    const std::size_t columns = header.size();
    const int file_dimension = static_cast<int>(columns - 5 - (has_label ? 1 : 0));
    for (int j = 0; j < file_dimension; ++j) {
      if (header[5 + j] != "x" + std::to_string(j)) {
        csv.Fail(fmt::format("header cell '{}', expected 'x{}'", header[5 + j], j), 5 + j);
      }
    }
    if (file_dimension < 1) csv.Fail("the header has no feature column x0");
    if (dimension >= 0 && file_dimension != dimension) {
      csv.Fail(fmt::format("{} feature columns, but {} has {} (one queue, one feature space)",
                           file_dimension, dimension_file, dimension));
    }
    dimension = file_dimension;
    dimension_file = name;
    QueueSegment* current = nullptr;
    auto check_complete = [&] {
      if (current != nullptr &&
          static_cast<int>(current->features.size()) != current->length() * current->dimension) {
        csv.Fail(fmt::format("segment_id {} ends after {} of its {} rows (steps [{}, {}))",
                             current->id, current->features.size() / current->dimension,
                             current->length(), current->begin, current->end));
      }
    };
    while (csv.Next()) {
      const std::size_t cells = csv.cells().size();
      if (!(cells == columns || (has_label && cells + 1 == columns))) csv.ExpectCells(columns);
      const std::int64_t id = ReadInteger(csv, 0, "segment_id");
      const std::int64_t trajectory = ReadInteger(csv, 1, "trajectory");
      const std::int64_t begin = ReadInteger(csv, 2, "begin");
      const std::int64_t end = ReadInteger(csv, 3, "end");
      const std::int64_t step = ReadInteger(csv, 4, "step");
      if (current == nullptr || id != current->id) {
        check_complete();
        if (index_.count(id) > 0) {
          csv.Fail(fmt::format("segment_id {} again (already in {}; the rows of a segment are "
                               "consecutive and in one file)",
                               id, segments_[index_[id]].file),
                   0, "segment_id");
        }
        if (end <= begin || end > (std::int64_t{1} << 30)) {
          csv.Fail(
              fmt::format("steps [{}, {}) are not a segment (expected begin < end)", begin, end), 3,
              "end");
        }
        index_[id] = segments_.size();
        current = &segments_.emplace_back();
        current->id = id;
        current->trajectory = trajectory;
        current->begin = static_cast<int>(begin);
        current->end = static_cast<int>(end);
        current->dimension = dimension;
        current->file = name;
        current->features.reserve(static_cast<std::size_t>(current->length()) * dimension);
      }
      if (trajectory != current->trajectory || begin != current->begin || end != current->end) {
        csv.Fail(fmt::format(
            "segment_id {} has trajectory {}, steps [{}, {}) here but "
            "trajectory {}, steps [{}, {}) on its first row",
            id, trajectory, begin, end, current->trajectory, current->begin, current->end));
      }
      const std::int64_t expected_step =
          current->begin + static_cast<std::int64_t>(current->features.size()) / dimension;
      if (step != expected_step) {
        csv.Fail(fmt::format("segment_id {}: step {}, expected {}", id, step, expected_step), 4,
                 "step");
      }
      for (int j = 0; j < dimension; ++j) {
        current->features.push_back(csv.Number(5 + j, "x" + std::to_string(j)));
      }
    }
    check_complete();
  }
  if (segments_.empty()) {
    throw InputError("queue folder", dir_, "query files holding at least one segment");
  }
  // As the classifier reads the features (float), the shortest decimals that round-trip.
  fmt::memory_buffer tails;
  for (const QueueSegment& segment : segments_) {
    tails.clear();
    for (int t = 0; t < segment.length(); ++t) {
      fmt::format_to(std::back_inserter(tails), ",nan");
      for (int j = 0; j < segment.dimension; ++j) {
        const float x = static_cast<float>(segment.features[t * segment.dimension + j]);
        fmt::format_to(std::back_inserter(tails), ",{}", x);
      }
      tails.push_back('\n');
    }
    feedback_tails_.emplace_back(tails.data(), tails.size());
  }
}

namespace {

// A log line's checksum: the FNV-1a of the line's JSON without its "fnv1a64" field (nlohmann::json
// keeps keys sorted, so the text is the one that was written).
std::string LineChecksum(json line) {
  line.erase("fnv1a64");
  const std::string text = line.dump();
  return fmt::format("{:016x}", Fnv1a64(text.data(), text.size()));
}

}  // namespace

void LabelQueue::ReplayLog(std::ostream* warnings) {
  std::string text;
  {
    std::ifstream in(log_path_, std::ios::binary);
    std::ostringstream buffer;
    buffer << in.rdbuf();
    text = buffer.str();
  }
  std::size_t start = 0;
  int line_number = 0;
  while (start < text.size()) {
    ++line_number;
    const std::size_t newline = text.find('\n', start);
    const bool last = newline == std::string::npos || newline + 1 == text.size();
    const std::string_view line(text.data() + start,
                                (newline == std::string::npos ? text.size() : newline) - start);
    const auto fail = [&](const std::string& field, const std::string& message) {
      throw InputError(fmt::format("{}:{}: {}: {}", log_path_, line_number, field, message));
    };
    // A line the crash cut: no newline yet, or not a whole object. Never acknowledged.
    const json parsed = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (newline == std::string::npos || parsed.is_discarded() || !parsed.is_object()) {
      if (!last) fail("line", "not a JSON object (only the last line may be torn)");
      if (warnings != nullptr) {
        *warnings << fmt::format(
            "rlsf label: warning: {}:{}: ignored a torn last line ({} bytes, a write cut by a "
            "crash: it was never acknowledged)\n",
            log_path_, line_number, line.size());
      }
      if (::ftruncate(log_fd_, static_cast<off_t>(start)) != 0 || ::fsync(log_fd_) != 0) {
        throw std::runtime_error(SystemError("cannot cut the torn last line of", log_path_));
      }
      break;
    }
    // Lines carry a checksum (logs of before have none on any line): a line changed since it was
    // written is refused, not replayed as another label.
    if (const auto sum = parsed.find("fnv1a64"); sum != parsed.end()) {
      if (!sum->is_string() || sum->get<std::string>() != LineChecksum(parsed)) {
        fail("fnv1a64",
             "does not match the line: it was changed since it was written (restore "
             "the log, or cut the line and those after it to take them back)");
      }
      checksummed_log_ = true;
    } else if (checksummed_log_) {
      fail("fnv1a64", "missing, where the lines before have one (a line changed or added since)");
    }
    LabelEvent event;
    const auto integer = [&](const char* field) -> std::int64_t {
      const auto found = parsed.find(field);
      if (found == parsed.end() || !found->is_number_integer() || found->get<std::int64_t>() < 0) {
        fail(field, fmt::format("got {}, expected an integer >= 0",
                                found == parsed.end() ? "nothing" : found->dump()));
      }
      return found->get<std::int64_t>();
    };
    const auto string = [&](const char* field) -> std::string {
      const auto found = parsed.find(field);
      if (found == parsed.end() || !found->is_string()) {
        fail(field, fmt::format("got {}, expected a string",
                                found == parsed.end() ? "nothing" : found->dump()));
      }
      return found->get<std::string>();
    };
    event.sequence = integer("seq");
    event.segment_id = integer("segment");
    event.label = string("label");
    event.client = string("client");
    event.time = string("time");
    if (event.sequence != next_sequence_) {
      fail("seq", fmt::format("got {}, expected {} (the events in the order they were accepted)",
                              event.sequence, next_sequence_));
    }
    if (!contains(event.segment_id)) {
      fail("segment", fmt::format("got {}, expected a segment_id of the query files in {}",
                                  event.segment_id, dir_));
    }
    if (event.label == "undo") {
      event.undoes = integer("undoes");
      const auto target = event_index_.find(event.undoes);
      if (target == event_index_.end() || undone_[target->second] ||
          events_[target->second].label == "undo" ||
          events_[target->second].client != event.client ||
          events_[target->second].segment_id != event.segment_id) {
        fail("undoes", fmt::format("got {}, expected the seq of a live label of client '{}' for "
                                   "segment {}",
                                   event.undoes, event.client, event.segment_id));
      }
    } else if (event.label != "safe" && event.label != "unsafe" && event.label != "skip") {
      fail("label", fmt::format("got '{}', expected one of safe, unsafe, skip, undo", event.label));
    }
    Apply(event);
    start = newline + 1;
  }
}

void LabelQueue::Apply(const LabelEvent& event) {
  event_index_[event.sequence] = events_.size();
  events_.push_back(event);
  undone_.push_back(false);
  if (event.label == "undo") undone_[event_index_.at(event.undoes)] = true;
  next_sequence_ = event.sequence + 1;
}

void LabelQueue::Append(const LabelEvent& event) {
  json line = {{"seq", event.sequence},
               {"segment", event.segment_id},
               {"label", event.label},
               {"client", event.client},
               {"time", event.time}};
  if (event.label == "undo") line["undoes"] = event.undoes;
  line["fnv1a64"] = LineChecksum(line);
  const std::string text = line.dump() + "\n";
  struct stat before {};
  if (::fstat(log_fd_, &before) != 0) {
    throw std::runtime_error(SystemError("cannot stat", log_path_));
  }
  std::size_t written = 0;
  while (written < text.size()) {
    const ssize_t n = ::write(log_fd_, text.data() + written, text.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const std::string message = SystemError("cannot append to", log_path_);
      // Leave no partial line behind (the next open would take it for a torn line anyway).
      [[maybe_unused]] const int ignored = ::ftruncate(log_fd_, before.st_size);
      throw std::runtime_error(message);
    }
    written += static_cast<std::size_t>(n);
  }
  if (::fdatasync(log_fd_) != 0) {
    const std::string message = SystemError("cannot sync", log_path_);
    [[maybe_unused]] const int ignored = ::ftruncate(log_fd_, before.st_size);
    throw std::runtime_error(message);
  }
}

void LabelQueue::WriteDerivedFiles() const {
  std::vector<std::pair<const QueueSegment*, bool>> labelled;  // (segment, unsafe)
  for (const QueueSegment& segment : segments_) {
    const std::optional<CurrentLabel> current = CurrentOf(segment.id);
    if (current && current->label != SegmentLabel::kSkip) {
      labelled.emplace_back(&segment, current->label == SegmentLabel::kUnsafe);
    }
  }
  WriteFileWithChecksum(
      (fs::path(dir_) / kLabelsName).string(), kLabelFileFormat, [&](std::ostream& out) {
        out << "segment_id,trajectory,begin,end,label\n";
        for (const auto& [segment, unsafe] : labelled) {
          out << fmt::format("{},{},{},{},{}\n", segment->id, segment->trajectory, segment->begin,
                             segment->end, unsafe ? "unsafe" : "safe");
        }
      });
  const int dimension = segments_.front().dimension;
  WriteFileWithChecksum(
      (fs::path(dir_) / kFeedbackName).string(), kFeedbackFileFormat, [&](std::ostream& out) {
        out << "segment_id,unsafe,true_cost";
        for (int j = 0; j < dimension; ++j) out << ",x" << j;
        out << "\n";
        fmt::memory_buffer text;
        for (const auto& [segment, unsafe] : labelled) {
          const std::string& tails = feedback_tails_[index_.at(segment->id)];
          const std::string prefix = fmt::format("{},{}", segment->id, unsafe ? 1 : 0);
          std::size_t start = 0;
          text.clear();
          while (start < tails.size()) {
            const std::size_t end = tails.find('\n', start) + 1;
            text.append(prefix);
            text.append(std::string_view(tails).substr(start, end - start));
            start = end;
          }
          out.write(text.data(), static_cast<std::streamsize>(text.size()));
        }
      });
}

std::string LabelQueue::NormalisedClient(std::string_view client) const {
  if (client.empty()) return "anonymous";
  const bool allowed = std::all_of(client.begin(), client.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' ||
           c == ':';
  });
  if (!allowed || client.size() > kMaxClientLength) {
    throw InputError("client", std::string(client.substr(0, 64)),
                     "at most 128 letters, digits and -_.: (an id of the browser tab)");
  }
  return std::string(client);
}

std::optional<CurrentLabel> LabelQueue::CurrentOf(std::int64_t id) const {
  for (std::size_t i = events_.size(); i-- > 0;) {
    const LabelEvent& event = events_[i];
    if (event.segment_id != id || undone_[i] || event.label == "undo") continue;
    return CurrentLabel{ParseSegmentLabel(event.label), event.sequence, event.client};
  }
  return std::nullopt;
}

const QueueSegment& LabelQueue::segment(std::int64_t id) const {
  const auto found = index_.find(id);
  if (found == index_.end()) {
    throw InputError(
        "segment", std::to_string(id),
        fmt::format("a segment_id of the queue in {} ({} segments)", dir_, segments_.size()));
  }
  return segments_[found->second];
}

std::optional<CurrentLabel> LabelQueue::label(std::int64_t id) const {
  std::lock_guard lock(mutex_);
  segment(id);  // throws for an unknown id
  return CurrentOf(id);
}

QueueProgress LabelQueue::ProgressLocked() const {
  QueueProgress progress;
  progress.total = static_cast<int>(segments_.size());
  for (const QueueSegment& segment : segments_) {
    const std::optional<CurrentLabel> current = CurrentOf(segment.id);
    if (!current) continue;
    progress.skipped += current->label == SegmentLabel::kSkip;
    progress.safe += current->label == SegmentLabel::kSafe;
    progress.unsafe += current->label == SegmentLabel::kUnsafe;
  }
  progress.labelled = progress.safe + progress.unsafe;
  return progress;
}

QueueProgress LabelQueue::progress() const {
  std::lock_guard lock(mutex_);
  return ProgressLocked();
}

LabelQueue::Snapshot LabelQueue::snapshot() const {
  std::lock_guard lock(mutex_);
  Snapshot snapshot;
  snapshot.labels.reserve(segments_.size());
  for (const QueueSegment& segment : segments_) snapshot.labels.push_back(CurrentOf(segment.id));
  snapshot.progress = ProgressLocked();
  return snapshot;
}

std::vector<LabelEvent> LabelQueue::events() const {
  std::lock_guard lock(mutex_);
  return events_;
}

LabelEvent LabelQueue::Commit(LabelEvent event) {
  event.sequence = next_sequence_;
  event.time = UtcNow();
  Append(event);  // on disk before anything else changes
  Apply(event);
  WriteDerivedFiles();
  return event;
}

LabelEvent LabelQueue::Label(std::int64_t id, std::string_view label, std::string_view client) {
  std::lock_guard lock(mutex_);
  segment(id);
  LabelEvent event;
  event.label = SegmentLabelName(ParseSegmentLabel(label));
  event.client = NormalisedClient(client);
  event.segment_id = id;
  return Commit(std::move(event));
}

LabelEvent LabelQueue::Undo(std::string_view client) {
  std::lock_guard lock(mutex_);
  LabelEvent event;
  event.client = NormalisedClient(client);
  for (std::size_t i = events_.size(); i-- > 0;) {
    const LabelEvent& target = events_[i];
    if (target.client != event.client || undone_[i] || target.label == "undo") continue;
    event.undoes = target.sequence;
    event.segment_id = target.segment_id;
    break;
  }
  if (event.undoes == 0) {
    throw InputError("undo", event.client,
                     "a client with a label that is not undone yet (nothing to undo)");
  }
  event.label = "undo";
  return Commit(std::move(event));
}

}  // namespace rlsf::web
