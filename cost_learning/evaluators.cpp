#include "cost_learning/evaluators.h"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <istream>
#include <iterator>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/io.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {

std::span<const float> SegmentQuery::features() const {
  return std::span<const float>(trajectory->features)
      .subspan(static_cast<std::size_t>(range.begin) * trajectory->dimension,
               static_cast<std::size_t>(range.length()) * trajectory->dimension);
}

std::span<const double> SegmentQuery::true_costs() const {
  return std::span<const double>(trajectory->true_costs).subspan(range.begin, range.length());
}

namespace {

void CheckQuery(const SegmentQuery& query) {
  RLSF_CHECK(query.trajectory != nullptr) << "segment_id " << query.segment_id;
  const Trajectory& trajectory = *query.trajectory;
  RLSF_CHECK(trajectory.features.size() ==
             static_cast<std::size_t>(trajectory.length()) * trajectory.dimension)
      << "trajectory features hold " << trajectory.features.size() << " floats for "
      << trajectory.length() << " steps of dimension " << trajectory.dimension;
  RLSF_CHECK(0 <= query.range.begin && query.range.begin < query.range.end &&
             query.range.end <= trajectory.length())
      << "segment [" << query.range.begin << ", " << query.range.end << ") of a trajectory of "
      << trajectory.length() << " steps";
}

void CheckSameDimension(std::span<const SegmentQuery> queries) {
  for (const SegmentQuery& query : queries) {
    CheckQuery(query);
    if (query.dimension() != queries.front().dimension()) {
      throw InputError("segment queries: trajectory.dimension", std::to_string(query.dimension()),
                       std::to_string(queries.front().dimension()) +
                           " (every segment of a batch has the same features)");
    }
  }
}

void ValidateThreshold(double c_seg) {
  if (!(std::isfinite(c_seg) && c_seg >= 0.0)) {
    throw InputError("segment_cost_threshold", fmt::format("{}", c_seg), "a finite number >= 0");
  }
}

void ValidateRate(const char* field, double rate) {
  if (!(rate >= 0.0 && rate <= 1.0)) {
    throw InputError(field, fmt::format("{}", rate), "a probability in [0, 1]");
  }
}

}  // namespace

std::vector<SegmentQuery> MakeSegmentQueries(std::span<const Trajectory> trajectories,
                                             std::span<const int> selected, int segment_length,
                                             std::int64_t first_segment_id,
                                             std::int64_t first_trajectory_id) {
  std::vector<SegmentQuery> queries;
  std::int64_t segment_id = first_segment_id;
  for (const int index : selected) {
    RLSF_CHECK(0 <= index && index < static_cast<int>(trajectories.size())) << "index " << index;
    const Trajectory& trajectory = trajectories[index];
    for (const SegmentRange& range : CutSegments(trajectory.length(), segment_length)) {
      queries.push_back({segment_id++, first_trajectory_id + index, &trajectory, range});
    }
  }
  return queries;
}

// ---- Oracles ----

void OracleOptions::Validate() const { ValidateThreshold(segment_cost_threshold); }

void NoisyOracleOptions::Validate() const {
  ValidateThreshold(segment_cost_threshold);
  ValidateRate("false_positive_rate", false_positive_rate);
  ValidateRate("false_negative_rate", false_negative_rate);
}

bool OracleLabel(const SegmentQuery& query, double segment_cost_threshold) {
  CheckQuery(query);
  double sum = 0.0;
  for (const double cost : query.true_costs()) {
    if (!std::isfinite(cost)) {
      throw InputError(fmt::format("oracle: segment_id {}: true cost", query.segment_id),
                       fmt::format("{}", cost),
                       "a finite cost (the oracle needs the true costs of every step)");
    }
    sum += cost;
  }
  return sum > segment_cost_threshold;
}

OracleEvaluator::OracleEvaluator(const OracleOptions& options) : options_(options) {
  options_.Validate();
}

SegmentLabels OracleEvaluator::Evaluate(std::span<const SegmentQuery> queries) {
  SegmentLabels labels(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    labels[i] = OracleLabel(queries[i], options_.segment_cost_threshold) ? 1 : 0;
  }
  return labels;
}

NoisyOracleEvaluator::NoisyOracleEvaluator(const NoisyOracleOptions& options, Rng rng)
    : options_(options), rng_(rng) {
  options_.Validate();
}

