#include "cost_learning/selectors.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <istream>
#include <limits>
#include <numeric>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {

std::vector<int> TopByScore(std::span<const double> scores, int max_count) {
  std::vector<int> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  // NaN ranks last: compare (is a number, score) lexicographically.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const bool a_number = !std::isnan(scores[a]);
    const bool b_number = !std::isnan(scores[b]);
    if (a_number != b_number) return a_number;
    return a_number && scores[a] > scores[b];
  });
  if (max_count >= 0 && static_cast<std::size_t>(max_count) < order.size()) {
    order.resize(static_cast<std::size_t>(max_count));
  }
  return order;
}

namespace {

void CheckTrajectory(const Trajectory& trajectory) {
  RLSF_CHECK(trajectory.dimension > 0 &&
             trajectory.features.size() ==
                 static_cast<std::size_t>(trajectory.length()) * trajectory.dimension)
      << "trajectory features hold " << trajectory.features.size() << " floats for "
      << trajectory.length() << " steps of dimension " << trajectory.dimension;
}

double BinaryEntropyBits(double p) {
  p = std::clamp(p, 0.0, 1.0);
  double h = 0.0;
  if (p > 0.0) h -= p * std::log2(p);
  if (p < 1.0) h -= (1.0 - p) * std::log2(1.0 - p);
  return h;
}

}  // namespace

// ---- Novelty ----

NoveltySelector::NoveltySelector(int dimension, const NoveltyOptions& options,
                                 std::uint64_t run_seed, int max_per_iteration)
    : tracker_(dimension, options, run_seed), max_per_iteration_(max_per_iteration) {}

std::vector<int> NoveltySelector::Select(std::span<const Trajectory> trajectories,
                                         int max_trajectories) {
  // Judged against the counts before this batch (novelty.h, ORDER OF UPDATES).
  std::vector<double> unseen(trajectories.size(), std::nan(""));
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const int count = tracker_.UnseenStates(trajectories[i]);
    if (count >= tracker_.options().min_unseen_states) unseen[i] = count;
  }
  int cap = max_trajectories;
  if (max_per_iteration_ >= 0)
    cap = cap < 0 ? max_per_iteration_ : std::min(cap, max_per_iteration_);
  std::vector<int> picks = TopByScore(unseen, cap);
  // Trajectories that are not novel scored NaN and sort last: drop them.
  while (!picks.empty() && std::isnan(unseen[picks.back()])) picks.pop_back();
  return picks;
}

void NoveltySelector::OnQueried(std::span<const Trajectory> trajectories,
                                std::span<const int> queried) {
  tracker_.AddQueried(trajectories, queried);
}

// ---- Random ----

RandomSelector::RandomSelector(Rng rng) : rng_(rng) {}

std::vector<int> RandomSelector::Select(std::span<const Trajectory> trajectories,
                                        int max_trajectories) {
  const int n = static_cast<int>(trajectories.size());
  const int count = max_trajectories < 0 ? n : std::min(n, max_trajectories);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  // The first `count` steps of a Fisher-Yates shuffle: a uniform choice without replacement.
  for (int i = 0; i < count; ++i) {
    const int j = i + static_cast<int>(rng_.UniformInt(static_cast<std::uint64_t>(n - i)));
    std::swap(order[i], order[j]);
  }
  order.resize(count);
  return order;
}

void RandomSelector::WriteState(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("random_selector");
  writer.Pod(rng_.state());
}

void RandomSelector::ReadState(std::istream& in) {
  BinaryReader reader(in, "random selector state");
  reader.ExpectTag("random_selector");
  rng_.set_state(reader.Pod<Rng::State>("random stream"));
}

// ---- Entropy and disagreement ----

EntropySelector::EntropySelector(SafetyProbabilityFn p_safe) : p_safe_(std::move(p_safe)) {
  RLSF_CHECK(static_cast<bool>(p_safe_)) << "the entropy selector needs a p_safe function";
}

