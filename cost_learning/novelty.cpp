#include "cost_learning/novelty.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <ostream>
#include <string>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {

namespace {
constexpr double kVarianceEpsilon = 1e-8;
}  // namespace

void NoveltyOptions::Validate() const {
  if (hash_bits < 1 || hash_bits > 64) {
    throw InputError("hash_bits", std::to_string(hash_bits), "an integer in [1, 64]");
  }
  if (min_unseen_states < 1) {
    throw InputError("min_unseen_states", std::to_string(min_unseen_states), "an integer >= 1");
  }
  if (!(clip > 0.0)) throw InputError("clip", fmt::format("{}", clip), "a number > 0");
}

// ---- RunningNormalizer ----

RunningNormalizer::RunningNormalizer(int dimension) : mean_(dimension, 0.0), m2_(dimension, 0.0) {
  RLSF_CHECK(dimension > 0) << "dimension " << dimension;
}

void RunningNormalizer::Update(std::span<const float> rows) {
  const std::size_t d = mean_.size();
  RLSF_CHECK(rows.size() % d == 0) << rows.size() << " floats are not rows of " << d;
  const std::int64_t n = static_cast<std::int64_t>(rows.size() / d);
  if (n == 0) return;
  // The batch's own mean and squared deviations (two passes), merged with the running ones by
  // Chan et al.'s formula: stable however many states have been seen.
  std::vector<double> batch_mean(d, 0.0), batch_m2(d, 0.0);
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) batch_mean[j] += rows[i * d + j];
  }
  for (double& m : batch_mean) m /= static_cast<double>(n);
  for (std::int64_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) {
      const double deviation = rows[i * d + j] - batch_mean[j];
      batch_m2[j] += deviation * deviation;
    }
  }
  const double n_a = static_cast<double>(count_);
  const double n_b = static_cast<double>(n);
  const double total = n_a + n_b;
  for (std::size_t j = 0; j < d; ++j) {
    const double delta = batch_mean[j] - mean_[j];
    mean_[j] += delta * (n_b / total);
    m2_[j] += batch_m2[j] + delta * delta * (n_a * n_b / total);
  }
  count_ += n;
}

double RunningNormalizer::variance(int j) const {
  return count_ == 0 ? 1.0 : m2_[j] / static_cast<double>(count_);
}

void RunningNormalizer::Normalize(std::span<const float> x, double clip,
                                  std::span<double> x_hat) const {
  RLSF_CHECK(x.size() == mean_.size() && x_hat.size() == mean_.size());
  for (std::size_t j = 0; j < mean_.size(); ++j) {
    const double scale = 1.0 / std::sqrt(variance(static_cast<int>(j)) + kVarianceEpsilon);
    x_hat[j] = std::clamp((x[j] - mean_[j]) * scale, -clip, clip);
  }
}

void RunningNormalizer::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("running_normalizer");
  writer.Pod<std::int64_t>(count_);
  writer.Vector(mean_);
  writer.Vector(m2_);
}

void RunningNormalizer::Read(std::istream& in, const char* what) {
  BinaryReader reader(in, what);
  reader.ExpectTag("running_normalizer");
  const auto count = reader.Pod<std::int64_t>("count");
  if (count < 0) reader.Corrupt("count", std::to_string(count));
  std::vector<double> mean = reader.Vector<double>("mean", mean_.size());
  std::vector<double> m2 = reader.Vector<double>("m2", mean_.size());
  if (mean.size() != mean_.size() || m2.size() != mean_.size()) {
    throw InputError(std::string(what) + ": dimension", std::to_string(mean.size()),
                     std::to_string(mean_.size()) + " (the features this run reads)");
  }
  for (std::size_t j = 0; j < m2.size(); ++j) {
    if (!std::isfinite(mean[j]) || !(m2[j] >= 0.0)) {
      reader.Corrupt("statistics", fmt::format("mean {} m2 {} at feature {}", mean[j], m2[j], j));
    }
  }
  count_ = count;
  mean_ = std::move(mean);
  m2_ = std::move(m2);
}

