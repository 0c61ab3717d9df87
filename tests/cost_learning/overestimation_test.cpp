// The adaptive bonus's estimator: the state queries a run earns, which states are drawn, the
// estimate of the learnt cost's over-estimation, and its checkpoint.

#include "cost_learning/overestimation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace rlsf::cost_learning {
namespace {

Trajectory MakeTrajectory(const std::vector<double>& costs) {
  Trajectory trajectory;
  trajectory.dimension = 1;
  trajectory.true_costs = costs;
  for (std::size_t t = 0; t < costs.size(); ++t) trajectory.features.push_back(float(t));
  return trajectory;
}

// `episodes` episodes sharing the learnt cost and unsafe steps equally.
std::vector<EpisodeEvidence> Even(double learnt, std::int64_t unsafe_steps, int episodes) {
  std::vector<EpisodeEvidence> out(static_cast<std::size_t>(episodes));
  for (auto& e : out) {
    e.learnt_cost = learnt / episodes;
    e.unsafe_steps = unsafe_steps / episodes;
  }
  return out;
}

OverestimationOptions Share(double share, int window = 10, int min_labels = 0) {
  OverestimationOptions options;
  options.query_share = share;
  options.window_iterations = window;
  options.min_labels = min_labels;
  return options;
}

TEST(OverestimationOptions, ABadShareOrWindowIsRefusedNamingTheKey) {
  for (const double bad : {-0.01, 0.51, std::nan("")}) {
    try {
      Share(bad).Validate();
      ADD_FAILURE() << bad << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "constraint.adaptive_bonus.query_share");
    }
  }
  EXPECT_NO_THROW(Share(0.0).Validate());
  EXPECT_NO_THROW(Share(0.5).Validate());
  EXPECT_THROW(Share(0.1, 0).Validate(), InputError);
  EXPECT_THROW(Share(0.1, 1, -1).Validate(), InputError);
}

TEST(OverestimationEstimator, TheStatesDueNeverExceedTheShareOfTheSegmentQueries) {
  OverestimationEstimator estimator(Share(0.05), Rng(1));
  std::int64_t segments = 0, states = 0;
  for (const int asked : {7, 3, 0, 12, 1, 1, 30, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8, 8}) {
    segments += asked;
    states += estimator.StatesDue(asked);
    EXPECT_LE(static_cast<double>(states), 0.05 * static_cast<double>(segments) + 1e-9);
    // And not fewer than the share allows, bar the credit of less than one query.
    EXPECT_GT(static_cast<double>(states), 0.05 * static_cast<double>(segments) - 1.0);
  }
  EXPECT_EQ(states, 7);  // 0.05 x 158 = 7.9
}

TEST(OverestimationEstimator, DrawsDistinctStepsOfUnsafeSegmentsOnly) {
  const std::vector<Trajectory> trajectories = {MakeTrajectory({0, 0, 0, 0, 1, 0, 1, 0}),
                                                MakeTrajectory({0, 0, 0, 0})};
  const std::vector<SegmentQuery> queries =
      MakeSegmentQueries(trajectories, std::vector<int>{0, 1}, 4, 100, 7);
  ASSERT_EQ(queries.size(), 3u);  // [0,4) safe, [4,8) unsafe of trajectory 7; [0,4) of 8
  const SegmentLabels labels = {0, 1, 0};
  OverestimationEstimator estimator(Share(0.5), Rng(3));
  const std::vector<SegmentQuery> states = estimator.DrawStates(queries, labels, 3, 200);
  ASSERT_EQ(states.size(), 3u);
  std::set<int> steps;
  for (std::size_t i = 0; i < states.size(); ++i) {
    EXPECT_EQ(states[i].segment_id, 200 + static_cast<std::int64_t>(i));
    EXPECT_EQ(states[i].trajectory_id, 7);
    EXPECT_EQ(states[i].length(), 1);
    EXPECT_GE(states[i].range.begin, 4);
    EXPECT_LT(states[i].range.begin, 8);
    steps.insert(states[i].range.begin);
    EXPECT_EQ(states[i].features()[0], float(states[i].range.begin));
  }
  EXPECT_EQ(steps.size(), 3u);
  // More asked than there are: every unsafe step once.
  EXPECT_EQ(estimator.DrawStates(queries, labels, 50, 300).size(), 4u);
  EXPECT_EQ(estimator.states_asked(), 7);
  EXPECT_TRUE(estimator.DrawStates(queries, SegmentLabels{0, 0, 0}, 5, 400).empty());
  EXPECT_EQ(UnsafeSegmentSteps(queries, labels), 4);
}