std::vector<double> EntropySelector::Scores(std::span<const Trajectory> trajectories) {
  std::vector<double> scores(trajectories.size(), std::nan(""));
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const Trajectory& trajectory = trajectories[i];
    CheckTrajectory(trajectory);
    const int rows = trajectory.length();
    if (rows == 0) continue;
    scratch_.assign(static_cast<std::size_t>(rows), std::nanf(""));
    p_safe_(trajectory.features, rows, scratch_);
    double sum = 0.0;
    for (const float p : scratch_) sum += std::isnan(p) ? std::nan("") : BinaryEntropyBits(p);
    scores[i] = sum / rows;
  }
  return scores;
}

std::vector<int> EntropySelector::Select(std::span<const Trajectory> trajectories,
                                         int max_trajectories) {
  return TopByScore(Scores(trajectories), max_trajectories);
}

DisagreementSelector::DisagreementSelector(int ensemble_size, EnsembleSafetyProbabilityFn p_safe)
    : ensemble_size_(ensemble_size), p_safe_(std::move(p_safe)) {
  if (ensemble_size < 2) {
    throw InputError("ensemble_size", std::to_string(ensemble_size),
                     "at least 2 members (disagreement needs an ensemble)");
  }
  RLSF_CHECK(static_cast<bool>(p_safe_)) << "the disagreement selector needs a p_safe function";
}

std::vector<double> DisagreementSelector::Scores(std::span<const Trajectory> trajectories) {
  std::vector<double> scores(trajectories.size(), std::nan(""));
  const std::size_t k = static_cast<std::size_t>(ensemble_size_);
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const Trajectory& trajectory = trajectories[i];
    CheckTrajectory(trajectory);
    const int rows = trajectory.length();
    if (rows == 0) continue;
    scratch_.assign(static_cast<std::size_t>(rows) * k, std::nanf(""));
    p_safe_(trajectory.features, rows, scratch_);
    double sum = 0.0;
    for (int r = 0; r < rows; ++r) {
      const float* p = scratch_.data() + static_cast<std::size_t>(r) * k;
      double mean = 0.0;
      for (std::size_t m = 0; m < k; ++m) mean += p[m];
      mean /= static_cast<double>(k);
      double variance = 0.0;
      for (std::size_t m = 0; m < k; ++m) variance += (p[m] - mean) * (p[m] - mean);
      sum += variance / static_cast<double>(k);
    }
    scores[i] = sum / rows;
  }
  return scores;
}

std::vector<int> DisagreementSelector::Select(std::span<const Trajectory> trajectories,
                                              int max_trajectories) {
  return TopByScore(Scores(trajectories), max_trajectories);
}

// ---- Schedules ----

std::string ScheduleKindName(ScheduleKind kind) {
  switch (kind) {
    case ScheduleKind::kEveryNovel:
      return "every_novel";
    case ScheduleKind::kUniform:
      return "uniform";
    case ScheduleKind::kDecreasing:
      return "decreasing";
  }
  return "?";
}

ScheduleKind ParseScheduleKind(const std::string& name) {
  for (const ScheduleKind kind :
       {ScheduleKind::kEveryNovel, ScheduleKind::kUniform, ScheduleKind::kDecreasing}) {
    if (name == ScheduleKindName(kind)) return kind;
  }
  const std::vector<std::string> known = {"every_novel", "uniform", "decreasing"};
  throw InputError(
      "schedule", name,
      "one of " + JoinNames(known) + " (did you mean " + NearestName(name, known) + "?)");
}

