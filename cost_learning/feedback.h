#pragma once
// Segment-level safety feedback (RLSF_SPEC section 2). A trajectory of T states is cut into
// consecutive segments of length k; the last one is shorter when T is not a multiple of k (early
// termination). A segment is shown to an evaluator and labelled safe or unsafe; each of its states
// inherits the label (pseudo-label).
//
// Features: what the classifier reads of a step, the observation s (the reference's default) or
// (s, a), optionally a subset of indices (for transfer across robots), optionally followed by some
// of the task's extra features (values the observation hides, envs::Spec::extra_feature_names).
// They are stored in float, as the networks compute in float.

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/io.h"

namespace rlsf::cost_learning {

// [begin, end) of a trajectory's steps.
struct SegmentRange {
  int begin = 0;
  int end = 0;
  int length() const { return end - begin; }
};

// Consecutive segments of `segment_length` steps over a trajectory of `trajectory_length` steps;
// the last one keeps what remains. segment_length <= 0 means the whole trajectory (k = T).
std::vector<SegmentRange> CutSegments(int trajectory_length, int segment_length);

// Which features the classifier reads: the observation, optionally followed by the action, then
// optionally restricted to `indices` (into that concatenation).
struct FeatureSpec {
  bool include_action = false;
  std::vector<int> indices;  // empty: all
  // Names of the task's extra features appended after the rest, and where each sits in the
  // task's list (ResolveExtraFeatures fills it; empty names: none).
  std::vector<std::string> extra_features;
  std::vector<int> extra_indices;

  int Dimension(int obs_dim, int action_dim) const;
  // Writes Dimension() floats; `observation` (obs_dim), `action` (action_dim, may be empty when
  // include_action is false), `extras` the task's extra features (read at extra_indices). Throws
  // InputError if an index is out of range.
  void Extract(std::span<const double> observation, std::span<const double> action,
               std::span<float> features, std::span<const double> extras = {}) const;
  void Validate(int obs_dim, int action_dim) const;
  // Finds each of extra_features in `available` (the task's Spec::extra_feature_names); an unknown
  // name throws InputError(field, name, the task's names or that it has none).
  void ResolveExtraFeatures(const std::vector<std::string>& available, const std::string& task,
                            const std::string& field = "cost_model.extra_features");
};

// A finished trajectory as the cost learner holds it: each step's features, and the true costs,
// which only evaluators and metrics read (the RLSF loop copies them in through
// envs::TrueCostAccess; the classifier never sees them).
struct Trajectory {
  int dimension = 0;
  std::vector<float> features;     // (length x dimension), row-major
  std::vector<double> true_costs;  // (length)
  int length() const { return static_cast<int>(true_costs.size()); }
  std::span<const float> step(int t) const {
    return std::span<const float>(features).subspan(static_cast<std::size_t>(t) * dimension,
                                                    dimension);
  }
};

// Labelled segments with their states' features: what offline fitting (`rlsf fit-cost`), the exact
// segment likelihood and the theory checks work on.
class FeedbackSet {
 public:
  explicit FeedbackSet(int dimension = 0) : dimension_(dimension) {}

  int dimension() const { return dimension_; }
  std::int64_t rows() const { return static_cast<std::int64_t>(unsafe_row_.size()); }
  std::int64_t segments() const { return static_cast<std::int64_t>(segment_unsafe_.size()); }

  // Appends one segment: `features` holds (length x dimension) floats, row-major; `true_costs`
  // (length values) may be empty when unknown (then NaN is stored).
  void AddSegment(std::span<const float> features, bool unsafe,
                  std::span<const double> true_costs = {});

  std::span<const float> features() const { return features_; }              // (rows x dimension)
  std::span<const float> row(std::int64_t i) const;                          // (dimension)
  std::span<const std::uint8_t> unsafe_rows() const { return unsafe_row_; }  // pseudo-labels
  std::span<const double> true_costs() const { return true_costs_; }         // (rows), NaN unknown
  bool has_true_costs() const;
  // Rows of segment s: [segment_begin(s), segment_begin(s + 1)).
  std::int64_t segment_begin(std::int64_t s) const { return segment_offsets_[s]; }
  std::int64_t segment_end(std::int64_t s) const { return segment_offsets_[s + 1]; }
  bool segment_unsafe(std::int64_t s) const { return segment_unsafe_[s] != 0; }

 private:
  int dimension_;
  std::vector<float> features_;
  std::vector<std::uint8_t> unsafe_row_;
  std::vector<double> true_costs_;
  std::vector<std::int64_t> segment_offsets_ = {0};
  std::vector<std::uint8_t> segment_unsafe_;
};

// The feedback CSV of `rlsf collect`: a header `segment_id,unsafe,true_cost,x0,...,x{D-1}`, then
// one row per state; rows of a segment are consecutive and share segment_id. Reading checks every
// cell and throws InputError naming the file, the line and the column. The file is written with
// its checksum file (core/io.h), which reading checks when it is there.
void WriteFeedbackCsv(const FeedbackSet& feedback, const std::string& path);
FeedbackSet ReadFeedbackCsv(const std::string& path);

// A features-only or feedback-format CSV for prediction: returns (rows x D) features and the
// true_cost column when present (else empty). `expected_dimension` > 0 is checked.
struct StatesCsv {
  int dimension = 0;
  std::vector<float> features;
  std::vector<double> true_costs;
  std::int64_t rows() const { return dimension == 0 ? 0 : features.size() / dimension; }
};
StatesCsv ReadStatesCsv(const std::string& path, int expected_dimension);

}  // namespace rlsf::cost_learning
