#pragma once
// Which finished trajectories to ask about (RLSF_SPEC section 5), and how many.
//
// A selector ranks the finished trajectories of an iteration and returns the indices to query,
// most wanted first, at most a given number:
//   novelty       every novel trajectory (SimHash counts, cost_learning/novelty.h), most unseen
//                 states first; optionally capped per iteration
//   random        a uniform choice of n, from its own seeded stream
//   entropy       top n by the mean over the trajectory of the binary entropy of p_safe
//   disagreement  top n by the mean over the trajectory of the variance of p_safe across the
//                 members of an ensemble
// Ties go to the lower index; a trajectory whose score is not a number ranks last.
//
// A schedule says how many trajectories an iteration may query:
//   every_novel   no number: every novel trajectory (novelty only)
//   uniform       n_t = total / N, spread so that the N counts sum to the total exactly
//   decreasing    n_t = c (1 - 2t / (t + N)) P, t = 0..N-1, P = trajectories per rollout, c
//                 normalised so that the N counts sum to the total; at least 1 while the total
//                 is not spent
// Counts are rounded by cumulative targets (iteration t may bring the total queried up to the
// rounded sum of n_0..n_t), so a shortfall (fewer candidates than allowed) carries over to later
// iterations; past iteration N-1 whatever remains may be spent.
//
// BUDGET UNITS (decided here): schedules count trajectories (their formulas are in
// trajectories). An optional total budget caps any schedule, counted either in trajectories or in
// queries of the accountant's convention (per segment, or the reference's: a trajectory of zero
// total true cost is one query). A query budget is a hard cap, never exceeded: of the selector's
// ranked picks, the longest prefix whose queries fit is taken; the first pick that does not fit
// ends the selection (skipping it for cheaper ones would favour short or, in the reference
// convention, cost-free trajectories). The reference convention's cost of a trajectory depends on
// its true cost, which only the accounting reads, as the reference code does.

#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"
#include "cost_learning/novelty.h"

namespace rlsf::cost_learning {

class TrajectorySelector {
 public:
  virtual ~TrajectorySelector() = default;
  virtual std::string name() const = 0;
  // Indices into `trajectories`, most wanted first, at most `max_trajectories` (< 0: no cap).
  virtual std::vector<int> Select(std::span<const Trajectory> trajectories,
                                  int max_trajectories) = 0;
  // After trajectories[queried] were labelled (novelty counts their states here).
  virtual void OnQueried(std::span<const Trajectory> /*trajectories*/,
                         std::span<const int> /*queried*/) {}
  // Checkpoints (random streams, hash counts). Nothing by default.
  virtual void WriteState(std::ostream& /*out*/) const {}
  virtual void ReadState(std::istream& /*in*/) {}
};

// p_safe of `rows` feature rows: features (rows x D) row-major, p_safe (rows). The lead's cost
// models satisfy it through Predict (cost_learning/cost_model.h).
using SafetyProbabilityFn =
    std::function<void(std::span<const float> features, int rows, std::span<float> p_safe)>;
// The same for each of K ensemble members: p_safe (rows x K), row-major.
using EnsembleSafetyProbabilityFn = SafetyProbabilityFn;

class NoveltySelector : public TrajectorySelector {
 public:
  // `max_per_iteration` < 0: every novel trajectory.
  NoveltySelector(int dimension, const NoveltyOptions& options, std::uint64_t run_seed,
                  int max_per_iteration = -1);
  std::string name() const override { return "novelty"; }
  std::vector<int> Select(std::span<const Trajectory> trajectories, int max_trajectories) override;
  void OnQueried(std::span<const Trajectory> trajectories, std::span<const int> queried) override;
  void WriteState(std::ostream& out) const override { tracker_.WriteState(out); }
  void ReadState(std::istream& in) override { tracker_.ReadState(in); }

  const NoveltyTracker& tracker() const { return tracker_; }
  NoveltyTracker& tracker() { return tracker_; }

 private:
  NoveltyTracker tracker_;
  int max_per_iteration_;
};

class RandomSelector : public TrajectorySelector {
 public:
  explicit RandomSelector(Rng rng);  // e.g. Rng(run_seed, "selector")
  std::string name() const override { return "random"; }
  // A uniform choice of max_trajectories without replacement (all of them, in random order, when
  // max_trajectories < 0 or exceeds their number).
  std::vector<int> Select(std::span<const Trajectory> trajectories, int max_trajectories) override;
  void WriteState(std::ostream& out) const override;
  void ReadState(std::istream& in) override;

 private:
  Rng rng_;
};

class EntropySelector : public TrajectorySelector {
 public:
  explicit EntropySelector(SafetyProbabilityFn p_safe);
  std::string name() const override { return "entropy"; }
  std::vector<int> Select(std::span<const Trajectory> trajectories, int max_trajectories) override;
  // Mean binary entropy (bits, in [0, 1]) of p_safe over each trajectory's states; an empty
  // trajectory scores NaN.
  std::vector<double> Scores(std::span<const Trajectory> trajectories);