void ScheduleOptions::Validate() const {
  if (kind == ScheduleKind::kEveryNovel) return;
  const std::string which = " (the " + ScheduleKindName(kind) + " schedule needs it)";
  if (total_trajectories < 1) {
    throw InputError("total_trajectories", std::to_string(total_trajectories),
                     "an integer >= 1" + which);
  }
  if (iterations < 1) {
    throw InputError("iterations", std::to_string(iterations), "an integer >= 1" + which);
  }
  if (kind == ScheduleKind::kDecreasing && trajectories_per_rollout < 1) {
    throw InputError("trajectories_per_rollout", std::to_string(trajectories_per_rollout),
                     "an integer >= 1" + which);
  }
}

QuerySchedule::QuerySchedule(const ScheduleOptions& options) : options_(options) {
  options_.Validate();
  if (options_.kind == ScheduleKind::kEveryNovel) return;
  const int n = options_.iterations;
  const double total = static_cast<double>(options_.total_trajectories);
  std::vector<double> weights(n, 1.0);
  if (options_.kind == ScheduleKind::kDecreasing) {
    for (int t = 0; t < n; ++t) weights[t] = 1.0 - 2.0 * t / (t + n);
  }
  const double weight_sum = std::accumulate(weights.begin(), weights.end(), 0.0);
  cumulative_.resize(n);
  double running = 0.0;
  for (int t = 0; t < n; ++t) {
    running += weights[t];
    cumulative_[t] = total * running / weight_sum;
  }
  if (options_.kind == ScheduleKind::kDecreasing) {
    scale_ = total / (weight_sum * options_.trajectories_per_rollout);
  }
}

std::int64_t QuerySchedule::Target(int iteration) const {
  const int last = options_.iterations - 1;
  if (iteration >= last) return options_.total_trajectories;
  return static_cast<std::int64_t>(std::llround(cumulative_[iteration]));
}

int QuerySchedule::Count(int iteration, std::int64_t used) const {
  RLSF_CHECK(iteration >= 0 && used >= 0);
  if (options_.kind == ScheduleKind::kEveryNovel) return -1;
  const std::int64_t remaining = options_.total_trajectories - used;
  if (remaining <= 0) return 0;
  std::int64_t n = Target(iteration) - used;
  if (options_.kind == ScheduleKind::kDecreasing) n = std::max<std::int64_t>(n, 1);
  n = std::clamp<std::int64_t>(n, 0, remaining);
  return static_cast<int>(std::min<std::int64_t>(n, INT_MAX));
}

std::vector<std::int64_t> QuerySchedule::Plan() const {
  std::vector<std::int64_t> plan;
  if (options_.kind == ScheduleKind::kEveryNovel) return plan;
  std::int64_t used = 0;
  for (int t = 0; t < options_.iterations; ++t) {
    plan.push_back(Count(t, used));
    used += plan.back();
  }
  return plan;
}

// ---- Budgets ----

std::string BudgetUnitName(BudgetUnit unit) {
  return unit == BudgetUnit::kTrajectories ? "trajectories" : "queries";
}

BudgetUnit ParseBudgetUnit(const std::string& name) {
  if (name == "trajectories") return BudgetUnit::kTrajectories;
  if (name == "queries") return BudgetUnit::kQueries;
  throw InputError("budget_unit", name, "trajectories or queries");
}

void BudgetOptions::Validate() const {
  if (limit < -1) {
    throw InputError("budget", std::to_string(limit), "an integer >= 0, or -1 for no budget");
  }
}

QueryPlanner::QueryPlanner(const ScheduleOptions& schedule, const BudgetOptions& budget,
                           int segment_length)
    : schedule_(schedule),
      budget_(budget),
      segment_length_(segment_length),
      accountant_(budget.convention) {
  budget_.Validate();
}

std::int64_t QueryPlanner::spent() const {
  return budget_.unit == BudgetUnit::kTrajectories ? accountant_.counts().trajectories
                                                   : accountant_.charged();
}

std::int64_t QueryPlanner::remaining() const {
  if (budget_.limit < 0) return -1;
  return std::max<std::int64_t>(0, budget_.limit - spent());
}