SegmentLabels NoisyOracleEvaluator::Evaluate(std::span<const SegmentQuery> queries) {
  SegmentLabels labels(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const bool unsafe = OracleLabel(queries[i], options_.segment_cost_threshold);
    // One draw per segment whatever its label: the stream does not depend on the labels.
    const double u = rng_.Uniform();
    const bool flipped = u < (unsafe ? options_.false_negative_rate : options_.false_positive_rate);
    labels[i] = (unsafe != flipped) ? 1 : 0;
  }
  return labels;
}

void NoisyOracleEvaluator::WriteState(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("noisy_oracle");
  writer.Pod(rng_.state());
}

void NoisyOracleEvaluator::ReadState(std::istream& in) {
  BinaryReader reader(in, "noisy oracle state");
  reader.ExpectTag("noisy_oracle");
  rng_.set_state(reader.Pod<Rng::State>("random stream"));
}

// ---- Query and label files ----

int ParseLabel(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t')) text.remove_suffix(1);
  if (text.size() >= 2 && text.front() == '"' && text.back() == '"') {
    text = text.substr(1, text.size() - 2);  // a spreadsheet's quoted cell
  }
  if (text.empty()) return -1;
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (lower == "1" || lower == "unsafe") return 1;
  if (lower == "0" || lower == "safe") return 0;
  return -2;
}

void WriteSegmentQueriesCsv(std::span<const SegmentQuery> queries, const std::string& path) {
  CheckSameDimension(queries);
  const int dimension = queries.empty() ? 0 : queries.front().dimension();
  WriteFileWithChecksum(path, kQueryFileFormat, [&](std::ostream& out) {
    out << "segment_id,trajectory,begin,end,step";
    for (int j = 0; j < dimension; ++j) out << ",x" << j;
    out << ",label\n";
    fmt::memory_buffer line;
    for (const SegmentQuery& query : queries) {
      for (int t = query.range.begin; t < query.range.end; ++t) {
        line.clear();
        fmt::format_to(std::back_inserter(line), "{},{},{},{},{}", query.segment_id,
                       query.trajectory_id, query.range.begin, query.range.end, t);
        for (const float x : query.trajectory->step(t)) {
          fmt::format_to(std::back_inserter(line), ",{}", x);
        }
        line.append(std::string_view(",\n"));
        out.write(line.data(), static_cast<std::streamsize>(line.size()));
      }
    }
  });
}