TEST(OverestimationEstimator, DrawsAreUniformOverTheUnsafeSteps) {
  // Two unsafe segments of 2 and 6 steps: a draw of one state lands in the longer one 3/4 of
  // the time (each step 1/8), 4 standard errors allowed.
  const std::vector<Trajectory> trajectories = {MakeTrajectory({1, 0}),
                                                MakeTrajectory({1, 0, 0, 0, 0, 0})};
  const std::vector<SegmentQuery> queries =
      MakeSegmentQueries(trajectories, std::vector<int>{0, 1}, 0, 0);
  OverestimationEstimator estimator(Share(0.5), Rng(11));
  const int draws = 8000;
  std::vector<int> hits(8, 0);
  for (int i = 0; i < draws; ++i) {
    const SegmentQuery s = estimator.DrawStates(queries, SegmentLabels{1, 1}, 1, 0).front();
    ++hits[(s.trajectory == &trajectories[0] ? 0 : 2) + s.range.begin];
  }
  const double expected = draws / 8.0, se = std::sqrt(draws * (1.0 / 8) * (7.0 / 8));
  for (const int h : hits) EXPECT_NEAR(h, expected, 4 * se);
}

TEST(OverestimationEstimator, TheRatioIsTheLearntCostOverTheEstimatedTrueCost) {
  OverestimationEstimator estimator(Share(0.1, 3, 4), Rng(5));
  EXPECT_EQ(estimator.Ratio(), 1.0);  // no evidence
  // 40 learnt-unsafe steps over 50 unsafe-labelled steps, 1 of 4 labelled states unsafe.
  const SegmentLabels labels = {1, 0, 0, 0};
  estimator.Record(Even(40.0, 50, 1), labels);
  const double p = (1.0 + 1.0) / (4.0 + 2.0);
  EXPECT_DOUBLE_EQ(estimator.UnsafeShare(), p);
  EXPECT_DOUBLE_EQ(estimator.Ratio(), 40.0 / (50.0 * p));
  // Fewer labels than min_labels in the window: no correction.
  OverestimationEstimator sparse(Share(0.1, 3, 5), Rng(5));
  sparse.Record(Even(40.0, 50, 1), labels);
  EXPECT_EQ(sparse.Ratio(), 1.0);
  // The window keeps the last 3 iterations that asked (an empty one does not count).
  estimator.Record(Even(10.0, 10, 2), SegmentLabels{1, 1});
  estimator.Record({}, SegmentLabels{});
  estimator.Record({}, SegmentLabels{});
  estimator.Record(Even(20.0, 10, 2), SegmentLabels{1, 1, 1, 1});
  EXPECT_EQ(estimator.window_labels(), 10);
  const double p2 = (7.0 + 1.0) / (10.0 + 2.0);
  EXPECT_DOUBLE_EQ(estimator.Ratio(), 70.0 / (70.0 * p2));
  estimator.Record(Even(5.0, 5, 1), SegmentLabels{1});  // the first iteration leaves
  EXPECT_EQ(estimator.window_labels(), 7);
}