// ---- SimHash ----

SimHash::SimHash(int dimension, int bits, Rng& rng)
    : dimension_(dimension), bits_(bits), projection_(static_cast<std::size_t>(bits) * dimension) {
  RLSF_CHECK(dimension > 0 && bits >= 1 && bits <= 64) << dimension << " x " << bits;
  for (double& a : projection_) a = rng.Normal();
}

std::uint64_t SimHash::Code(std::span<const double> x_hat) const {
  RLSF_CHECK(x_hat.size() == static_cast<std::size_t>(dimension_));
  std::uint64_t code = 0;
  const double* a = projection_.data();
  for (int i = 0; i < bits_; ++i, a += dimension_) {
    double dot = 0.0;
    for (int j = 0; j < dimension_; ++j) dot += a[j] * x_hat[j];
    if (dot > 0.0) code |= std::uint64_t{1} << i;
  }
  return code;
}

void SimHash::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("simhash");
  writer.Pod<std::int32_t>(dimension_);
  writer.Pod<std::int32_t>(bits_);
  writer.Vector(projection_);
}

void SimHash::Read(std::istream& in, const char* what) {
  BinaryReader reader(in, what);
  reader.ExpectTag("simhash");
  const auto dimension = reader.Pod<std::int32_t>("dimension");
  if (dimension != dimension_) {
    throw InputError(std::string(what) + ": dimension", std::to_string(dimension),
                     std::to_string(dimension_) + " (the features this run reads)");
  }
  const auto bits = reader.Pod<std::int32_t>("bits");
  if (bits != bits_) {
    throw InputError(std::string(what) + ": hash_bits", std::to_string(bits),
                     std::to_string(bits_) + " (this run's hash_bits)");
  }
  std::vector<double> projection = reader.Vector<double>("projection", projection_.size());
  if (projection.size() != projection_.size()) {
    reader.Corrupt("projection", std::to_string(projection.size()) + " entries");
  }
  for (const double a : projection) {
    if (!std::isfinite(a)) reader.Corrupt("projection", fmt::format("entry {}", a));
  }
  projection_ = std::move(projection);
}

// ---- NoveltyTracker ----

namespace {
const NoveltyOptions& Validated(const NoveltyOptions& options) {
  options.Validate();
  return options;
}
Rng SimHashStream(std::uint64_t run_seed) { return Rng(run_seed, "simhash"); }
}  // namespace

NoveltyTracker::NoveltyTracker(int dimension, const NoveltyOptions& options, std::uint64_t run_seed)
    : options_(Validated(options)),
      hash_([&] {
        Rng rng = SimHashStream(run_seed);
        return SimHash(dimension, options.hash_bits, rng);
      }()),
      normalizer_(dimension) {}

std::uint64_t NoveltyTracker::Code(std::span<const float> state) const {
  std::vector<double> x_hat(dimension());
  normalizer_.Normalize(state, options_.clip, x_hat);
  return hash_.Code(x_hat);
}

std::int64_t NoveltyTracker::Count(std::uint64_t code) const {
  const auto found = counts_.find(code);
  return found == counts_.end() ? 0 : found->second;
}

int NoveltyTracker::UnseenStates(std::span<const float> states) const {
  const std::size_t d = static_cast<std::size_t>(dimension());
  RLSF_CHECK(states.size() % d == 0);
  std::vector<double> x_hat(d);
  int unseen = 0;
  for (std::size_t offset = 0; offset < states.size(); offset += d) {
    normalizer_.Normalize(states.subspan(offset, d), options_.clip, x_hat);
    if (counts_.find(hash_.Code(x_hat)) == counts_.end()) ++unseen;
  }
  return unseen;
}

void NoveltyTracker::CheckDimension(const Trajectory& trajectory) const {
  if (trajectory.dimension != dimension()) {
    throw InputError("trajectory.dimension", std::to_string(trajectory.dimension),
                     std::to_string(dimension()) + " (the novelty hash's dimension)");
  }
  RLSF_CHECK(trajectory.features.size() ==
             static_cast<std::size_t>(trajectory.length()) * trajectory.dimension);
}

