#include "cost_learning/buffers.h"

#include <gtest/gtest.h>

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

// Rows i = first..first+n-1 of dimension 2: (i, -i).
std::vector<float> Rows(int first, int n) {
  std::vector<float> rows;
  for (int i = first; i < first + n; ++i) {
    rows.push_back(static_cast<float>(i));
    rows.push_back(static_cast<float>(-i));
  }
  return rows;
}

// The first feature of every row held, oldest first.
std::vector<float> HeldOldestFirst(const RowRing& ring) {
  std::vector<float> held;
  for (std::int64_t i = 0; i < ring.size(); ++i) {
    held.push_back(ring.row(ring.StorageIndexOfAge(i))[0]);
  }
  return held;
}

TEST(RowRingTest, FifoEvictionDropsTheOldestRows) {
  RowRing ring(2, 5);
  for (int i = 0; i < 8; ++i) ring.Add(Rows(i, 1));
  EXPECT_EQ(ring.size(), 5);
  EXPECT_EQ(ring.total_added(), 8);
  EXPECT_EQ(HeldOldestFirst(ring), (std::vector<float>{3, 4, 5, 6, 7}));  // 0, 1, 2 are gone
  // The occupied storage holds exactly those rows (in ring order).
  std::vector<float> stored;
  for (std::int64_t i = 0; i < ring.size(); ++i) stored.push_back(ring.rows()[2 * i]);
  EXPECT_EQ(stored, (std::vector<float>{5, 6, 7, 3, 4}));
  EXPECT_EQ(ring.rows().size(), 10u);
  EXPECT_EQ(ring.row(0)[1], -5.0f);

  RowRing at_once(2, 5);
  at_once.Add(Rows(0, 8));
  EXPECT_EQ(HeldOldestFirst(at_once), (std::vector<float>{3, 4, 5, 6, 7}));
  at_once.Add(Rows(100, 12));  // more than the capacity in one call: the last 5
  EXPECT_EQ(HeldOldestFirst(at_once), (std::vector<float>{107, 108, 109, 110, 111}));
  EXPECT_EQ(at_once.total_added(), 20);
}

TEST(FeedbackBuffersTest, SegmentsGoToTheBufferOfTheirLabel) {
  FeedbackBuffers buffers(2, {4, 3});
  buffers.AddSegment(Rows(0, 2), /*unsafe=*/false);
  buffers.AddSegment(Rows(10, 2), /*unsafe=*/true);
  EXPECT_EQ(buffers.safe_size(), 2);
  EXPECT_EQ(buffers.unsafe_size(), 2);
  EXPECT_EQ(std::vector<float>(buffers.unsafe_rows().begin(), buffers.unsafe_rows().end()),
            (std::vector<float>{10, -10, 11, -11}));

  // From labelled queries: a trajectory of 5 steps in segments of 2 (2, 2, 1).
  Trajectory trajectory;
  trajectory.dimension = 2;
  trajectory.features = Rows(20, 5);
  trajectory.true_costs.assign(5, 0.0);
  const std::vector<Trajectory> trajectories = {trajectory};
  const std::vector<SegmentQuery> queries =
      MakeSegmentQueries(trajectories, std::vector<int>{0}, 2, 0);
  buffers.AddLabelledSegments(queries, std::vector<std::uint8_t>{1, 0, 1});
  EXPECT_EQ(buffers.safe_size(), 4);    // 0, 1, 22, 23
  EXPECT_EQ(buffers.unsafe_size(), 3);  // capacity 3: 10, 11, 20, 21, 24 -> 20, 21, 24
  EXPECT_EQ(HeldOldestFirst(buffers.unsafe()), (std::vector<float>{20, 21, 24}));
  EXPECT_EQ(HeldOldestFirst(buffers.safe()), (std::vector<float>{0, 1, 22, 23}));

  Trajectory wide;
  wide.dimension = 3;
  wide.features.assign(3, 0.0f);
  wide.true_costs.assign(1, 0.0);
  const std::vector<Trajectory> wides = {wide};
  const std::string message = ErrorOf([&] {
    buffers.AddLabelledSegments(MakeSegmentQueries(wides, std::vector<int>{0}, 1, 0),
                                std::vector<std::uint8_t>{0});
  });
  EXPECT_NE(message.find("dimension"), std::string::npos) << message;
}

TEST(FeedbackBuffersTest, MinibatchesDrawFromBothInProportionToTheirSizes) {
  FeedbackBuffers buffers(2, {1000, 1000});
  buffers.AddSegment(Rows(0, 300), false);
  buffers.AddSegment(Rows(1000, 100), true);
  Rng rng(11, "fit");
  std::vector<BufferRowRef> refs;
  const int n = 40000;
  buffers.SampleMinibatch(rng, n, &refs);
  ASSERT_EQ(refs.size(), static_cast<std::size_t>(n));
  int unsafe = 0;
  std::vector<int> unsafe_hits(100, 0);
  for (const BufferRowRef& ref : refs) {
    if (ref.unsafe) {
      ++unsafe;
      ASSERT_LT(ref.index, 100);
      ++unsafe_hits[ref.index];
    } else {
      ASSERT_LT(ref.index, 300);
    }
    ASSERT_GE(ref.index, 0);
  }
  const double share = 0.25;
  EXPECT_NEAR(static_cast<double>(unsafe) / n, share, 4.0 * std::sqrt(share * (1 - share) / n));
  // Uniform within D_b: each row expects 100 draws; none is starved.
  for (const int hits : unsafe_hits) EXPECT_GT(hits, 50);

  // Gather copies the rows and their labels.
  std::vector<float> features(refs.size() * 2);
  std::vector<std::uint8_t> labels(refs.size());
  buffers.Gather(refs, features, labels);
  for (std::size_t i = 0; i < 100; ++i) {
    const float expected = refs[i].unsafe ? 1000.0f + refs[i].index : refs[i].index;
    EXPECT_EQ(features[2 * i], expected);
    EXPECT_EQ(features[2 * i + 1], -expected);
    EXPECT_EQ(labels[i], refs[i].unsafe ? 1 : 0);
  }

  // Only D_g holds rows: every draw is safe.
  FeedbackBuffers safe_only(2, {10, 10});
  safe_only.AddSegment(Rows(0, 3), false);
  safe_only.SampleMinibatch(rng, 50, &refs);
  for (const BufferRowRef& ref : refs) EXPECT_FALSE(ref.unsafe);
}