// b_hat: the mean of A_e - U_e p_hat over the episodes within the limit; the limit by the form; the
// estimate shown by the form.
TEST(OverestimationEstimator, TheBiasIsTheLearntCostLessTheTrueCostOfTheEpisodesWithinTheLimit) {
  OverestimationOptions options = Share(0.1, 3, 4);
  OverestimationEstimator additive(options, Rng(5));
  EXPECT_EQ(additive.Bias(2.0), 0.0);  // no evidence
  EXPECT_EQ(additive.LearnerLimit(2.0, 0.5), 2.5);
  // p_hat = 2/6. Episodes: (A 6, U 0): true 0; (A 9, U 6): true 2; (A 30, U 30): true 10.
  const std::vector<EpisodeEvidence> episodes = {{6.0, 0}, {9.0, 6}, {30.0, 30}};
  additive.Record(episodes, SegmentLabels{1, 0, 0, 0});
  const double p = 2.0 / 6.0;
  EXPECT_DOUBLE_EQ(additive.UnsafeShare(), p);
  EXPECT_DOUBLE_EQ(additive.Bias(2.0), (6.0 + (9.0 - 6.0 * p)) / 2.0);  // the first two
  EXPECT_DOUBLE_EQ(additive.Bias(0.0), 6.0);  // a hard constraint: the all-safe episode's
  EXPECT_DOUBLE_EQ(additive.Bias(INFINITY), (45.0 - 36.0 * p) / 3.0);  // b(pi) over all
  EXPECT_DOUBLE_EQ(additive.LearnerLimit(2.0, 0.5), 2.0 + additive.Bias(2.0) + 0.5);
  EXPECT_EQ(additive.Estimate(2.0), additive.Bias(2.0));
  // No episode within the limit: the ratio form's bonus.
  OverestimationEstimator costly(options, Rng(5));
  costly.Record(std::vector<EpisodeEvidence>{{30.0, 30}}, SegmentLabels{1, 0, 0, 0});
  EXPECT_DOUBLE_EQ(costly.Bias(2.0), (costly.Ratio() - 1.0) * 2.0);
  EXPECT_EQ(costly.Bias(0.0), 0.0);
  options.form = BonusForm::kRatio;
  OverestimationEstimator ratio(options, Rng(5));
  ratio.Record(episodes, SegmentLabels{1, 0, 0, 0});
  EXPECT_DOUBLE_EQ(ratio.Ratio(), 45.0 / (36.0 * p));
  EXPECT_DOUBLE_EQ(ratio.LearnerLimit(2.0, 0.5), ratio.Ratio() * 2.0 + 0.5);
  EXPECT_EQ(ratio.Estimate(2.0), ratio.Ratio());
  // Under-estimation (more true cost than learnt) is clipped at 0: Prop. 3's b >= 0.
  OverestimationEstimator under(Share(0.1, 3, 1), Rng(5));
  under.Record(std::vector<EpisodeEvidence>{{1.0, 50}}, SegmentLabels{1, 1, 1});
  EXPECT_EQ(under.Bias(INFINITY), 0.0);
  EXPECT_EQ(ParseBonusForm("ratio"), BonusForm::kRatio);
  EXPECT_EQ(BonusFormName(BonusForm::kAdditive), "additive");
  try {
    ParseBonusForm("multiplicative");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("constraint.adaptive_bonus.form"), std::string::npos);
  }
}