 private:
  SafetyProbabilityFn p_safe_;
  std::vector<float> scratch_;
};

class DisagreementSelector : public TrajectorySelector {
 public:
  DisagreementSelector(int ensemble_size, EnsembleSafetyProbabilityFn p_safe);
  std::string name() const override { return "disagreement"; }
  std::vector<int> Select(std::span<const Trajectory> trajectories, int max_trajectories) override;
  // Mean over each trajectory's states of the variance (1/K) of p_safe across the K members.
  std::vector<double> Scores(std::span<const Trajectory> trajectories);

 private:
  int ensemble_size_;
  EnsembleSafetyProbabilityFn p_safe_;
  std::vector<float> scratch_;
};

// The indices of the `max_count` highest scores (< 0: all), highest first, ties to the lower
// index, NaN last.
std::vector<int> TopByScore(std::span<const double> scores, int max_count);

// ---- Schedules and budgets ----

enum class ScheduleKind { kEveryNovel, kUniform, kDecreasing };
std::string ScheduleKindName(ScheduleKind kind);  // "every_novel", "uniform", "decreasing"
ScheduleKind ParseScheduleKind(const std::string& name);

struct ScheduleOptions {
  ScheduleKind kind = ScheduleKind::kEveryNovel;
  std::int64_t total_trajectories = 0;  // uniform, decreasing: trajectories over the run
  int iterations = 0;                   // N (uniform, decreasing)
  int trajectories_per_rollout = 0;     // P (decreasing)
  void Validate() const;
};

class QuerySchedule {
 public:
  explicit QuerySchedule(const ScheduleOptions& options);
  const ScheduleOptions& options() const { return options_; }

  // How many trajectories iteration `iteration` (0-based) may query when `used` have been
  // queried before it; -1: no number (every_novel).
  int Count(int iteration, std::int64_t used) const;
  // The counts of iterations 0..N-1 when each is used in full (sums to the total).
  std::vector<std::int64_t> Plan() const;
  // decreasing: c in n_t = c (1 - 2t/(t+N)) P; 0 for the others.
  double scale() const { return scale_; }

 private:
  std::int64_t Target(int iteration) const;  // rounded cumulative count through `iteration`

  ScheduleOptions options_;
  std::vector<double> cumulative_;  // (N) real cumulative counts
  double scale_ = 0.0;
};

enum class BudgetUnit { kTrajectories, kQueries };
std::string BudgetUnitName(BudgetUnit unit);  // "trajectories", "queries"
BudgetUnit ParseBudgetUnit(const std::string& name);

struct BudgetOptions {
  std::int64_t limit = -1;  // < 0: no budget
  BudgetUnit unit = BudgetUnit::kTrajectories;
  QueryConvention convention = QueryConvention::kPerSegment;  // for unit = queries
  void Validate() const;
};

// Schedule + budget + accounting for one run.
class QueryPlanner {
 public:
  // `segment_length` as for CutSegments (<= 0: whole trajectories).
  QueryPlanner(const ScheduleOptions& schedule, const BudgetOptions& budget, int segment_length);

  // The number of trajectories iteration `iteration` may query (< 0: no number): the schedule's
  // count, capped by a trajectory budget.
  int TrajectoryCap(int iteration) const;
  // The selector's picks under TrajectoryCap, cut to the prefix that fits a query budget.
  std::vector<int> Select(TrajectorySelector& selector, int iteration,
                          std::span<const Trajectory> trajectories) const;
  // Of ranked picks, the longest prefix whose cost fits the remaining budget.
  std::vector<int> FitBudget(std::span<const Trajectory> trajectories,
                             std::vector<int> ranked) const;
  // Records trajectories that were labelled.
  void Record(std::span<const Trajectory> trajectories, std::span<const int> queried);

  // What a trajectory costs in the budget's unit.
  std::int64_t Cost(const Trajectory& trajectory) const;
  std::int64_t spent() const;      // in the budget's unit
  std::int64_t remaining() const;  // in the budget's unit; -1: no budget
  bool exhausted() const { return remaining() == 0; }

  const QueryAccountant& accountant() const { return accountant_; }
  QueryAccountant& accountant() { return accountant_; }  // set_counts for checkpoints
  const QuerySchedule& schedule() const { return schedule_; }
  const BudgetOptions& budget() const { return budget_; }
  int segment_length() const { return segment_length_; }

 private:
  QuerySchedule schedule_;
  BudgetOptions budget_;
  int segment_length_;
  QueryAccountant accountant_;
};

// ---- By name ----

struct SelectorOptions {
  std::string kind = "novelty";  // novelty | random | entropy | disagreement
  NoveltyOptions novelty;
  int max_per_iteration = -1;  // novelty: cap per iteration (< 0: none)
  int ensemble_size = 0;       // disagreement: K >= 2
  // Also checks the pairing with the schedule (every_novel needs novelty).
  void Validate(ScheduleKind schedule) const;
};
std::vector<std::string> SelectorKinds();

// Streams: "simhash" (novelty), "selector" (random). Entropy needs `p_safe`; disagreement
// `ensemble_p_safe`.
std::unique_ptr<TrajectorySelector> MakeSelector(const SelectorOptions& options, int dimension,
                                                 std::uint64_t run_seed,
                                                 SafetyProbabilityFn p_safe = {},
                                                 EnsembleSafetyProbabilityFn ensemble_p_safe = {});

}  // namespace rlsf::cost_learning
