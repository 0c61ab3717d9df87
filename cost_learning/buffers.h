#pragma once
// The feedback buffers D_g (states of safe segments) and D_b (states of unsafe segments),
// RLSF_SPEC section 3: two FIFO rings of feature rows with a capacity each (the reference holds
// 2,000,000 states in each). When a ring is full the oldest rows are overwritten first.
//
// The surrogate loss does not depend on the order of the rows, so a full-batch fitter reads the
// occupied storage as is: safe_rows() is (safe_size x dimension), row-major, in storage order
// (chronological until the ring first wraps, rotated after). Storage grows as rows arrive, up to
// the capacity, so a large capacity costs nothing until it is used.

#include <cstdint>
#include <iosfwd>
#include <span>
#include <vector>

#include "core/random.h"
#include "cost_learning/evaluators.h"

namespace rlsf::cost_learning {

// A FIFO ring of rows of `dimension` floats.
class RowRing {
 public:
  RowRing(int dimension, std::int64_t capacity_rows);

  // Appends rows (n x dimension); when full, overwrites the oldest. More rows than the capacity
  // keep only the last capacity_rows of them.
  void Add(std::span<const float> rows);
  void Clear();

  int dimension() const { return dimension_; }
  std::int64_t capacity() const { return capacity_; }
  std::int64_t size() const { return size_; }
  std::int64_t total_added() const { return total_added_; }  // including the evicted ones
  std::span<const float> rows() const;                       // (size x dimension)
  std::span<const float> row(std::int64_t storage_index) const;
  // The storage index of the i-th oldest row held (0: the oldest).
  std::int64_t StorageIndexOfAge(std::int64_t i) const;

  void Write(std::ostream& out) const;
  // Restores a ring written by Write; dimension and capacity must match this one.
  void Read(std::istream& in, const char* what);

 private:
  int dimension_;
  std::int64_t capacity_;
  std::vector<float> storage_;  // (size x dimension), grown up to capacity
  std::int64_t size_ = 0;
  std::int64_t next_ = 0;  // storage index the next row goes to
  std::int64_t total_added_ = 0;
};

struct FeedbackBufferOptions {
  std::int64_t safe_capacity_rows = 2'000'000;    // D_g
  std::int64_t unsafe_capacity_rows = 2'000'000;  // D_b
  void Validate() const;                          // both >= 1
};

// A row of D_g (unsafe = false) or D_b (unsafe = true), by storage index.
struct BufferRowRef {
  bool unsafe = false;
  std::int64_t index = 0;
};

class FeedbackBuffers {
 public:
  FeedbackBuffers(int dimension, const FeedbackBufferOptions& options = {});

  // Every state of a segment goes to D_b if it was labelled unsafe, else to D_g.
  void AddSegment(std::span<const float> features, bool unsafe);  // (length x dimension)
  void AddLabelledSegments(std::span<const SegmentQuery> queries,
                           std::span<const std::uint8_t> unsafe_labels);

  int dimension() const { return safe_.dimension(); }
  std::int64_t safe_size() const { return safe_.size(); }
  std::int64_t unsafe_size() const { return unsafe_.size(); }
  std::int64_t size() const { return safe_.size() + unsafe_.size(); }
  std::span<const float> safe_rows() const { return safe_.rows(); }      // (n_g x dimension)
  std::span<const float> unsafe_rows() const { return unsafe_.rows(); }  // (n_b x dimension)
  std::span<const float> row(BufferRowRef ref) const;
  const RowRing& safe() const { return safe_; }
  const RowRing& unsafe() const { return unsafe_; }

  // `batch_size` rows drawn uniformly, with replacement, from the union of D_g and D_b, so each
  // buffer's expected share is its share of the rows. Resizes *refs; no allocation once its
  // capacity suffices. Both buffers empty is a programming error.
  void SampleMinibatch(Rng& rng, int batch_size, std::vector<BufferRowRef>* refs) const;
  // Copies the referenced rows into `features` (refs.size() x dimension) and their labels into
  // `unsafe` (refs.size()).
  void Gather(std::span<const BufferRowRef> refs, std::span<float> features,
              std::span<std::uint8_t> unsafe) const;

  // Checkpoints: the full state (both rings, storage order included, so that sampling after a
  // restore draws the same rows). ReadState throws InputError on a corrupt or truncated stream or
  // one written with another dimension or capacity; the buffers are unchanged then.
  void WriteState(std::ostream& out) const;
  void ReadState(std::istream& in);

 private:
  RowRing safe_;
  RowRing unsafe_;
};

}  // namespace rlsf::cost_learning