// Form rollout: the states come from the rollout's learnt-unsafe steps; b_hat is the learnt cost
// per episode times the share of false alarms among the labels; the credit is banked and spent
// at most 1 + credit / 10 an iteration.
TEST(OverestimationEstimator, TheRolloutFormMeasuresTheCurrentPolicysFalseAlarms) {
  OverestimationOptions options = Share(0.5, 3, 2);
  options.form = BonusForm::kRollout;
  OverestimationEstimator estimator(options, Rng(3));
  EXPECT_EQ(estimator.StatesDue(100), 1 + 5);  // credit 50: 1 + 50/10
  EXPECT_EQ(estimator.StatesDue(0), 1 + 4);    // 44 left: 1 + 4
  const std::vector<Trajectory> episodes = {MakeTrajectory({0, 0, 1, 0}), MakeTrajectory({1, 0})};
  const std::vector<std::uint8_t> c_hat = {0, 1, 1, 0, 1, 1};  // steps 1, 2 and 0, 1
  std::set<std::pair<const Trajectory*, int>> seen;
  for (int draw = 0; draw < 50; ++draw) {
    for (const SegmentQuery& q : estimator.DrawRolloutStates(episodes, c_hat, 3, 100, 7)) {
      EXPECT_EQ(q.length(), 1);
      const int e = q.trajectory == &episodes[0] ? 0 : 1;
      EXPECT_EQ(q.trajectory_id, 7 + e);
      EXPECT_NE(c_hat[static_cast<std::size_t>(e == 0 ? q.range.begin : 4 + q.range.begin)], 0);
      seen.emplace(q.trajectory, q.range.begin);
    }
  }
  EXPECT_EQ(seen.size(), 4u);           // every learnt-unsafe step, and only those
  EXPECT_EQ(estimator.Bias(5.0), 0.0);  // no labels yet
  // 8 learnt-unsafe steps over 2 episodes; of 3 labels, 2 safe: q_hat = 3/5.
  estimator.RecordRollout(8.0, 2, SegmentLabels{0, 1, 0});
  EXPECT_DOUBLE_EQ(estimator.Bias(5.0), 4.0 * 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(estimator.LearnerLimit(5.0, 1.0), 5.0 + 4.0 * 3.0 / 5.0 + 1.0);
  estimator.RecordRollout(100.0, 1, SegmentLabels{});  // no labels: not counted
  EXPECT_DOUBLE_EQ(estimator.Bias(5.0), 4.0 * 3.0 / 5.0);
  std::stringstream state;
  estimator.WriteState(state);
  OverestimationEstimator copy(options, Rng(99));
  copy.ReadState(state);
  EXPECT_EQ(copy.Bias(5.0), estimator.Bias(5.0));
  EXPECT_EQ(copy.StatesDue(0), estimator.StatesDue(0));
}

TEST(OverestimationEstimator, EvidenceIsGroupedByTrajectory) {
  const std::vector<Trajectory> trajectories = {MakeTrajectory(std::vector<double>(10, 0.0)),
                                                MakeTrajectory(std::vector<double>(4, 0.0))};
  const std::vector<SegmentQuery> queries =
      MakeSegmentQueries(trajectories, std::vector<int>{0, 1}, 3, 0);
  ASSERT_EQ(queries.size(), 6u);  // 3 + 3 + 3 + 1, then 3 + 1
  const SegmentLabels labels = {0, 1, 0, 1, 1, 0};
  const std::vector<double> learnt = {1, 2, 3, 4, 5, 6};
  const std::vector<EpisodeEvidence> e = EpisodeEvidenceOf(queries, labels, learnt);
  ASSERT_EQ(e.size(), 2u);
  EXPECT_EQ(e[0].learnt_cost, 10.0);
  EXPECT_EQ(e[0].unsafe_steps, 3 + 1);
  EXPECT_EQ(e[1].learnt_cost, 11.0);
  EXPECT_EQ(e[1].unsafe_steps, 3);
  EXPECT_TRUE(EpisodeEvidenceOf({}, {}, {}).empty());
}

TEST(OverestimationEstimator, ACheckpointResumesTheSameDrawsAndEstimate) {
  const std::vector<Trajectory> trajectories = {MakeTrajectory(std::vector<double>(40, 1.0))};
  const std::vector<SegmentQuery> queries =
      MakeSegmentQueries(trajectories, std::vector<int>{0}, 0, 0);
  OverestimationEstimator a(Share(0.3), Rng(9));
  a.StatesDue(5);
  a.Record(Even(12.0, 40, 2), SegmentLabels{1, 0, 1});
  std::stringstream state;
  a.WriteState(state);
  OverestimationEstimator b(Share(0.3), Rng(1234));
  b.ReadState(state);
  EXPECT_EQ(a.StatesDue(5), b.StatesDue(5));
  const auto da = a.DrawStates(queries, SegmentLabels{1}, 5, 0);
  const auto db = b.DrawStates(queries, SegmentLabels{1}, 5, 0);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) EXPECT_EQ(da[i].range.begin, db[i].range.begin);
  EXPECT_EQ(a.Ratio(), b.Ratio());
  EXPECT_EQ(a.Bias(3.0), b.Bias(3.0));
  std::stringstream garbage("not a state");
  EXPECT_THROW(b.ReadState(garbage), InputError);
}

}  // namespace
}  // namespace rlsf::cost_learning
