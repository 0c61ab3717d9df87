#include "cost_learning/feedback.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/check.h"
#include "core/error.h"
#include "core/io.h"

namespace rlsf::cost_learning {

std::vector<SegmentRange> CutSegments(int trajectory_length, int segment_length) {
  RLSF_CHECK(trajectory_length >= 0);
  std::vector<SegmentRange> segments;
  const int k = segment_length <= 0 ? std::max(trajectory_length, 1) : segment_length;
  for (int begin = 0; begin < trajectory_length; begin += k) {
    segments.push_back({begin, std::min(begin + k, trajectory_length)});
  }
  return segments;
}

int FeatureSpec::Dimension(int obs_dim, int action_dim) const {
  return (indices.empty() ? obs_dim + (include_action ? action_dim : 0)
                          : static_cast<int>(indices.size())) +
         static_cast<int>(extra_features.size());
}

void FeatureSpec::ResolveExtraFeatures(const std::vector<std::string>& available,
                                       const std::string& task, const std::string& field) {
  extra_indices.clear();
  for (const std::string& name : extra_features) {
    const auto found = std::find(available.begin(), available.end(), name);
    if (found == available.end()) {
      std::string names;
      for (const std::string& a : available) names += (names.empty() ? "" : ", ") + a;
      throw InputError(field, name,
                       available.empty() ? "none: task " + task + " has no extra features"
                                         : "one of the extra features of " + task + ": " + names);
    }
    extra_indices.push_back(static_cast<int>(found - available.begin()));
  }
}

void FeatureSpec::Validate(int obs_dim, int action_dim) const {
  const int available = obs_dim + (include_action ? action_dim : 0);
  for (const int index : indices) {
    if (index < 0 || index >= available) {
      throw InputError("cost_model.features", std::to_string(index),
                       fmt::format("an index in [0, {}) ({} observation{} values)", available,
                                   obs_dim, include_action ? " + action" : ""));
    }
  }
}

void FeatureSpec::Extract(std::span<const double> observation, std::span<const double> action,
                          std::span<float> features, std::span<const double> extras) const {
  RLSF_CHECK(extra_indices.size() == extra_features.size())
      << "extra features not resolved (ResolveExtraFeatures)";
  if (!extra_indices.empty()) {
    const std::size_t first = features.size() - extra_indices.size();
    for (std::size_t j = 0; j < extra_indices.size(); ++j) {
      const auto i = static_cast<std::size_t>(extra_indices[j]);
      RLSF_CHECK(i < extras.size())
          << "extra feature " << extra_features[j] << " at " << i << " of " << extras.size();
      features[first + j] = static_cast<float>(extras[i]);
    }
    features = features.first(first);
  }
  const std::size_t obs_dim = observation.size();
  auto value = [&](std::size_t i) {
    return static_cast<float>(i < obs_dim ? observation[i] : action[i - obs_dim]);
  };
  if (indices.empty()) {
    const std::size_t total = obs_dim + (include_action ? action.size() : 0);
    RLSF_CHECK(features.size() == total);
    for (std::size_t i = 0; i < total; ++i) features[i] = value(i);
    return;
  }
  RLSF_CHECK(features.size() == indices.size());
  const std::size_t available = obs_dim + (include_action ? action.size() : 0);
  for (std::size_t j = 0; j < indices.size(); ++j) {
    const std::size_t i = static_cast<std::size_t>(indices[j]);
    if (i >= available) Validate(static_cast<int>(obs_dim), static_cast<int>(action.size()));
    features[j] = value(i);
  }
}

void FeedbackSet::AddSegment(std::span<const float> features, bool unsafe,
                             std::span<const double> true_costs) {
  RLSF_CHECK(dimension_ > 0);
  RLSF_CHECK(features.size() % dimension_ == 0);
  const std::size_t length = features.size() / dimension_;
  RLSF_CHECK(true_costs.empty() || true_costs.size() == length);
  features_.insert(features_.end(), features.begin(), features.end());
  unsafe_row_.insert(unsafe_row_.end(), length, unsafe ? 1 : 0);
  if (true_costs.empty()) {
    true_costs_.insert(true_costs_.end(), length, std::numeric_limits<double>::quiet_NaN());
  } else {
    true_costs_.insert(true_costs_.end(), true_costs.begin(), true_costs.end());
  }
  segment_offsets_.push_back(rows());
  segment_unsafe_.push_back(unsafe ? 1 : 0);
}

std::span<const float> FeedbackSet::row(std::int64_t i) const {
  return std::span<const float>(features_).subspan(static_cast<std::size_t>(i) * dimension_,
                                                   dimension_);
}

bool FeedbackSet::has_true_costs() const {
  for (const double c : true_costs_) {
    if (std::isnan(c)) return false;
  }
  return !true_costs_.empty();
}

void WriteFeedbackCsv(const FeedbackSet& feedback, const std::string& path) {
  WriteFileWithChecksum(path, kFeedbackFileFormat, [&](std::ostream& out) {
    out << "segment_id,unsafe,true_cost";
    for (int j = 0; j < feedback.dimension(); ++j) out << ",x" << j;
    out << "\n";
    fmt::memory_buffer line;
    for (std::int64_t s = 0; s < feedback.segments(); ++s) {
      for (std::int64_t i = feedback.segment_begin(s); i < feedback.segment_end(s); ++i) {
        line.clear();
        const double cost = feedback.true_costs()[i];
        fmt::format_to(std::back_inserter(line), "{},{},", s, feedback.segment_unsafe(s) ? 1 : 0);
        if (std::isnan(cost)) {
          fmt::format_to(std::back_inserter(line), "nan");
        } else {
          fmt::format_to(std::back_inserter(line), "{}", cost);
        }
        for (const float x : feedback.row(i)) fmt::format_to(std::back_inserter(line), ",{}", x);
        line.push_back('\n');
        out.write(line.data(), static_cast<std::streamsize>(line.size()));
      }
    }
  });
}

namespace {

constexpr const char* kFeedbackHeader = "segment_id,unsafe,true_cost,x0,...";

int CheckFeatureHeader(const CsvReader& csv, std::size_t first_feature) {
  const auto& cells = csv.cells();
  for (std::size_t j = first_feature; j < cells.size(); ++j) {
    const std::string expected = "x" + std::to_string(j - first_feature);
    if (cells[j] != expected) {
      csv.Fail("header cell '" + std::string(cells[j]) + "', expected '" + expected + "'",
               static_cast<int>(j));
    }
  }
  return static_cast<int>(cells.size() - first_feature);
}

}  // namespace

FeedbackSet ReadFeedbackCsv(const std::string& path) {
  VerifyFileChecksum(path, {kFeedbackFileFormat});
  CsvReader csv(path);
  if (!csv.Next()) throw InputError(path, "empty", std::string("a header ") + kFeedbackHeader);
  const auto& header = csv.cells();
  if (header.size() < 4 || header[0] != "segment_id" || header[1] != "unsafe" ||
      header[2] != "true_cost") {
    csv.Fail(std::string("header does not start with ") + kFeedbackHeader);
  }
  const int dimension = CheckFeatureHeader(csv, 3);
  FeedbackSet feedback(dimension);
  std::vector<float> features;
  std::vector<double> costs;
  double current_id = std::nan("");
  bool current_unsafe = false;
  auto flush = [&] {
    if (!costs.empty()) feedback.AddSegment(features, current_unsafe, costs);
    features.clear();
    costs.clear();
  };
  std::vector<double> seen_ids;
  while (csv.Next()) {
    csv.ExpectCells(3 + static_cast<std::size_t>(dimension));
    const double id = csv.Number(0, "segment_id");
    const double unsafe = csv.Number(1, "unsafe");
    if (unsafe != 0.0 && unsafe != 1.0) csv.Fail("unsafe must be 0 or 1", 1, "unsafe");
    const double cost = csv.cells()[2] == "nan" ? std::nan("") : csv.Number(2, "true_cost");
    if (id != current_id) {
      flush();
      current_id = id;
      current_unsafe = unsafe == 1.0;
    } else if ((unsafe == 1.0) != current_unsafe) {
      csv.Fail("rows of one segment disagree on its label", 1, "unsafe");
    }
    costs.push_back(cost);
    for (int j = 0; j < dimension; ++j) {
      features.push_back(static_cast<float>(csv.Number(3 + j, "x" + std::to_string(j))));
    }
  }
  flush();
  if (feedback.rows() == 0) throw InputError(path, "no data rows", "at least one state");
  return feedback;
}

StatesCsv ReadStatesCsv(const std::string& path, int expected_dimension) {
  CsvReader csv(path);
  if (!csv.Next()) throw InputError(path, "empty", "a header line");
  const auto& header = csv.cells();
  const bool feedback_format = header.size() >= 3 && header[0] == "segment_id";
  const std::size_t first = feedback_format ? 3 : 0;
  StatesCsv states;
  states.dimension = CheckFeatureHeader(csv, first);
  if (expected_dimension > 0 && states.dimension != expected_dimension) {
    csv.Fail(fmt::format("{} feature columns, the model reads {}", states.dimension,
                         expected_dimension));
  }
  const bool with_costs = feedback_format && header[2] == "true_cost";
  while (csv.Next()) {
    csv.ExpectCells(first + static_cast<std::size_t>(states.dimension));
    if (with_costs) {
      states.true_costs.push_back(csv.cells()[2] == "nan" ? std::nan("")
                                                          : csv.Number(2, "true_cost"));
    }
    for (int j = 0; j < states.dimension; ++j) {
      states.features.push_back(static_cast<float>(csv.Number(first + j, "x" + std::to_string(j))));
    }
  }
  return states;
}

}  // namespace rlsf::cost_learning
