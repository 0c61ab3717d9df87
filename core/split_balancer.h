#pragma once
// The split of n items (a vector env's slots) into contiguous parts, one per thread of a pool, that
// makes the parts finish together, learnt from timings of calls.
//
//   SplitBalancer split(64, 2);        // parts [0, 32) and [32, 64)
//   ... a call: part p starts at starts[p] and ends at ends[p], in seconds since the caller
//   split.Update(starts, ends);        // started the call
//   split.begin(1);                    // where part 1 starts now
//
// Why: on a machine whose cores are shared with other work, one thread may step its items faster
// than another (the other's core runs someone else's process beside it), items may cost more in
// one part than in another (episodes that reset, states that cost more to step), and a thread
// other than the caller starts a call late (the job's cache line has to reach its core: 0.1 us,
// 0.3 us or more when the cores' exchanges are slow). Near-equal parts then make the caller wait
// for the slowest thread at every call. The model: part p's items cost c_p each (its duration
// over its size) and part p starts o_p after the call does, so it ends at o_p + n_p c_p; the sizes
// that make these equal with sum n_p = n are n_p = (T - o_p) / c_p. (The call ends when the last
// part's done mark reaches the caller; the caller pays that trip whichever part ends last, since
// it reads a line another core wrote either way, so it does not enter the split.) c_p and o_p are
// the medians of the last kHistory calls' measurements, so that one call slowed down by an
// interrupt or a preemption does not move the split. The split moves to the new sizes (rounded;
// at least one item a part, so that every part's speed stays measured) only when two calls in a
// row ask for the same sizes and they shorten the model's call, max_p o_p + n_p c_p, by kMinGain
// or more: moving items moves their data from one core's cache to another's, and the timings'
// noise should not move them back and forth. Every kFreeMoveEvery-th call any gain will do, so
// that a split left behind by a disturbance that has passed returns to the model's choice.
// Nothing here reads a clock: the caller measures.

#include <cstddef>
#include <span>
#include <vector>

namespace rlsf {

class SplitBalancer {
 public:
  // items >= parts >= 1 (checked). Starts from near-equal parts: part p is
  // [items * p / parts, items * (p + 1) / parts).
  SplitBalancer(int items, int parts);

  int items() const { return items_; }
  int parts() const { return static_cast<int>(bounds_.size()) - 1; }
  // Part p is [begin(p), begin(p + 1)); begin(0) = 0, begin(parts()) = items().
  int begin(int p) const { return bounds_[static_cast<std::size_t>(p)]; }
  int size(int p) const { return begin(p + 1) - begin(p); }

  // One call's timings, in seconds since the caller started the call: when each part started and
  // ended (parts() values each; part 0 is the caller's). Returns whether a boundary moved.
  // Negative starts or durations (clock reads out of order) count as zero.
  bool Update(std::span<const double> starts, std::span<const double> ends);

  // Back to near-equal parts, forgetting the timings.
  void Reset();

  static constexpr std::size_t kHistory = 5;         // calls whose median timings make the model
  static constexpr double kMinGain = 0.10;           // the share of a call a move must save
  static constexpr std::size_t kFreeMoveEvery = 64;  // calls: then any gain will do

 private:
  // The model's duration of a call split at `bounds`.
  double Makespan(std::span<const int> bounds) const;

  int items_ = 0;
  std::vector<int> bounds_;              // (parts + 1)
  std::vector<int> target_bounds_;       // (parts + 1) scratch
  std::vector<int> last_target_bounds_;  // (parts + 1) the previous call's target
  std::vector<double> cost_;             // (parts) seconds per item
  std::vector<double> offset_;           // (parts) seconds from the call's start to the part's
                                         // start
  std::vector<double> cost_history_;     // (parts x kHistory) the last calls' measurements,
  std::vector<double> offset_history_;   // a ring indexed by num_samples_ % kHistory
  std::size_t num_samples_ = 0;          // calls measured since the last Reset
  std::vector<double> sizes_;            // (parts) scratch
  std::vector<double> scratch_;          // (kHistory) scratch for the medians
  std::vector<char> pinned_;             // (parts) scratch: the parts held at one item
};

}  // namespace rlsf