namespace {

// Label files the library wrote are checked; a query file people filled in is not.
void VerifyLabelFile(const std::string& path) {
  VerifyFileChecksum(path, {kLabelFileFormat, kFeedbackFileFormat}, {kQueryFileFormat.name});
}

// Column positions of a label file (-1: absent).
struct LabelColumns {
  int segment_id = -1;
  int label = -1;
  int trajectory = -1;
  int begin = -1;
  int end = -1;
  std::size_t count = 0;
  std::string label_name = "label";
};

struct LabelRow {
  std::int64_t segment_id = 0;
  int label = -1;  // -1: empty
  std::int64_t trajectory = -1;
  std::int64_t begin = -1;
  std::int64_t end = -1;
};

std::int64_t ReadInteger(const CsvReader& csv, int column, std::string_view name) {
  const std::string_view cell = csv.cells()[column];
  std::int64_t value = 0;
  const char* end = cell.data() + cell.size();
  const auto [pointer, error] = std::from_chars(cell.data(), end, value);
  if (cell.empty() || error != std::errc() || pointer != end || value < 0) {
    csv.Fail("'" + std::string(cell) + "' is not an integer >= 0", column, name);
  }
  return value;
}

// Reads the header of a label file; `allow_unsafe_column`: without a `label` column, use `unsafe`.
LabelColumns ReadLabelHeader(CsvReader& csv, bool allow_unsafe_column) {
  if (!csv.Next()) {
    throw InputError(csv.path(), "an empty file", "a header line with segment_id and label");
  }
  LabelColumns columns;
  const auto& cells = csv.cells();
  columns.count = cells.size();
  int unsafe = -1;
  for (std::size_t j = 0; j < cells.size(); ++j) {
    const int column = static_cast<int>(j);
    int* slot = nullptr;
    if (cells[j] == "segment_id") slot = &columns.segment_id;
    if (cells[j] == "label") slot = &columns.label;
    if (cells[j] == "trajectory") slot = &columns.trajectory;
    if (cells[j] == "begin") slot = &columns.begin;
    if (cells[j] == "end") slot = &columns.end;
    if (cells[j] == "unsafe") slot = &unsafe;
    if (slot == nullptr) continue;
    if (*slot >= 0) csv.Fail("a second '" + std::string(cells[j]) + "' column", column);
    *slot = column;
  }
  if (columns.segment_id < 0) csv.Fail("the header has no 'segment_id' column");
  if (columns.label < 0 && allow_unsafe_column && unsafe >= 0) {
    columns.label = unsafe;
    columns.label_name = "unsafe";
  }
  if (columns.label < 0) {
    csv.Fail(allow_unsafe_column ? "the header has no 'label' (or 'unsafe') column"
                                 : "the header has no 'label' column");
  }
  return columns;
}

// The current line as a LabelRow. A line one cell short whose missing cell is the last column
// (a trailing empty label without its comma) reads as an empty label.
LabelRow ReadLabelRow(const CsvReader& csv, const LabelColumns& columns) {
  const std::size_t cells = csv.cells().size();
  const bool short_by_last =
      cells + 1 == columns.count && columns.label == static_cast<int>(columns.count) - 1;
  if (!short_by_last) csv.ExpectCells(columns.count);
  LabelRow row;
  row.segment_id = ReadInteger(csv, columns.segment_id, "segment_id");
  if (columns.trajectory >= 0) row.trajectory = ReadInteger(csv, columns.trajectory, "trajectory");
  if (columns.begin >= 0) row.begin = ReadInteger(csv, columns.begin, "begin");
  if (columns.end >= 0) row.end = ReadInteger(csv, columns.end, "end");
  if (!short_by_last) {
    const std::string_view cell = csv.cells()[columns.label];
    row.label = ParseLabel(cell);
    if (row.label == -2) {
      csv.Fail("'" + std::string(cell) + "' is not a label (expected 1/unsafe or 0/safe)",
               columns.label, columns.label_name);
    }
  }
  return row;
}

std::string Location(const std::string& path, int line, int column, std::string_view name) {
  return fmt::format("{}:{}: column {} ({})", path, line, column + 1, name);
}

// Checks the optional trajectory/begin/end cells of a row against what they should be.
void CheckPlacement(const CsvReader& csv, const LabelColumns& columns, const LabelRow& row,
                    std::int64_t trajectory, std::int64_t begin, std::int64_t end) {
  auto check = [&](std::int64_t found, std::int64_t expected, int column, const char* name) {
    if (column >= 0 && expected >= 0 && found != expected) {
      csv.Fail(fmt::format("segment_id {} has {} {}, expected {}", row.segment_id, name, found,
                           expected),
               column, name);
    }
  };
  check(row.trajectory, trajectory, columns.trajectory, "trajectory");
  check(row.begin, begin, columns.begin, "begin");
  check(row.end, end, columns.end, "end");
}

}  // namespace

SegmentLabels ReadSegmentLabelsCsv(std::span<const SegmentQuery> queries, const std::string& path) {
  VerifyLabelFile(path);
  std::unordered_map<std::int64_t, std::size_t> index;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const bool inserted = index.emplace(queries[i].segment_id, i).second;
    RLSF_CHECK(inserted) << "segment_id " << queries[i].segment_id << " asked twice";
  }
  CsvReader csv(path);
  const LabelColumns columns = ReadLabelHeader(csv, /*allow_unsafe_column=*/false);
  std::vector<int> labels(queries.size(), -1);
  std::vector<int> first_line(queries.size(), 0);
  std::vector<int> label_line(queries.size(), 0);
  while (csv.Next()) {
    const LabelRow row = ReadLabelRow(csv, columns);
    const auto found = index.find(row.segment_id);
    if (found == index.end()) {
      csv.Fail(fmt::format("segment_id {} was not asked for (an extra row)", row.segment_id),
               columns.segment_id, "segment_id");
    }
    const std::size_t i = found->second;
    const SegmentQuery& query = queries[i];
    CheckPlacement(csv, columns, row, query.trajectory_id, query.range.begin, query.range.end);
    if (first_line[i] == 0) first_line[i] = csv.line_number();
    if (row.label < 0) continue;
    if (labels[i] >= 0 && labels[i] != row.label) {
      csv.Fail(fmt::format("segment_id {} is labelled {} here but {} on line {}", row.segment_id,
                           row.label, labels[i], label_line[i]),
               columns.label, columns.label_name);
    }
    if (labels[i] < 0) label_line[i] = csv.line_number();
    labels[i] = row.label;
  }
  SegmentLabels result(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const SegmentQuery& query = queries[i];
    if (labels[i] < 0 && first_line[i] == 0) {
      throw InputError(fmt::format(
          "{}: segment_id {} (trajectory {}, steps [{}, {})) has no row: expected one with its "
          "label (1/unsafe or 0/safe)",
          path, query.segment_id, query.trajectory_id, query.range.begin, query.range.end));
    }
    if (labels[i] < 0) {
      throw InputError(fmt::format(
          "{}: segment_id {} has no label (expected 1/unsafe or 0/safe on at least one of its "
          "rows)",
          Location(path, first_line[i], columns.label, columns.label_name), query.segment_id));
    }
    result[i] = static_cast<std::uint8_t>(labels[i]);
  }
  return result;
}