TEST(FeedbackBuffersTest, StateRoundTripResumesExactly) {
  const FeedbackBufferOptions options{5, 4};
  FeedbackBuffers buffers(2, options);
  buffers.AddSegment(Rows(0, 7), false);  // wrapped
  buffers.AddSegment(Rows(50, 2), true);  // not full
  std::stringstream state;
  buffers.WriteState(state);

  FeedbackBuffers restored(2, options);
  restored.AddSegment(Rows(900, 1), true);  // replaced by the restore
  restored.ReadState(state);
  EXPECT_EQ(restored.safe_size(), 5);
  EXPECT_EQ(restored.unsafe_size(), 2);
  auto as_vector = [](std::span<const float> s) { return std::vector<float>(s.begin(), s.end()); };
  EXPECT_EQ(as_vector(restored.safe_rows()), as_vector(buffers.safe_rows()));
  EXPECT_EQ(as_vector(restored.unsafe_rows()), as_vector(buffers.unsafe_rows()));
  EXPECT_EQ(restored.safe().total_added(), 7);

  // The same draws and the same evictions afterwards.
  Rng a(3), b(3);
  std::vector<BufferRowRef> refs_a, refs_b;
  buffers.SampleMinibatch(a, 20, &refs_a);
  restored.SampleMinibatch(b, 20, &refs_b);
  for (std::size_t i = 0; i < refs_a.size(); ++i) {
    EXPECT_EQ(refs_a[i].unsafe, refs_b[i].unsafe);
    EXPECT_EQ(refs_a[i].index, refs_b[i].index);
  }
  buffers.AddSegment(Rows(7, 3), false);
  restored.AddSegment(Rows(7, 3), false);
  buffers.AddSegment(Rows(52, 3), true);
  restored.AddSegment(Rows(52, 3), true);
  EXPECT_EQ(as_vector(restored.safe_rows()), as_vector(buffers.safe_rows()));
  EXPECT_EQ(as_vector(restored.unsafe_rows()), as_vector(buffers.unsafe_rows()));
  EXPECT_EQ(HeldOldestFirst(restored.unsafe()), (std::vector<float>{51, 52, 53, 54}));
}

TEST(FeedbackBuffersTest, CorruptOrMismatchedStateIsAnInputErrorAndChangesNothing) {
  FeedbackBuffers buffers(2, {5, 5});
  buffers.AddSegment(Rows(0, 3), false);
  std::stringstream written;
  buffers.WriteState(written);
  const std::string bytes = written.str();

  FeedbackBuffers target(2, {5, 5});
  target.AddSegment(Rows(40, 1), true);
  auto read = [&](const std::string& data) {
    std::stringstream in(data);
    return ErrorOf([&] { target.ReadState(in); });
  };
  std::string message = read(bytes.substr(0, bytes.size() - 5));  // truncated
  EXPECT_NE(message.find("feedback buffers"), std::string::npos) << message;
  EXPECT_NE(message.find("truncated"), std::string::npos) << message;
  EXPECT_FALSE(read("not a checkpoint at all").empty());
  EXPECT_EQ(target.safe_size(), 0);  // unchanged
  EXPECT_EQ(target.unsafe_size(), 1);

  FeedbackBuffers other_dimension(3, {5, 5});
  std::stringstream in(bytes);
  message = ErrorOf([&] { other_dimension.ReadState(in); });
  EXPECT_NE(message.find("dimension"), std::string::npos) << message;
  FeedbackBuffers other_capacity(2, {6, 5});
  std::stringstream in2(bytes);
  message = ErrorOf([&] { other_capacity.ReadState(in2); });
  EXPECT_NE(message.find("capacity"), std::string::npos) << message;

  // A stored size beyond the capacity.
  std::string corrupt = bytes;
  const std::size_t size_offset = bytes.find("row_ring") + 8 + 4 + 8;
  corrupt[size_offset] = 9;
  message = read(corrupt);
  EXPECT_NE(message.find("size"), std::string::npos) << message;
}

TEST(FeedbackBuffersTest, CapacitiesAreValidated) {
  const std::string message = ErrorOf([] { FeedbackBuffers(2, {0, 5}); });
  EXPECT_NE(message.find("safe_capacity_rows"), std::string::npos) << message;
  EXPECT_NE(ErrorOf([] {
              FeedbackBuffers(2, {5, -1});
            }).find("unsafe_capacity_rows"),
            std::string::npos);
}

}  // namespace
}  // namespace rlsf::cost_learning