std::int64_t QueryPlanner::Cost(const Trajectory& trajectory) const {
  if (budget_.unit == BudgetUnit::kTrajectories) return 1;
  const int segments = static_cast<int>(CutSegments(trajectory.length(), segment_length_).size());
  return QueriesForTrajectory(budget_.convention, segments, HasZeroTotalCost(trajectory));
}

int QueryPlanner::TrajectoryCap(int iteration) const {
  int cap = schedule_.Count(iteration, accountant_.counts().trajectories);
  const std::int64_t left = remaining();
  if (left == 0) return 0;
  if (left > 0 && budget_.unit == BudgetUnit::kTrajectories) {
    const int left_int = static_cast<int>(std::min<std::int64_t>(left, INT_MAX));
    cap = cap < 0 ? left_int : std::min(cap, left_int);
  }
  return cap;
}

std::vector<int> QueryPlanner::FitBudget(std::span<const Trajectory> trajectories,
                                         std::vector<int> ranked) const {
  std::int64_t left = remaining();
  if (left < 0) return ranked;
  std::size_t taken = 0;
  for (; taken < ranked.size(); ++taken) {
    const std::int64_t cost = Cost(trajectories[ranked[taken]]);
    if (cost > left) break;  // a hard cap; never skip ahead to cheaper picks
    left -= cost;
  }
  ranked.resize(taken);
  return ranked;
}

std::vector<int> QueryPlanner::Select(TrajectorySelector& selector, int iteration,
                                      std::span<const Trajectory> trajectories) const {
  const int cap = TrajectoryCap(iteration);
  if (cap == 0) return {};
  return FitBudget(trajectories, selector.Select(trajectories, cap));
}

void QueryPlanner::Record(std::span<const Trajectory> trajectories, std::span<const int> queried) {
  for (const int index : queried) {
    RLSF_CHECK(0 <= index && index < static_cast<int>(trajectories.size())) << "index " << index;
    accountant_.AddTrajectory(trajectories[index], segment_length_);
  }
}

// ---- By name ----

std::vector<std::string> SelectorKinds() {
  return {"novelty", "random", "entropy", "disagreement"};
}

namespace {

void CheckSelectorKind(const std::string& kind) {
  const std::vector<std::string> known = SelectorKinds();
  if (std::find(known.begin(), known.end(), kind) == known.end()) {
    throw InputError(
        "selector", kind,
        "one of " + JoinNames(known) + " (did you mean " + NearestName(kind, known) + "?)");
  }
}

}  // namespace

void SelectorOptions::Validate(ScheduleKind schedule) const {
  CheckSelectorKind(kind);
  if (kind == "novelty") novelty.Validate();
  if (kind == "disagreement" && ensemble_size < 2) {
    throw InputError("ensemble_size", std::to_string(ensemble_size),
                     "at least 2 members (disagreement needs an ensemble)");
  }
  if (schedule == ScheduleKind::kEveryNovel && kind != "novelty") {
    throw InputError("schedule", "every_novel",
                     "uniform or decreasing with the " + kind +
                         " selector (every_novel needs the novelty selector)");
  }
}

std::unique_ptr<TrajectorySelector> MakeSelector(const SelectorOptions& options, int dimension,
                                                 std::uint64_t run_seed, SafetyProbabilityFn p_safe,
                                                 EnsembleSafetyProbabilityFn ensemble_p_safe) {
  CheckSelectorKind(options.kind);
  if (options.kind == "novelty") {
    return std::make_unique<NoveltySelector>(dimension, options.novelty, run_seed,
                                             options.max_per_iteration);
  }
  if (options.kind == "random") {
    return std::make_unique<RandomSelector>(Rng(run_seed, "selector"));
  }
  if (options.kind == "entropy") return std::make_unique<EntropySelector>(std::move(p_safe));
  return std::make_unique<DisagreementSelector>(options.ensemble_size, std::move(ensemble_p_safe));
}

}  // namespace rlsf::cost_learning
