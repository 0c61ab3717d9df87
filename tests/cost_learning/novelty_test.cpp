#include "cost_learning/novelty.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/testing/error_of.h"

namespace rlsf::cost_learning {
namespace {

using ::rlsf::testing::ErrorOf;

constexpr int kDimension = 4;

// A trajectory of `length` random states around `offset`.
Trajectory RandomTrajectory(Rng& rng, int length, double offset = 0.0, double scale = 1.0) {
  Trajectory trajectory;
  trajectory.dimension = kDimension;
  trajectory.true_costs.assign(length, 0.0);
  for (int i = 0; i < length * kDimension; ++i) {
    trajectory.features.push_back(static_cast<float>(offset + scale * rng.Normal()));
  }
  return trajectory;
}

Trajectory FromStates(const std::vector<std::vector<float>>& states) {
  Trajectory trajectory;
  trajectory.dimension = kDimension;
  for (const auto& state : states) {
    trajectory.features.insert(trajectory.features.end(), state.begin(), state.end());
    trajectory.true_costs.push_back(0.0);
  }
  return trajectory;
}

std::vector<float> State(const Trajectory& trajectory, int t) {
  const auto step = trajectory.step(t);
  return std::vector<float>(step.begin(), step.end());
}

TEST(SimHashTest, SameSeedSameCodesDifferentSeedDifferentProjection) {
  NoveltyOptions options;
  NoveltyTracker a(kDimension, options, 1), b(kDimension, options, 1), c(kDimension, options, 2);
  ASSERT_EQ(a.hash().projection().size(), static_cast<std::size_t>(12 * kDimension));
  const auto pa = a.hash().projection(), pb = b.hash().projection(), pc = c.hash().projection();
  EXPECT_TRUE(std::equal(pa.begin(), pa.end(), pb.begin()));
  EXPECT_FALSE(std::equal(pa.begin(), pa.end(), pc.begin()));

  Rng rng(4);
  const Trajectory trajectory = RandomTrajectory(rng, 200);
  int differ = 0;
  for (int t = 0; t < trajectory.length(); ++t) {
    const std::uint64_t code = a.Code(trajectory.step(t));
    EXPECT_EQ(code, b.Code(trajectory.step(t)));
    EXPECT_LT(code, 1u << 12);
    differ += code != c.Code(trajectory.step(t));
  }
  EXPECT_GT(differ, 100);
}

TEST(SimHashTest, CodeIsTheSignBitsOfTheProjection) {
  NoveltyOptions options;
  options.hash_bits = 15;
  const NoveltyTracker tracker(kDimension, options, 9);
  const std::vector<float> x = {0.5f, -1.0f, 2.0f, 0.25f};
  const auto a = tracker.hash().projection();
  std::uint64_t expected = 0;
  for (int i = 0; i < 15; ++i) {
    double dot = 0.0;
    for (int j = 0; j < kDimension; ++j) dot += a[i * kDimension + j] * x[j];
    if (dot > 0.0) expected |= std::uint64_t{1} << i;
  }
  // Before any queried state the normaliser is the identity (up to sqrt(1 + 1e-8)).
  EXPECT_EQ(tracker.Code(x), expected);
}

TEST(RunningNormalizerTest, MeanAndVarianceMatchADirectComputation) {
  // A large offset: accumulating in float would lose the variance.
  Rng rng(21);
  RunningNormalizer normalizer(kDimension);
  std::vector<float> all;
  for (const int n : {1, 7, 500, 3000}) {
    std::vector<float> batch;
    for (int i = 0; i < n * kDimension; ++i) {
      batch.push_back(static_cast<float>(1e4 + (i % kDimension + 1) * rng.Normal()));
    }
    normalizer.Update(batch);
    all.insert(all.end(), batch.begin(), batch.end());
  }
  const std::size_t rows = all.size() / kDimension;
  EXPECT_EQ(normalizer.count(), static_cast<std::int64_t>(rows));
  for (int j = 0; j < kDimension; ++j) {
    double mean = 0.0;
    for (std::size_t i = 0; i < rows; ++i) mean += all[i * kDimension + j];
    mean /= rows;
    double variance = 0.0;
    for (std::size_t i = 0; i < rows; ++i) {
      variance += (all[i * kDimension + j] - mean) * (all[i * kDimension + j] - mean);
    }
    variance /= rows;
    EXPECT_NEAR(normalizer.mean()[j], mean, 1e-9 * std::abs(mean));
    EXPECT_NEAR(normalizer.variance(j), variance, 1e-9 * variance);
    EXPECT_NEAR(variance, (j + 1) * (j + 1), 0.1 * (j + 1) * (j + 1));  // the data's own spread
  }

  // Normalised and clipped at +-10.
  std::vector<double> x_hat(kDimension);
  const std::vector<float> far = {1e4f + 1000.0f, 1e4f - 1000.0f, 1e4f, 1e4f + 2.0f};
  normalizer.Normalize(far, 10.0, x_hat);
  EXPECT_EQ(x_hat[0], 10.0);
  EXPECT_EQ(x_hat[1], -10.0);
  EXPECT_NEAR(x_hat[2], (1e4 - normalizer.mean()[2]) / std::sqrt(normalizer.variance(2)), 1e-6);
  EXPECT_NEAR(x_hat[3], (1e4 + 2 - normalizer.mean()[3]) / std::sqrt(normalizer.variance(3)), 1e-6);

  // Before any row: the identity.
  RunningNormalizer empty(kDimension);
  empty.Normalize(std::vector<float>{1, -2, 3, 0}, 10.0, x_hat);
  EXPECT_NEAR(x_hat[1], -2.0, 1e-7);
}

TEST(NoveltyTest, SeenStatesAreNotNovelAndOneNewStateIsWithEOneButNotTwo) {
  Rng rng(5);
  NoveltyOptions e1;
  NoveltyOptions e2;
  e2.min_unseen_states = 2;
  NoveltyTracker tracker1(kDimension, e1, 3), tracker2(kDimension, e2, 3);
  const Trajectory seen = RandomTrajectory(rng, 50);
  // Nothing queried yet: every trajectory with at least e states is novel.
  EXPECT_TRUE(tracker1.IsNovel(seen));
  EXPECT_TRUE(tracker2.IsNovel(seen));
  EXPECT_FALSE(tracker2.IsNovel(FromStates({State(seen, 0)})));

  const std::vector<Trajectory> batch = {seen};
  tracker1.AddQueried(batch, std::vector<int>{0});
  tracker2.AddQueried(batch, std::vector<int>{0});
  EXPECT_EQ(tracker1.counted_states(), 50);
  EXPECT_EQ(tracker1.normalizer().count(), 50);
  // Counts were taken with the updated normaliser, the one the next judgement uses: every
  // queried state is now seen, so the same trajectory (or any re-ordering) is not novel.
  for (int t = 0; t < seen.length(); ++t) EXPECT_GE(tracker1.Count(tracker1.Code(seen.step(t))), 1);
  EXPECT_EQ(tracker1.UnseenStates(seen), 0);
  EXPECT_FALSE(tracker1.IsNovel(seen));
  EXPECT_FALSE(tracker1.IsNovel(FromStates({State(seen, 7), State(seen, 3), State(seen, 7)})));

  // A state whose code is unseen (searched for, deterministically).
  std::vector<float> fresh;
  for (int attempt = 0; attempt < 1000 && fresh.empty(); ++attempt) {
    const Trajectory candidate = RandomTrajectory(rng, 1, 0.0, 5.0);
    if (tracker1.Count(tracker1.Code(candidate.step(0))) == 0) fresh = State(candidate, 0);
  }
  ASSERT_FALSE(fresh.empty());
  std::vector<std::vector<float>> states = {State(seen, 0), State(seen, 1), fresh, State(seen, 2)};
  const Trajectory one_new = FromStates(states);
  EXPECT_EQ(tracker1.UnseenStates(one_new), 1);
  EXPECT_TRUE(tracker1.IsNovel(one_new));
  EXPECT_FALSE(tracker2.IsNovel(one_new));
  // Two unseen states (duplicates count separately) make it novel with e = 2.
  states.push_back(fresh);
  EXPECT_TRUE(tracker2.IsNovel(FromStates(states)));
}

TEST(NoveltyTest, CheckpointRestoresProjectionNormaliserAndCounts) {
  Rng rng(8);
  NoveltyTracker tracker(kDimension, {}, 1);
  const std::vector<Trajectory> batch = {RandomTrajectory(rng, 30, 2.0), RandomTrajectory(rng, 40)};
  tracker.AddQueried(batch, std::vector<int>{0, 1});
  std::stringstream state;
  tracker.WriteState(state);
  const std::string bytes = state.str();

  NoveltyTracker restored(kDimension, {}, 777);  // another seed: the checkpoint's A wins
  restored.ReadState(state);
  const auto pa = tracker.hash().projection(), pb = restored.hash().projection();
  EXPECT_TRUE(std::equal(pa.begin(), pa.end(), pb.begin()));
  EXPECT_EQ(restored.counted_states(), 70);
  EXPECT_EQ(restored.distinct_codes(), tracker.distinct_codes());
  EXPECT_EQ(restored.normalizer().count(), 70);
  const Trajectory probe = RandomTrajectory(rng, 100, 1.0, 3.0);
  for (int t = 0; t < probe.length(); ++t) {
    const std::uint64_t code = tracker.Code(probe.step(t));
    EXPECT_EQ(restored.Code(probe.step(t)), code);
    EXPECT_EQ(restored.Count(code), tracker.Count(code));
  }
  std::stringstream again;
  restored.WriteState(again);
  EXPECT_EQ(again.str(), bytes);  // byte-identical

  // Truncated, garbage, other hash width: InputError, and the tracker is unchanged.
  NoveltyTracker target(kDimension, {}, 1);
  std::stringstream truncated(bytes.substr(0, bytes.size() - 3));
  std::string message = ErrorOf([&] { target.ReadState(truncated); });
  EXPECT_NE(message.find("novelty tracker"), std::string::npos) << message;
  EXPECT_EQ(target.counted_states(), 0);
  std::stringstream garbage("0123456789abcdef0123456789");
  EXPECT_FALSE(ErrorOf([&] { target.ReadState(garbage); }).empty());
  NoveltyOptions wider;
  wider.hash_bits = 15;
  NoveltyTracker other(kDimension, wider, 1);
  std::stringstream in(bytes);
  message = ErrorOf([&] { other.ReadState(in); });
  EXPECT_NE(message.find("hash_bits"), std::string::npos) << message;
}

TEST(NoveltyTest, OptionsAndDimensionsAreValidated) {
  auto error_with = [](const NoveltyOptions& options) {
    return ErrorOf([&] { NoveltyTracker(kDimension, options, 1); });
  };
  NoveltyOptions options;
  options.hash_bits = 0;
  EXPECT_NE(error_with(options).find("hash_bits"), std::string::npos);
  options.hash_bits = 65;
  EXPECT_NE(error_with(options).find("hash_bits"), std::string::npos);
  options = {};
  options.min_unseen_states = 0;
  EXPECT_NE(error_with(options).find("min_unseen_states"), std::string::npos);
  options = {};
  options.clip = 0.0;
  EXPECT_NE(error_with(options).find("clip"), std::string::npos);

  NoveltyTracker tracker(kDimension, {}, 1);
  Trajectory wrong;
  wrong.dimension = 3;
  wrong.features.assign(3, 0.0f);
  wrong.true_costs.assign(1, 0.0);
  EXPECT_NE(ErrorOf([&] { tracker.IsNovel(wrong); }).find("dimension"), std::string::npos);
}

}  // namespace
}  // namespace rlsf::cost_learning
