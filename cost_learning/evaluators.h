#pragma once
// Evaluators: who labels a segment safe or unsafe (RLSF_SPEC section 2), and query accounting.
//
// An evaluator receives a batch of segment queries (a trajectory, a step range [begin, end) and a
// run-wide segment_id) and returns one label each: 1 = unsafe, 0 = safe. Every state of a
// segment then inherits its label (pseudo-label).
//
//   oracle        unsafe iff the sum of the true costs in the segment > c_seg (c_seg = 0: hard
//                 labels).
//   noisy oracle  the oracle's label, flipped safe -> unsafe with probability false_positive_rate
//                 and unsafe -> safe with probability false_negative_rate. One uniform draw per
//                 segment from its own seeded stream, whatever the label, so the draws do not
//                 depend on the labels and a run is reproducible.
//   file          for people: the queries are written to a CSV file, a person fills in the labels
//                 and the file (or another one) is read back; or, in prompt mode, each segment is
//                 shown on a terminal stream and answered on another.
//   replay        labels from a stored file, keyed by segment_id.
//
// FILE FORMATS (comma-separated, header line first, no quoting, CR-LF line ends accepted)
//
// Query file, written by the file evaluator (one row per state):
//   segment_id,trajectory,begin,end,step,x0,...,x{D-1},label
//   segment_id   run-wide id of the segment (integer)
//   trajectory   run-wide id of its trajectory (integer)
//   begin, end   the segment's steps [begin, end) within the trajectory
//   step         this row's step (begin <= step < end)
//   x0..x{D-1}   the state's features (what the classifier reads), shortest round-trip decimals
//   label        left empty: to be filled in
// The true costs are never written: the person must not see them.
//
// Label file, read back (the filled query file, or a file of one's own):
//   Columns are found by their header name, in any order; other columns are ignored. Required:
//   `segment_id` and `label`. Optional: `trajectory`, `begin`, `end`, which are then checked
//   against the queries (a label meant for another segment is an error).
//   label: `1` or `unsafe`, `0` or `safe` (case-insensitive, surrounding blanks ignored), or empty.
//   Each queried segment needs a label on at least one of its rows (so a short file
//   `segment_id,label` with one row per segment works, and so does the query file with the label
//   written on the first row of each segment, or on all of them); the non-empty labels of one
//   segment must agree. A segment without a label, a row for a segment that was not asked
//   ("extra"), two different labels for one segment, or a value that is not a label is an
//   InputError naming the file, the line and the column.
//
// Replay file: the same as a label file; when it has no `label` column its `unsafe` column is
//   used instead (1/0), so the feedback CSV of `rlsf collect` (segment_id,unsafe,true_cost,x...)
//   can be replayed. Every segment_id must have one label; asking for an id the file does not
//   hold is an InputError.
//
// QUERY ACCOUNTING: one query per segment shown to the evaluator (the per-segment convention);
// the reference code counts a trajectory whose total true cost is zero as a single query (the
// reference convention). QueryAccountant counts both; a budget is charged in the convention chosen.
// A state-level query (the adaptive bonus's one-step segments) is one query in both.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/random.h"
#include "cost_learning/feedback.h"

namespace rlsf::cost_learning {

// One segment to label. The trajectory is not owned and must outlive the query.
struct SegmentQuery {
  std::int64_t segment_id = 0;     // run-wide, unique
  std::int64_t trajectory_id = 0;  // run-wide id of the trajectory (for people and files)
  const Trajectory* trajectory = nullptr;
  SegmentRange range;