// ---- File evaluator ----

void FileEvaluatorOptions::Validate() const {
  if (mode == FileEvaluatorMode::kFile && query_path.empty()) {
    throw InputError("query_path", "", "a file path (the file evaluator writes its queries there)");
  }
  if (prompt_max_rows < 0) {
    throw InputError("prompt_max_rows", std::to_string(prompt_max_rows), "an integer >= 0");
  }
}

FileEvaluator::FileEvaluator(const FileEvaluatorOptions& options, std::istream& in,
                             std::ostream& out, WaitForLabels wait_for_labels)
    : options_(options), in_(in), out_(out), wait_for_labels_(std::move(wait_for_labels)) {
  options_.Validate();
  if (!wait_for_labels_) {
    // Captures the streams, not `this`, so that a copy of the evaluator stays valid.
    wait_for_labels_ = [&terminal_in = in_, &terminal_out = out_](const std::string& query_path,
                                                                  const std::string& label_path) {
      terminal_out
          << "Label the segments in " << query_path
          << " (column 'label': 1/unsafe or 0/safe, on at least one row of each segment), save "
             "it as "
          << label_path << ", then press Enter." << std::endl;
      std::string line;
      if (!std::getline(terminal_in, line)) {
        throw InputError("file evaluator: the input ended while waiting for the labels of " +
                         query_path);
      }
    };
  }
}

void FileEvaluator::set_paths(const std::string& query_path, const std::string& label_path) {
  FileEvaluatorOptions options = options_;
  options.query_path = query_path;
  options.label_path = label_path;
  options.Validate();
  options_ = options;
}

SegmentLabels FileEvaluator::Evaluate(std::span<const SegmentQuery> queries) {
  if (queries.empty()) return {};
  if (options_.mode == FileEvaluatorMode::kPrompt) return Prompt(queries);
  const std::string& label_path =
      options_.label_path.empty() ? options_.query_path : options_.label_path;
  WriteSegmentQueriesCsv(queries, options_.query_path);
  wait_for_labels_(options_.query_path, label_path);
  return ReadSegmentLabelsCsv(queries, label_path);
}

SegmentLabels FileEvaluator::Prompt(std::span<const SegmentQuery> queries) {
  CheckSameDimension(queries);
  SegmentLabels labels(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const SegmentQuery& query = queries[i];
    out_ << fmt::format(
        "Segment {} of {}: segment_id {}, trajectory {}, steps [{}, {}), {} state{} of {} "
        "features\n",
        i + 1, queries.size(), query.segment_id, query.trajectory_id, query.range.begin,
        query.range.end, query.length(), query.length() == 1 ? "" : "s", query.dimension());
    const int shown = std::min(query.length(), options_.prompt_max_rows);
    for (int t = query.range.begin; t < query.range.begin + shown; ++t) {
      out_ << fmt::format("  step {}: {}\n", t, fmt::join(query.trajectory->step(t), ", "));
    }
    if (shown < query.length()) out_ << "  (" << query.length() - shown << " more)\n";
    while (true) {
      out_ << "Unsafe? 1/unsafe or 0/safe: " << std::flush;
      std::string answer;
      if (!std::getline(in_, answer)) {
        throw InputError(fmt::format(
            "file evaluator (prompt): the input ended before segment_id {} was labelled",
            query.segment_id));
      }
      if (!answer.empty() && answer.back() == '\r') answer.pop_back();
      const int label = ParseLabel(answer);
      if (label >= 0) {
        labels[i] = static_cast<std::uint8_t>(label);
        break;
      }
      out_ << "'" << answer << "' is not an answer.\n";
    }
  }
  return labels;
}

