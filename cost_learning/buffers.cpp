#include "cost_learning/buffers.h"

#include <fmt/format.h>

#include <algorithm>
#include <istream>
#include <ostream>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {

RowRing::RowRing(int dimension, std::int64_t capacity_rows)
    : dimension_(dimension), capacity_(capacity_rows) {
  RLSF_CHECK(dimension > 0) << "dimension " << dimension;
  RLSF_CHECK(capacity_rows > 0) << "capacity " << capacity_rows;
}

void RowRing::Clear() {
  storage_.clear();
  size_ = 0;
  next_ = 0;
  total_added_ = 0;
}

void RowRing::Add(std::span<const float> rows) {
  RLSF_CHECK(rows.size() % dimension_ == 0)
      << rows.size() << " floats are not rows of " << dimension_;
  const std::int64_t n = static_cast<std::int64_t>(rows.size() / dimension_);
  // Rows that would be overwritten within this call are skipped.
  const std::int64_t skipped = std::max<std::int64_t>(0, n - capacity_);
  total_added_ += skipped;
  const std::size_t d = static_cast<std::size_t>(dimension_);
  std::int64_t i = skipped;
  if (size_ < capacity_) {
    // Growing: the storage is chronological and next_ == size_.
    const std::int64_t grow = std::min(n - i, capacity_ - size_);
    const std::size_t needed = static_cast<std::size_t>(size_ + grow) * d;
    if (needed > storage_.capacity()) {
      // Grow geometrically but never past the capacity (a 2,000,000-row ring must not reserve 2x).
      storage_.reserve(std::min(static_cast<std::size_t>(capacity_) * d,
                                std::max(needed, 2 * storage_.capacity())));
    }
    const auto first = rows.begin() + static_cast<std::ptrdiff_t>(i * d);
    storage_.insert(storage_.end(), first, first + static_cast<std::ptrdiff_t>(grow * d));
    size_ += grow;
    total_added_ += grow;
    next_ = size_ % capacity_;
    i += grow;
  }
  for (; i < n; ++i) {
    std::copy_n(rows.begin() + static_cast<std::ptrdiff_t>(i * d), d,
                storage_.begin() + static_cast<std::ptrdiff_t>(next_ * d));
    next_ = (next_ + 1) % capacity_;
    ++total_added_;
  }
}

std::span<const float> RowRing::rows() const {
  return std::span<const float>(storage_.data(), static_cast<std::size_t>(size_) * dimension_);
}

std::span<const float> RowRing::row(std::int64_t storage_index) const {
  RLSF_CHECK(0 <= storage_index && storage_index < size_) << "row " << storage_index;
  return rows().subspan(static_cast<std::size_t>(storage_index) * dimension_, dimension_);
}

std::int64_t RowRing::StorageIndexOfAge(std::int64_t i) const {
  RLSF_CHECK(0 <= i && i < size_) << "age " << i;
  return size_ < capacity_ ? i : (next_ + i) % capacity_;
}

void RowRing::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("row_ring");
  writer.Pod<std::int32_t>(dimension_);
  writer.Pod<std::int64_t>(capacity_);
  writer.Pod<std::int64_t>(size_);
  writer.Pod<std::int64_t>(next_);
  writer.Pod<std::int64_t>(total_added_);
  writer.Vector(storage_);
}

void RowRing::Read(std::istream& in, const char* what) {
  BinaryReader reader(in, what);
  reader.ExpectTag("row_ring");
  const auto dimension = reader.Pod<std::int32_t>("dimension");
  if (dimension != dimension_) {
    throw InputError(std::string(what) + ": dimension", std::to_string(dimension),
                     std::to_string(dimension_) + " (the features this run reads)");
  }
  const auto capacity = reader.Pod<std::int64_t>("capacity");
  if (capacity != capacity_) {
    throw InputError(std::string(what) + ": capacity", std::to_string(capacity),
                     std::to_string(capacity_) + " rows (this run's buffer capacity)");
  }
  const auto size = reader.Pod<std::int64_t>("size");
  const auto next = reader.Pod<std::int64_t>("next");
  const auto total_added = reader.Pod<std::int64_t>("total_added");
  if (size < 0 || size > capacity) reader.Corrupt("size", std::to_string(size));
  if (next < 0 || next >= capacity || (size < capacity && next != size % capacity)) {
    reader.Corrupt("next", std::to_string(next));
  }
  if (total_added < size) reader.Corrupt("total_added", std::to_string(total_added));
  const std::uint64_t expected = static_cast<std::uint64_t>(size) * dimension_;
  std::vector<float> storage = reader.Vector<float>("rows", expected);
  if (storage.size() != expected) {
    reader.Corrupt(
        "rows", std::to_string(storage.size()) + " floats for " + std::to_string(size) + " rows");
  }
  storage_ = std::move(storage);
  size_ = size;
  next_ = next;
  total_added_ = total_added;
}