int NoveltyTracker::UnseenStates(const Trajectory& trajectory) const {
  CheckDimension(trajectory);
  return UnseenStates(std::span<const float>(trajectory.features));
}

bool NoveltyTracker::IsNovel(const Trajectory& trajectory) const {
  return UnseenStates(trajectory) >= options_.min_unseen_states;
}

void NoveltyTracker::CountStates(std::span<const float> states) {
  const std::size_t d = static_cast<std::size_t>(dimension());
  std::vector<double> x_hat(d);
  for (std::size_t offset = 0; offset < states.size(); offset += d) {
    normalizer_.Normalize(states.subspan(offset, d), options_.clip, x_hat);
    ++counts_[hash_.Code(x_hat)];
    ++counted_states_;
  }
}

void NoveltyTracker::AddQueried(std::span<const Trajectory> trajectories,
                                std::span<const int> queried) {
  for (const int index : queried) {
    RLSF_CHECK(0 <= index && index < static_cast<int>(trajectories.size())) << "index " << index;
    CheckDimension(trajectories[index]);
  }
  for (const int index : queried) normalizer_.Update(trajectories[index].features);
  for (const int index : queried) CountStates(trajectories[index].features);
}

void NoveltyTracker::AddQueriedStates(std::span<const float> states) {
  RLSF_CHECK(states.size() % static_cast<std::size_t>(dimension()) == 0);
  normalizer_.Update(states);
  CountStates(states);
}

void NoveltyTracker::WriteState(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("novelty_tracker");
  writer.Pod<std::int32_t>(1);  // format version
  hash_.Write(out);
  normalizer_.Write(out);
  // Sorted, so that one state always gives the same bytes.
  std::vector<std::pair<std::uint64_t, std::int64_t>> sorted(counts_.begin(), counts_.end());
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::uint64_t> codes;
  std::vector<std::int64_t> counts;
  codes.reserve(sorted.size());
  counts.reserve(sorted.size());
  for (const auto& [code, count] : sorted) {
    codes.push_back(code);
    counts.push_back(count);
  }
  writer.Pod<std::int64_t>(counted_states_);
  writer.Vector(codes);
  writer.Vector(counts);
}

void NoveltyTracker::ReadState(std::istream& in) {
  BinaryReader reader(in, "novelty tracker");
  reader.ExpectTag("novelty_tracker");
  const auto version = reader.Pod<std::int32_t>("version");
  if (version != 1) reader.Corrupt("version", std::to_string(version));
  SimHash hash = hash_;
  hash.Read(in, "novelty tracker: simhash");
  RunningNormalizer normalizer(dimension());
  normalizer.Read(in, "novelty tracker: normaliser");
  const auto counted_states = reader.Pod<std::int64_t>("counted_states");
  const auto codes = reader.Vector<std::uint64_t>("codes", std::uint64_t{1} << 32);
  const auto counts = reader.Vector<std::int64_t>("counts", codes.size());
  if (counts.size() != codes.size()) {
    reader.Corrupt("counts", fmt::format("{} counts for {} codes", counts.size(), codes.size()));
  }
  std::unordered_map<std::uint64_t, std::int64_t> map;
  map.reserve(codes.size());
  std::int64_t sum = 0;
  const std::uint64_t mask =
      hash.bits() == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << hash.bits()) - 1;
  for (std::size_t i = 0; i < codes.size(); ++i) {
    const std::uint64_t code = codes[i];
    const std::int64_t count = counts[i];
    if (count <= 0 || (code & ~mask) != 0 || !map.emplace(code, count).second) {
      reader.Corrupt("counts", fmt::format("code {} count {}", code, count));
    }
    sum += count;
  }
  if (sum != counted_states) reader.Corrupt("counted_states", std::to_string(counted_states));
  hash_ = std::move(hash);
  normalizer_ = std::move(normalizer);
  counts_ = std::move(map);
  counted_states_ = counted_states;
}

}  // namespace rlsf::cost_learning