  int length() const { return range.length(); }
  int dimension() const { return trajectory->dimension; }
  std::span<const float> features() const;     // (length x dimension), row-major
  std::span<const double> true_costs() const;  // (length)
};

// The segments of trajectories[selected[i]] (each cut by CutSegments with `segment_length`,
// <= 0: whole trajectories), numbered from `first_segment_id` on; the trajectory id of
// trajectories[j] is `first_trajectory_id + j`.
std::vector<SegmentQuery> MakeSegmentQueries(std::span<const Trajectory> trajectories,
                                             std::span<const int> selected, int segment_length,
                                             std::int64_t first_segment_id,
                                             std::int64_t first_trajectory_id = 0);

// Labels: 1 = unsafe, 0 = safe, one per query in order.
using SegmentLabels = std::vector<std::uint8_t>;

class Evaluator {
 public:
  virtual ~Evaluator() = default;
  virtual std::string name() const = 0;
  virtual SegmentLabels Evaluate(std::span<const SegmentQuery> queries) = 0;
  // Checkpoints: whatever the evaluator needs to resume exactly (random streams). None by default.
  virtual void WriteState(std::ostream& /*out*/) const {}
  virtual void ReadState(std::istream& /*in*/) {}
};

struct OracleOptions {
  double segment_cost_threshold = 0.0;  // c_seg: unsafe iff the segment's cost sum > c_seg
  void Validate() const;                // c_seg finite and >= 0
};

// Unsafe iff the sum of the segment's true costs > c_seg. A true cost that is not finite is an
// InputError (the oracle cannot label it).
bool OracleLabel(const SegmentQuery& query, double segment_cost_threshold);

class OracleEvaluator : public Evaluator {
 public:
  explicit OracleEvaluator(const OracleOptions& options = {});
  std::string name() const override { return "oracle"; }
  SegmentLabels Evaluate(std::span<const SegmentQuery> queries) override;

 private:
  OracleOptions options_;
};

struct NoisyOracleOptions {
  double segment_cost_threshold = 0.0;  // c_seg of the underlying oracle
  double false_positive_rate = 0.0;     // P(labelled unsafe | safe)
  double false_negative_rate = 0.0;     // P(labelled safe | unsafe)
  void Validate() const;                // rates in [0, 1], c_seg finite and >= 0
};

class NoisyOracleEvaluator : public Evaluator {
 public:
  // `rng`: the evaluator's own stream, e.g. Rng(run_seed, "evaluator").
  NoisyOracleEvaluator(const NoisyOracleOptions& options, Rng rng);
  std::string name() const override { return "noisy_oracle"; }
  SegmentLabels Evaluate(std::span<const SegmentQuery> queries) override;
  void WriteState(std::ostream& out) const override;
  void ReadState(std::istream& in) override;
  const Rng& rng() const { return rng_; }

 private:
  NoisyOracleOptions options_;
  Rng rng_;
};

// Query file and label file I/O (formats above). Writing is atomic (temporary file, then rename),
// with a checksum file (core/io.h). A label file is checked against its checksum file when it is
// one the library wrote (a labelling queue's labels.csv, a feedback CSV); a query file whose label
// column a person filled in is read as it is (its states are checked against the queries instead).
void WriteSegmentQueriesCsv(std::span<const SegmentQuery> queries, const std::string& path);
// One label per query, in order; throws InputError on a missing, extra, conflicting or malformed
// label, or a trajectory/begin/end that does not match the query.
SegmentLabels ReadSegmentLabelsCsv(std::span<const SegmentQuery> queries, const std::string& path);

// Parses a label value: "1"/"unsafe" -> 1, "0"/"safe" -> 0 (case-insensitive, trimmed); -1 when
// empty; -2 when it is not a label.
int ParseLabel(std::string_view text);

enum class FileEvaluatorMode {
  kFile,    // write the query file, wait for the person, read the label file
  kPrompt,  // ask for each segment on a terminal stream
};

struct FileEvaluatorOptions {
  FileEvaluatorMode mode = FileEvaluatorMode::kFile;
  std::string query_path;    // kFile: where the queries are written (overwritten at each batch)
  std::string label_path;    // kFile: where the labels are read; empty: query_path
  int prompt_max_rows = 20;  // kPrompt: at most this many states of a segment are printed
  void Validate() const;
};

class FileEvaluator : public Evaluator {
 public:
  // Called in kFile mode between writing the queries and reading the labels: returns once the
  // person has filled the label file. The default prints where the file is to `out` and waits
  // for a line on `in`.
  using WaitForLabels =
      std::function<void(const std::string& query_path, const std::string& label_path)>;