void FeedbackBufferOptions::Validate() const {
  if (safe_capacity_rows < 1) {
    throw InputError("safe_capacity_rows", std::to_string(safe_capacity_rows), "at least 1 row");
  }
  if (unsafe_capacity_rows < 1) {
    throw InputError("unsafe_capacity_rows", std::to_string(unsafe_capacity_rows),
                     "at least 1 row");
  }
}

namespace {
const FeedbackBufferOptions& Validated(const FeedbackBufferOptions& options) {
  options.Validate();
  return options;
}
}  // namespace

FeedbackBuffers::FeedbackBuffers(int dimension, const FeedbackBufferOptions& options)
    : safe_(dimension, Validated(options).safe_capacity_rows),
      unsafe_(dimension, options.unsafe_capacity_rows) {}

void FeedbackBuffers::AddSegment(std::span<const float> features, bool unsafe) {
  (unsafe ? unsafe_ : safe_).Add(features);
}

void FeedbackBuffers::AddLabelledSegments(std::span<const SegmentQuery> queries,
                                          std::span<const std::uint8_t> unsafe_labels) {
  RLSF_CHECK(queries.size() == unsafe_labels.size())
      << queries.size() << " segments, " << unsafe_labels.size() << " labels";
  for (const SegmentQuery& query : queries) {
    if (query.dimension() != dimension()) {
      throw InputError("segment features: dimension", std::to_string(query.dimension()),
                       std::to_string(dimension()) + " (the feedback buffers' dimension)");
    }
  }
  for (std::size_t i = 0; i < queries.size(); ++i) {
    AddSegment(queries[i].features(), unsafe_labels[i] != 0);
  }
}

std::span<const float> FeedbackBuffers::row(BufferRowRef ref) const {
  return (ref.unsafe ? unsafe_ : safe_).row(ref.index);
}

void FeedbackBuffers::SampleMinibatch(Rng& rng, int batch_size,
                                      std::vector<BufferRowRef>* refs) const {
  RLSF_CHECK(batch_size >= 0);
  const std::uint64_t n_safe = static_cast<std::uint64_t>(safe_size());
  const std::uint64_t total = n_safe + static_cast<std::uint64_t>(unsafe_size());
  RLSF_CHECK(total > 0 || batch_size == 0) << "sampling from empty feedback buffers";
  refs->resize(static_cast<std::size_t>(batch_size));
  for (BufferRowRef& ref : *refs) {
    const std::uint64_t j = rng.UniformInt(total);
    ref.unsafe = j >= n_safe;
    ref.index = static_cast<std::int64_t>(ref.unsafe ? j - n_safe : j);
  }
}

void FeedbackBuffers::Gather(std::span<const BufferRowRef> refs, std::span<float> features,
                             std::span<std::uint8_t> unsafe) const {
  const std::size_t d = static_cast<std::size_t>(dimension());
  RLSF_CHECK(features.size() == refs.size() * d && unsafe.size() == refs.size());
  for (std::size_t i = 0; i < refs.size(); ++i) {
    const std::span<const float> source = row(refs[i]);
    std::copy(source.begin(), source.end(), features.begin() + static_cast<std::ptrdiff_t>(i * d));
    unsafe[i] = refs[i].unsafe ? 1 : 0;
  }
}

void FeedbackBuffers::WriteState(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("feedback_buffers");
  writer.Pod<std::int32_t>(1);  // format version
  safe_.Write(out);
  unsafe_.Write(out);
}

void FeedbackBuffers::ReadState(std::istream& in) {
  BinaryReader reader(in, "feedback buffers");
  reader.ExpectTag("feedback_buffers");
  const auto version = reader.Pod<std::int32_t>("version");
  if (version != 1) reader.Corrupt("version", std::to_string(version));
  // Read into fresh rings so that a failure leaves the buffers as they were.
  RowRing safe(dimension(), safe_.capacity());
  RowRing unsafe(dimension(), unsafe_.capacity());
  safe.Read(in, "feedback buffers: D_g (safe)");
  unsafe.Read(in, "feedback buffers: D_b (unsafe)");
  safe_ = std::move(safe);
  unsafe_ = std::move(unsafe);
}

}  // namespace rlsf::cost_learning
