#pragma once
// Novelty of trajectories by SimHash counts (RLSF_SPEC section 5).
//
//   x_hat = clip((x - mean) / sqrt(var + 1e-8), -clip, clip)   running mean/variance over the
//                                                             states queried so far (identity
//                                                             before the first one)
//   h(x)  = the m sign bits of A x_hat, bit i = [(A x_hat)_i > 0], as an integer
//   A     = (m x D), entries N(0, 1), drawn once from the run's seed (stream "simhash")
//   N(h)  = how many queried states had code h
//
// A finished trajectory is novel iff at least e of its states (duplicates count separately) have
// N(h(s)) = 0.
//
// ORDER OF UPDATES (decided here): within an iteration, the novelty of every finished trajectory
// is judged against the normaliser and the counts as they were before the iteration, so two
// similar trajectories of one batch can both be novel. After querying, AddQueried updates first
// the normaliser with the states of all queried trajectories, then hashes those states with the
// updated normaliser and increments their counts. Hashing with the same normaliser the next
// judgement uses means that a trajectory identical to one just queried is not novel.
//
// The normaliser accumulates in double (Chan/Welford), so millions of float states lose no
// precision; codes are computed in double too.

#include <cstdint>
#include <iosfwd>
#include <span>
#include <unordered_map>
#include <vector>

#include "core/random.h"
#include "cost_learning/feedback.h"

namespace rlsf::cost_learning {

struct NoveltyOptions {
  int hash_bits = 12;         // m (the reference runs used 15); at most 64
  int min_unseen_states = 1;  // e
  double clip = 10.0;         // |x_hat| after normalising
  void Validate() const;      // InputError naming the field
};

// Running mean and (population) variance per feature.
class RunningNormalizer {
 public:
  explicit RunningNormalizer(int dimension);

  void Update(std::span<const float> rows);  // (n x dimension)
  int dimension() const { return static_cast<int>(mean_.size()); }
  std::int64_t count() const { return count_; }
  std::span<const double> mean() const { return mean_; }  // 0 before any row
  double variance(int j) const;                           // 1 before any row
  // x_hat = clip((x - mean) / sqrt(var + 1e-8), -clip, clip); x and x_hat (dimension).
  void Normalize(std::span<const float> x, double clip, std::span<double> x_hat) const;

  void Write(std::ostream& out) const;
  void Read(std::istream& in, const char* what);  // dimension must match

 private:
  std::int64_t count_ = 0;
  std::vector<double> mean_;
  std::vector<double> m2_;  // sum of squared deviations from the mean
};

class SimHash {
 public:
  // Draws A (bits x dimension) from `rng`.
  SimHash(int dimension, int bits, Rng& rng);
  int dimension() const { return dimension_; }
  int bits() const { return bits_; }
  std::uint64_t Code(std::span<const double> x_hat) const;            // x_hat (dimension)
  std::span<const double> projection() const { return projection_; }  // A, row-major

  void Write(std::ostream& out) const;
  void Read(std::istream& in, const char* what);  // dimension and bits must match

 private:
  int dimension_;
  int bits_;
  std::vector<double> projection_;
};

class NoveltyTracker {
 public:
  // A is drawn from Rng(run_seed, "simhash").
  NoveltyTracker(int dimension, const NoveltyOptions& options, std::uint64_t run_seed);

  int dimension() const { return hash_.dimension(); }
  const NoveltyOptions& options() const { return options_; }
  const SimHash& hash() const { return hash_; }
  const RunningNormalizer& normalizer() const { return normalizer_; }

  // h(s) under the current normaliser.
  std::uint64_t Code(std::span<const float> state) const;
  std::int64_t Count(std::uint64_t code) const;
  std::size_t distinct_codes() const { return counts_.size(); }
  std::int64_t counted_states() const { return counted_states_; }

  // States of `states` (n x dimension) whose code has count 0.
  int UnseenStates(std::span<const float> states) const;
  int UnseenStates(const Trajectory& trajectory) const;
  bool IsNovel(const Trajectory& trajectory) const;

  // After querying: the queried trajectories' states update the normaliser, then the counts
  // (see ORDER OF UPDATES above).
  void AddQueried(std::span<const Trajectory> trajectories, std::span<const int> queried);
  void AddQueriedStates(std::span<const float> states);  // (n x dimension), one batch

  // Checkpoints: A, the normaliser and the counts. ReadState throws InputError on a corrupt
  // stream or another dimension or number of bits, leaving the tracker unchanged.
  void WriteState(std::ostream& out) const;
  void ReadState(std::istream& in);

 private:
  void CheckDimension(const Trajectory& trajectory) const;
  void CountStates(std::span<const float> states);

  NoveltyOptions options_;
  SimHash hash_;
  RunningNormalizer normalizer_;
  std::unordered_map<std::uint64_t, std::int64_t> counts_;
  std::int64_t counted_states_ = 0;
};

}  // namespace rlsf::cost_learning