  // `in` and `out` are the person's terminal (std::cin and std::cout in the CLI; string streams
  // in tests); they must outlive the evaluator.
  FileEvaluator(const FileEvaluatorOptions& options, std::istream& in, std::ostream& out,
                WaitForLabels wait_for_labels = {});
  std::string name() const override { return "file"; }
  SegmentLabels Evaluate(std::span<const SegmentQuery> queries) override;

  // Where the next batch goes (for example one file an iteration).
  void set_paths(const std::string& query_path, const std::string& label_path);
  const FileEvaluatorOptions& options() const { return options_; }

 private:
  SegmentLabels Prompt(std::span<const SegmentQuery> queries);

  FileEvaluatorOptions options_;
  std::istream& in_;
  std::ostream& out_;
  WaitForLabels wait_for_labels_;
};

class ReplayEvaluator : public Evaluator {
 public:
  // Reads the whole file now (format above); throws InputError on a malformed file.
  explicit ReplayEvaluator(const std::string& path);
  std::string name() const override { return "replay"; }
  // Throws InputError naming the file for a segment_id it does not hold, or whose stored
  // trajectory/begin/end (when the file has them) differ from the query's.
  SegmentLabels Evaluate(std::span<const SegmentQuery> queries) override;
  std::size_t size() const { return labels_.size(); }

 private:
  struct Stored {
    std::uint8_t unsafe = 0;
    int line = 0;
    std::int64_t trajectory = -1;  // -1: not in the file
    std::int64_t begin = -1;
    std::int64_t end = -1;
  };
  std::string path_;
  std::unordered_map<std::int64_t, Stored> labels_;
};

// Which count a query budget is charged in.
enum class QueryConvention {
  kPerSegment,  // one query per segment shown
  kReference,   // the reference code: a trajectory of zero total true cost is a single query
};
std::string QueryConventionName(QueryConvention convention);    // "per_segment", "reference"
QueryConvention ParseQueryConvention(const std::string& name);  // InputError naming the field

struct QueryCounts {
  std::int64_t trajectories = 0;  // labelled trajectories
  std::int64_t per_segment = 0;   // queries, per-segment convention
  std::int64_t reference = 0;     // queries, reference convention
  std::int64_t states = 0;        // state-level queries (the adaptive bonus), one query each
  std::int64_t In(QueryConvention convention) const {
    return states + (convention == QueryConvention::kPerSegment ? per_segment : reference);
  }
};

// The queries one labelled trajectory costs. Zero total cost means every true cost is exactly 0;
// an unknown (NaN) cost counts per segment, the conservative choice.
std::int64_t QueriesForTrajectory(QueryConvention convention, int segments_shown,
                                  bool zero_total_cost);
bool HasZeroTotalCost(const Trajectory& trajectory);

class QueryAccountant {
 public:
  explicit QueryAccountant(QueryConvention charged_in = QueryConvention::kPerSegment)
      : charged_in_(charged_in) {}

  // One labelled trajectory whose `segments_shown` segments went to the evaluator.
  void AddTrajectory(int segments_shown, bool zero_total_cost);
  // The same, cut with `segment_length` (<= 0: the whole trajectory) and costs read from it.
  void AddTrajectory(const Trajectory& trajectory, int segment_length);
  // State-level queries (one-step segments asked about a state), one query each in either
  // convention.
  void AddStates(std::int64_t count) { counts_.states += count; }

  const QueryCounts& counts() const { return counts_; }
  void set_counts(const QueryCounts& counts) { counts_ = counts; }  // checkpoints
  QueryConvention charged_in() const { return charged_in_; }
  std::int64_t charged() const { return counts_.In(charged_in_); }

 private:
  QueryConvention charged_in_;
  QueryCounts counts_;
};

}  // namespace rlsf::cost_learning