// ---- Replay ----

ReplayEvaluator::ReplayEvaluator(const std::string& path) : path_(path) {
  VerifyLabelFile(path);
  CsvReader csv(path);
  const LabelColumns columns = ReadLabelHeader(csv, /*allow_unsafe_column=*/true);
  std::unordered_map<std::int64_t, int> pending;  // rows seen, no label yet: first line
  while (csv.Next()) {
    const LabelRow row = ReadLabelRow(csv, columns);
    auto [stored, inserted] = labels_.try_emplace(row.segment_id);
    Stored& entry = stored->second;
    if (inserted) {
      entry.line = csv.line_number();
      entry.trajectory = row.trajectory;
      entry.begin = row.begin;
      entry.end = row.end;
      entry.unsafe = 255;  // no label yet
    } else {
      CheckPlacement(csv, columns, row, entry.trajectory, entry.begin, entry.end);
    }
    if (row.label < 0) continue;
    if (entry.unsafe != 255 && entry.unsafe != row.label) {
      csv.Fail(fmt::format("segment_id {} is labelled {} here but {} above", row.segment_id,
                           row.label, entry.unsafe),
               columns.label, columns.label_name);
    }
    entry.unsafe = static_cast<std::uint8_t>(row.label);
  }
  for (const auto& [segment_id, entry] : labels_) {
    if (entry.unsafe == 255) {
      throw InputError(fmt::format("{}: segment_id {} has no label",
                                   Location(path, entry.line, columns.label, columns.label_name),
                                   segment_id));
    }
  }
}

SegmentLabels ReplayEvaluator::Evaluate(std::span<const SegmentQuery> queries) {
  SegmentLabels labels(queries.size());
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const SegmentQuery& query = queries[i];
    const auto found = labels_.find(query.segment_id);
    if (found == labels_.end()) {
      throw InputError("replay file " + path_ + ": segment_id", std::to_string(query.segment_id),
                       fmt::format("one of the {} segment ids the file holds", labels_.size()));
    }
    const Stored& stored = found->second;
    auto check = [&](std::int64_t held, std::int64_t asked, const char* name) {
      if (held >= 0 && held != asked) {
        throw InputError(fmt::format(
            "replay file {}:{}: segment_id {} has {} {}, but the query has {} (the file comes from "
            "another run or segment length?)",
            path_, stored.line, query.segment_id, name, held, asked));
      }
    };
    check(stored.trajectory, query.trajectory_id, "trajectory");
    check(stored.begin, query.range.begin, "begin");
    check(stored.end, query.range.end, "end");
    labels[i] = stored.unsafe;
  }
  return labels;
}

// ---- Query accounting ----

std::string QueryConventionName(QueryConvention convention) {
  return convention == QueryConvention::kPerSegment ? "per_segment" : "reference";
}

QueryConvention ParseQueryConvention(const std::string& name) {
  if (name == "per_segment") return QueryConvention::kPerSegment;
  if (name == "reference") return QueryConvention::kReference;
  throw InputError("query_convention", name, "per_segment or reference");
}

bool HasZeroTotalCost(const Trajectory& trajectory) {
  return std::all_of(trajectory.true_costs.begin(), trajectory.true_costs.end(),
                     [](double cost) { return cost == 0.0; });
}

std::int64_t QueriesForTrajectory(QueryConvention convention, int segments_shown,
                                  bool zero_total_cost) {
  RLSF_CHECK(segments_shown >= 0);
  if (segments_shown == 0) return 0;
  if (convention == QueryConvention::kReference && zero_total_cost) return 1;
  return segments_shown;
}

void QueryAccountant::AddTrajectory(int segments_shown, bool zero_total_cost) {
  ++counts_.trajectories;
  counts_.per_segment +=
      QueriesForTrajectory(QueryConvention::kPerSegment, segments_shown, zero_total_cost);
  counts_.reference +=
      QueriesForTrajectory(QueryConvention::kReference, segments_shown, zero_total_cost);
}

void QueryAccountant::AddTrajectory(const Trajectory& trajectory, int segment_length) {
  AddTrajectory(static_cast<int>(CutSegments(trajectory.length(), segment_length).size()),
                HasZeroTotalCost(trajectory));
}

}  // namespace rlsf::cost_learning
