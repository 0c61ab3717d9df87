#include "cost_learning/selectors.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/testing/error_of.h"

namespace rlsf::cost_learning {
namespace {

using ::rlsf::testing::ErrorOf;

// A trajectory whose every one of `length` states is `state`.
Trajectory Constant(const std::vector<float>& state, int length, double cost = 0.0) {
  Trajectory trajectory;
  trajectory.dimension = static_cast<int>(state.size());
  for (int t = 0; t < length; ++t) {
    trajectory.features.insert(trajectory.features.end(), state.begin(), state.end());
  }
  trajectory.true_costs.assign(length, cost);
  return trajectory;
}

Trajectory Concatenate(const std::vector<Trajectory>& parts) {
  Trajectory whole;
  whole.dimension = parts.front().dimension;
  for (const Trajectory& part : parts) {
    whole.features.insert(whole.features.end(), part.features.begin(), part.features.end());
    whole.true_costs.insert(whole.true_costs.end(), part.true_costs.begin(), part.true_costs.end());
  }
  return whole;
}

Trajectory RandomTrajectory(Rng& rng, int length, int dimension, double scale = 1.0) {
  Trajectory trajectory;
  trajectory.dimension = dimension;
  for (int i = 0; i < length * dimension; ++i) {
    trajectory.features.push_back(static_cast<float>(scale * rng.Normal()));
  }
  trajectory.true_costs.assign(length, 0.0);
  return trajectory;
}

// ---- Selectors ----

TEST(TopByScoreTest, HighestFirstTiesToTheLowerIndexNanLast) {
  const std::vector<double> scores = {0.5, std::nan(""), 0.9, 0.5, 0.1};
  EXPECT_EQ(TopByScore(scores, -1), (std::vector<int>{2, 0, 3, 4, 1}));
  EXPECT_EQ(TopByScore(scores, 2), (std::vector<int>{2, 0}));
  EXPECT_EQ(TopByScore(scores, 0), (std::vector<int>{}));
  EXPECT_EQ(TopByScore(scores, 10).size(), 5u);
}

TEST(NoveltySelectorTest, SelectsEveryNovelTrajectoryJudgedBeforeTheBatchIsCounted) {
  Rng rng(2);
  const int d = 3;
  NoveltySelector selector(d, {}, /*run_seed=*/4);
  const Trajectory a = RandomTrajectory(rng, 20, d);
  std::vector<Trajectory> batch = {a, a, Constant({0.1f, 0.2f, 0.3f}, 5)};
  // Nothing counted yet: all three are novel, even the two identical ones (judged against the
  // counts before the batch). The one with the most unseen states first.
  EXPECT_EQ(selector.Select(batch, -1), (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(selector.Select(batch, 2), (std::vector<int>{0, 1}));
  selector.OnQueried(batch, std::vector<int>{0});
  EXPECT_EQ(selector.tracker().counted_states(), 20);

  // Now a is seen; a trajectory made of a's states plus fresh ones is novel.
  Trajectory fresh;
  for (int attempt = 0; attempt < 1000 && fresh.length() < 2; ++attempt) {
    const Trajectory candidate = RandomTrajectory(rng, 1, d, 5.0);
    if (selector.tracker().UnseenStates(candidate) == 1) {
      fresh = fresh.length() == 0 ? candidate : Concatenate({fresh, candidate});
    }
  }
  ASSERT_EQ(fresh.length(), 2);
  const std::vector<float> first_fresh(fresh.step(0).begin(), fresh.step(0).end());
  const Trajectory one_fresh = Concatenate({a, Constant(first_fresh, 1)});
  batch = {a, fresh, one_fresh, a};
  EXPECT_EQ(selector.Select(batch, -1), (std::vector<int>{1, 2}));  // 2 unseen states, then 1
  NoveltySelector capped(d, {}, 4, /*max_per_iteration=*/1);
  capped.OnQueried(std::vector<Trajectory>{a}, std::vector<int>{0});
  EXPECT_EQ(capped.Select(batch, -1), (std::vector<int>{1}));

  // The state round trip keeps the counts.
  std::stringstream state;
  selector.WriteState(state);
  NoveltySelector restored(d, {}, 99);
  restored.ReadState(state);
  EXPECT_EQ(restored.Select(batch, -1), (std::vector<int>{1, 2}));
}

TEST(RandomSelectorTest, UniformChoiceWithoutReplacementReproducibleBySeed) {
  std::vector<Trajectory> batch(10, Constant({0.0f}, 1));
  RandomSelector selector(Rng(1, "selector")), same(Rng(1, "selector"));
  std::vector<int> hits(10, 0);
  const int draws = 10000;
  for (int i = 0; i < draws; ++i) {
    const std::vector<int> picks = selector.Select(batch, 3);
    ASSERT_EQ(picks, same.Select(batch, 3));
    ASSERT_EQ(picks.size(), 3u);
    ASSERT_EQ(std::set<int>(picks.begin(), picks.end()).size(), 3u);
    for (const int p : picks) ++hits[p];
  }
  const double share = 0.3;
  for (const int h : hits) {
    EXPECT_NEAR(static_cast<double>(h) / draws, share,
                4.0 * std::sqrt(share * (1 - share) / draws));
  }
  std::vector<int> all = selector.Select(batch, -1);
  std::sort(all.begin(), all.end());
  std::vector<int> expected(10);
  std::iota(expected.begin(), expected.end(), 0);
  EXPECT_EQ(all, expected);
  EXPECT_EQ(selector.Select(batch, 50).size(), 10u);

  std::stringstream state;
  selector.WriteState(state);
  RandomSelector resumed(Rng(123));
  resumed.ReadState(state);
  EXPECT_EQ(resumed.Select(batch, 4), selector.Select(batch, 4));
}

TEST(EntropySelectorTest, PicksTheTrajectoriesTheModelIsLeastSureAbout) {
  // p_safe(x) = x0.
  int calls = 0;
  EntropySelector selector([&](std::span<const float> features, int rows, std::span<float> p) {
    ++calls;
    EXPECT_EQ(features.size(), static_cast<std::size_t>(rows) * 2);
    EXPECT_EQ(p.size(), static_cast<std::size_t>(rows));
    for (int r = 0; r < rows; ++r) p[r] = features[2 * r];
  });
  const std::vector<Trajectory> batch = {
      Constant({0.99f, 0.0f}, 4),                                            // H = 0.081 bits
      Constant({0.5f, 0.0f}, 3),                                             // H = 1
      Constant({0.7f, 0.0f}, 5),                                             // H = 0.881
      Concatenate({Constant({0.5f, 0.0f}, 1), Constant({0.01f, 0.0f}, 1)}),  // (1 + 0.081) / 2
      Constant({0.0f, 0.0f}, 2),                                             // H = 0
  };
  const std::vector<double> scores = selector.Scores(batch);
  EXPECT_EQ(calls, 5);
  EXPECT_NEAR(scores[0], 0.0807931, 1e-6);
  EXPECT_NEAR(scores[1], 1.0, 1e-12);
  EXPECT_NEAR(scores[2], 0.8812909, 1e-6);
  EXPECT_NEAR(scores[3], (1.0 + 0.0807931) / 2, 1e-6);
  EXPECT_EQ(scores[4], 0.0);
  EXPECT_EQ(selector.Select(batch, 2), (std::vector<int>{1, 2}));
  EXPECT_EQ(selector.Select(batch, -1), (std::vector<int>{1, 2, 3, 0, 4}));
}

TEST(DisagreementSelectorTest, PicksTheTrajectoriesTheEnsembleDisagreesOn) {
  // Three members; member m's p_safe is feature m.
  DisagreementSelector selector(3,
                                [](std::span<const float> features, int rows, std::span<float> p) {
                                  EXPECT_EQ(p.size(), static_cast<std::size_t>(rows) * 3);
                                  std::copy(features.begin(), features.end(), p.begin());
                                });
  const std::vector<Trajectory> batch = {
      Constant({0.2f, 0.2f, 0.2f}, 4),                                                  // agree: 0
      Concatenate({Constant({0.4f, 0.5f, 0.6f}, 2), Constant({0.5f, 0.5f, 0.5f}, 2)}),  // 0.0033
      Constant({0.1f, 0.5f, 0.9f}, 3),                                                  // 0.1067
      Constant({0.0f, 1.0f, 1.0f}, 1),                                                  // 0.2222
  };
  const std::vector<double> scores = selector.Scores(batch);
  EXPECT_NEAR(scores[0], 0.0, 1e-12);
  EXPECT_NEAR(scores[1], (0.02 / 3) / 2, 1e-7);
  EXPECT_NEAR(scores[2], 0.32 / 3, 1e-7);
  EXPECT_NEAR(scores[3], 2.0 / 9, 1e-7);
  EXPECT_EQ(selector.Select(batch, 1), (std::vector<int>{3}));
  EXPECT_EQ(selector.Select(batch, 3), (std::vector<int>{3, 2, 1}));
  EXPECT_NE(ErrorOf([] { DisagreementSelector(1, [](auto, int, auto) {}); }).find("ensemble_size"),
            std::string::npos);
}

// ---- Schedules ----

TEST(QueryScheduleTest, DecreasingSumsToTheTotalFollowsTheFormulaAndKeepsAtLeastOne) {
  ScheduleOptions options;
  options.kind = ScheduleKind::kDecreasing;
  options.total_trajectories = 100;
  options.iterations = 20;
  options.trajectories_per_rollout = 10;
  const QuerySchedule schedule(options);
  const std::vector<std::int64_t> plan = schedule.Plan();
  ASSERT_EQ(plan.size(), 20u);
  EXPECT_EQ(std::accumulate(plan.begin(), plan.end(), std::int64_t{0}), 100);
  double formula_sum = 0.0;
  std::int64_t used = 0;
  for (int t = 0; t < 20; ++t) {
    const double n_t = schedule.scale() * (1.0 - 2.0 * t / (t + 20.0)) * 10;
    formula_sum += n_t;
    EXPECT_NEAR(static_cast<double>(plan[t]), n_t, 1.0) << "t = " << t;
    if (used < 100) {
      EXPECT_GE(plan[t], 1) << "t = " << t;  // at least 1 while budget remains
    }
    used += plan[t];
  }
  EXPECT_NEAR(formula_sum, 100.0, 1e-9);  // c is normalised to the total
  EXPECT_GT(plan.front(), 3 * plan.back());

  // A small total: 1 each while it lasts, then nothing.
  options.total_trajectories = 5;
  const std::vector<std::int64_t> small = QuerySchedule(options).Plan();
  EXPECT_EQ(std::accumulate(small.begin(), small.end(), std::int64_t{0}), 5);
  for (int t = 0; t < 20; ++t) EXPECT_EQ(small[t], t < 5 ? 1 : 0) << "t = " << t;
}

TEST(QueryScheduleTest, UniformSpreadsTheTotalAndCarriesShortfalls) {
  ScheduleOptions options;
  options.kind = ScheduleKind::kUniform;
  options.total_trajectories = 100;
  options.iterations = 8;
  const QuerySchedule schedule(options);
  const std::vector<std::int64_t> plan = schedule.Plan();
  EXPECT_EQ(std::accumulate(plan.begin(), plan.end(), std::int64_t{0}), 100);
  for (const std::int64_t n : plan) EXPECT_TRUE(n == 12 || n == 13) << n;

  options.total_trajectories = 5;
  const std::vector<std::int64_t> sparse = QuerySchedule(options).Plan();
  EXPECT_EQ(std::accumulate(sparse.begin(), sparse.end(), std::int64_t{0}), 5);
  for (const std::int64_t n : sparse) EXPECT_LE(n, 1);

  // Iteration 0 queried 2 of its 12 or 13: iteration 1 may catch up.
  const int first = schedule.Count(0, 0);
  EXPECT_EQ(schedule.Count(1, 2), first - 2 + plan[1]);
  EXPECT_EQ(schedule.Count(30, 90), 10);  // past the planned iterations: the rest
  EXPECT_EQ(schedule.Count(3, 100), 0);

  ScheduleOptions every;
  EXPECT_EQ(QuerySchedule(every).Count(5, 1000), -1);
}

TEST(QueryScheduleTest, OptionsAreValidated) {
  ScheduleOptions options;
  options.kind = ScheduleKind::kUniform;
  options.iterations = 10;
  EXPECT_NE(ErrorOf([&] { QuerySchedule{options}; }).find("total_trajectories"), std::string::npos);
  options.total_trajectories = 10;
  options.iterations = 0;
  EXPECT_NE(ErrorOf([&] { QuerySchedule{options}; }).find("iterations"), std::string::npos);
  options.kind = ScheduleKind::kDecreasing;
  options.iterations = 10;
  EXPECT_NE(ErrorOf([&] { QuerySchedule{options}; }).find("trajectories_per_rollout"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ParseScheduleKind("decreasng"); }).find("did you mean decreasing"),
            std::string::npos);
  EXPECT_EQ(ParseScheduleKind("every_novel"), ScheduleKind::kEveryNovel);
  EXPECT_NE(ErrorOf([] { ParseBudgetUnit("segments"); }).find("budget_unit"), std::string::npos);
}

// ---- Planner: schedules with budgets ----

TEST(QueryPlannerTest, TrajectoryBudgetCapsEveryNovel) {
  Rng rng(3);
  std::vector<Trajectory> batch;
  for (int i = 0; i < 6; ++i) batch.push_back(RandomTrajectory(rng, 10, 2));
  NoveltySelector selector(2, {}, 1);
  QueryPlanner planner({}, {4, BudgetUnit::kTrajectories}, 3);
  const std::vector<int> picks = planner.Select(selector, 0, batch);
  EXPECT_EQ(picks.size(), 4u);
  planner.Record(batch, picks);
  selector.OnQueried(batch, picks);
  EXPECT_EQ(planner.spent(), 4);
  EXPECT_TRUE(planner.exhausted());
  EXPECT_TRUE(planner.Select(selector, 1, batch).empty());
  // Accounting in both conventions: 4 cost-free trajectories of 10 steps in segments of 3.
  EXPECT_EQ(planner.accountant().counts().per_segment, 16);
  EXPECT_EQ(planner.accountant().counts().reference, 4);
}

TEST(QueryPlannerTest, QueryBudgetIsAHardCapOnARankedPrefix) {
  const Trajectory costly = Constant({1.0f}, 7, 1.0);  // 3 segments of k = 3, cost > 0
  const Trajectory free = Constant({0.0f}, 7, 0.0);    // 3 segments, zero total cost
  const std::vector<Trajectory> batch = {costly, free, free, costly, costly};

  QueryPlanner per_segment({}, {10, BudgetUnit::kQueries, QueryConvention::kPerSegment}, 3);
  EXPECT_EQ(per_segment.Cost(free), 3);
  EXPECT_EQ(per_segment.FitBudget(batch, {0, 1, 2, 3, 4}), (std::vector<int>{0, 1, 2}));
  per_segment.Record(batch, std::vector<int>{0, 1, 2});
  EXPECT_EQ(per_segment.spent(), 9);
  EXPECT_EQ(per_segment.remaining(), 1);
  EXPECT_TRUE(per_segment.FitBudget(batch, {1}).empty());  // 3 queries do not fit in 1

  QueryPlanner reference({}, {5, BudgetUnit::kQueries, QueryConvention::kReference}, 3);
  EXPECT_EQ(reference.Cost(free), 1);
  EXPECT_EQ(reference.Cost(costly), 3);
  EXPECT_EQ(reference.FitBudget(batch, {0, 1, 2, 3}), (std::vector<int>{0, 1, 2}));
  // The first pick that does not fit ends the selection: no skipping ahead to a cheaper one.
  QueryPlanner four({}, {4, BudgetUnit::kQueries, QueryConvention::kReference}, 3);
  EXPECT_EQ(four.FitBudget(batch, {0, 3, 1}), (std::vector<int>{0}));
  // No budget: everything.
  QueryPlanner unlimited({}, {}, 3);
  EXPECT_EQ(unlimited.remaining(), -1);
  EXPECT_EQ(unlimited.FitBudget(batch, {4, 3, 2}), (std::vector<int>{4, 3, 2}));
}

TEST(QueryPlannerTest, UniformScheduleWithRandomSelectionSpendsExactlyTheTotal) {
  Rng rng(6);
  std::vector<Trajectory> batch;
  for (int i = 0; i < 10; ++i) batch.push_back(RandomTrajectory(rng, 4, 2));
  ScheduleOptions schedule;
  schedule.kind = ScheduleKind::kUniform;
  schedule.total_trajectories = 23;
  schedule.iterations = 5;
  QueryPlanner planner(schedule, {}, 1);
  RandomSelector selector(Rng(6, "selector"));
  std::int64_t total = 0;
  for (int t = 0; t < 5; ++t) {
    const std::vector<int> picks = planner.Select(selector, t, batch);
    EXPECT_TRUE(picks.size() == 4u || picks.size() == 5u) << picks.size();
    planner.Record(batch, picks);
    total += static_cast<std::int64_t>(picks.size());
  }
  EXPECT_EQ(total, 23);
  EXPECT_TRUE(planner.Select(selector, 5, batch).empty());
}

TEST(SelectorFactoryTest, ByNameWithValidation) {
  auto p_safe = [](std::span<const float>, int, std::span<float> p) {
    std::fill(p.begin(), p.end(), 0.5f);
  };
  SelectorOptions options;
  EXPECT_EQ(MakeSelector(options, 2, 1)->name(), "novelty");
  options.kind = "random";
  EXPECT_EQ(MakeSelector(options, 2, 1)->name(), "random");
  options.kind = "entropy";
  EXPECT_EQ(MakeSelector(options, 2, 1, p_safe)->name(), "entropy");
  options.kind = "disagreement";
  options.ensemble_size = 4;
  EXPECT_EQ(MakeSelector(options, 2, 1, {}, p_safe)->name(), "disagreement");

  EXPECT_NE(ErrorOf([&] { options.Validate(ScheduleKind::kEveryNovel); }).find("every_novel"),
            std::string::npos);
  options.Validate(ScheduleKind::kUniform);
  options.ensemble_size = 1;
  EXPECT_NE(ErrorOf([&] { options.Validate(ScheduleKind::kUniform); }).find("ensemble_size"),
            std::string::npos);
  options.kind = "entrpy";
  const std::string message = ErrorOf([&] { MakeSelector(options, 2, 1); });
  EXPECT_NE(message.find("did you mean entropy"), std::string::npos) << message;
}

}  // namespace
}  // namespace rlsf::cost_learning
