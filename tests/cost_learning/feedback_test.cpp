#include "cost_learning/feedback.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "tests/testing/error_of.h"

namespace rlsf::cost_learning {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("rlsf_feedback_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
           "_" + name))
      .string();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

using ::rlsf::testing::ErrorOf;

TEST(CutSegmentsTest, ConsecutiveWithAShorterTail) {
  const std::vector<SegmentRange> segments = CutSegments(7, 3);
  ASSERT_EQ(segments.size(), 3u);
  EXPECT_EQ(segments[0].begin, 0);
  EXPECT_EQ(segments[0].end, 3);
  EXPECT_EQ(segments[1].length(), 3);
  EXPECT_EQ(segments[2].begin, 6);
  EXPECT_EQ(segments[2].length(), 1);  // early termination: kept, not asserted away
}

TEST(CutSegmentsTest, WholeTrajectoryAndStateLevel) {
  EXPECT_EQ(CutSegments(5, 0).size(), 1u);  // k = T
  EXPECT_EQ(CutSegments(5, 0)[0].length(), 5);
  EXPECT_EQ(CutSegments(5, 1).size(), 5u);  // k = 1
  EXPECT_EQ(CutSegments(5, 10).size(), 1u);
  EXPECT_TRUE(CutSegments(0, 3).empty());
}

TEST(FeatureSpecTest, ObservationActionAndSubset) {
  const std::vector<double> obs = {1.0, 2.0, 3.0};
  const std::vector<double> action = {-1.0};
  FeatureSpec spec;
  std::vector<float> out(3);
  spec.Extract(obs, {}, out);
  EXPECT_EQ(out, (std::vector<float>{1, 2, 3}));
  spec.include_action = true;
  EXPECT_EQ(spec.Dimension(3, 1), 4);
  out.resize(4);
  spec.Extract(obs, action, out);
  EXPECT_EQ(out, (std::vector<float>{1, 2, 3, -1}));
  spec.indices = {3, 0};
  EXPECT_EQ(spec.Dimension(3, 1), 2);
  out.resize(2);
  spec.Extract(obs, action, out);
  EXPECT_EQ(out, (std::vector<float>{-1, 1}));
  spec.indices = {4};
  const std::string message = ErrorOf([&] { spec.Validate(3, 1); });
  EXPECT_NE(message.find("cost_model.features"), std::string::npos) << message;
  EXPECT_NE(message.find("'4'"), std::string::npos) << message;
}

TEST(FeatureSpecTest, ExtraFeaturesComeLastByName) {
  const std::vector<double> obs = {1.0, 2.0, 3.0};
  const std::vector<double> action = {-1.0};
  const std::vector<double> extras = {7.0, 8.0};  // the task's "position_x", "position_y"
  FeatureSpec spec;
  spec.include_action = true;
  spec.indices = {2};
  spec.extra_features = {"position_y", "position_x"};
  spec.ResolveExtraFeatures({"position_x", "position_y"}, "swimmer");
  EXPECT_EQ(spec.extra_indices, (std::vector<int>{1, 0}));
  EXPECT_EQ(spec.Dimension(3, 1), 3);
  std::vector<float> out(3);
  spec.Extract(obs, action, out, extras);
  EXPECT_EQ(out, (std::vector<float>{3, 8, 7}));
  // Unknown names list what the task has, or say it has none.
  spec.extra_features = {"speed"};
  std::string message = ErrorOf([&] {
    spec.ResolveExtraFeatures({"position_x", "position_y"}, "swimmer");
  });
  EXPECT_NE(message.find("cost_model.extra_features"), std::string::npos) << message;
  EXPECT_NE(message.find("'speed'"), std::string::npos) << message;
  EXPECT_NE(message.find("position_x, position_y"), std::string::npos) << message;
  message = ErrorOf([&] { spec.ResolveExtraFeatures({}, "pendulum"); });
  EXPECT_NE(message.find("pendulum has no extra features"), std::string::npos) << message;
}

FeedbackSet SmallSet() {
  FeedbackSet set(2);
  const std::vector<float> a = {0.5f, 1.0f, 0.25f, -2.0f};
  const std::vector<double> a_costs = {0.0, 1.0};
  set.AddSegment(a, true, a_costs);
  const std::vector<float> b = {3.0f, 4.0f};
  set.AddSegment(b, false);
  return set;
}

TEST(FeedbackSetTest, RowsSegmentsAndPseudoLabels) {
  const FeedbackSet set = SmallSet();
  EXPECT_EQ(set.rows(), 3);
  EXPECT_EQ(set.segments(), 2);
  EXPECT_EQ(set.segment_begin(1), 2);
  EXPECT_EQ(set.segment_end(1), 3);
  EXPECT_TRUE(set.segment_unsafe(0));
  EXPECT_EQ(set.unsafe_rows()[0], 1);  // both states of the unsafe segment inherit its label
  EXPECT_EQ(set.unsafe_rows()[1], 1);
  EXPECT_EQ(set.unsafe_rows()[2], 0);
  EXPECT_EQ(set.row(1)[1], -2.0f);
  EXPECT_TRUE(std::isnan(set.true_costs()[2]));
  EXPECT_FALSE(set.has_true_costs());
}

TEST(FeedbackCsvTest, RoundTrip) {
  const std::string path = TempPath("round_trip.csv");
  const FeedbackSet set = SmallSet();
  WriteFeedbackCsv(set, path);
  const FeedbackSet back = ReadFeedbackCsv(path);
  EXPECT_EQ(back.dimension(), 2);
  EXPECT_EQ(back.rows(), 3);
  EXPECT_EQ(back.segments(), 2);
  EXPECT_TRUE(back.segment_unsafe(0));
  EXPECT_FALSE(back.segment_unsafe(1));
  for (std::int64_t i = 0; i < 3; ++i) {
    for (int j = 0; j < 2; ++j) EXPECT_EQ(back.row(i)[j], set.row(i)[j]);
  }
  EXPECT_EQ(back.true_costs()[1], 1.0);
  EXPECT_TRUE(std::isnan(back.true_costs()[2]));
  std::filesystem::remove(path);
  std::filesystem::remove(ChecksumPath(path));
}

TEST(FeedbackCsvTest, BadCellsNameFileLineAndColumn) {
  const std::string path = TempPath("bad.csv");
  const std::string header = "segment_id,unsafe,true_cost,x0,x1\n";
  WriteText(path, header + "0,1,0,0.5,1\n0,1,1,0.5\n");
  std::string message = ErrorOf([&] { ReadFeedbackCsv(path); });
  EXPECT_NE(message.find(path + ":3"), std::string::npos) << message;
  EXPECT_NE(message.find("expected 5 columns, found 4"), std::string::npos) << message;

  WriteText(path, header + "0,1,0,0.5,abc\n");
  message = ErrorOf([&] { ReadFeedbackCsv(path); });
  EXPECT_NE(message.find(path + ":2: column 5 (x1): 'abc' is not a number"), std::string::npos)
      << message;

  WriteText(path, header + "0,1,0,nan,1\n");
  message = ErrorOf([&] { ReadFeedbackCsv(path); });
  EXPECT_NE(message.find("column 4 (x0): 'nan' is not finite"), std::string::npos) << message;

  WriteText(path, header + "0,2,0,1,1\n");
  message = ErrorOf([&] { ReadFeedbackCsv(path); });
  EXPECT_NE(message.find("unsafe must be 0 or 1"), std::string::npos) << message;

  WriteText(path, "id,unsafe,true_cost,x0\n0,1,0,1\n");
  message = ErrorOf([&] { ReadFeedbackCsv(path); });
  EXPECT_NE(message.find(path + ":1"), std::string::npos) << message;

  message = ErrorOf([&] { ReadFeedbackCsv(path + ".missing"); });
  EXPECT_NE(message.find("cannot be opened"), std::string::npos) << message;
  std::filesystem::remove(path);
  std::filesystem::remove(ChecksumPath(path));
}

TEST(FeedbackCsvTest, FailedWriteLeavesNothingBehind) {
  const std::string path = TempPath("no_such_folder") + "/out.csv";
  EXPECT_THROW(WriteFeedbackCsv(SmallSet(), path), InputError);
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(StatesCsvTest, FeaturesOnlyOrFeedbackFormat) {
  const std::string path = TempPath("states.csv");
  WriteText(path, "x0,x1\n1,2\n3,4\n");
  StatesCsv states = ReadStatesCsv(path, 2);
  EXPECT_EQ(states.rows(), 2);
  EXPECT_TRUE(states.true_costs.empty());
  EXPECT_EQ(states.features[3], 4.0f);
  WriteFeedbackCsv(SmallSet(), path);
  states = ReadStatesCsv(path, 2);
  EXPECT_EQ(states.rows(), 3);
  EXPECT_EQ(states.true_costs.size(), 3u);
  const std::string message = ErrorOf([&] { ReadStatesCsv(path, 3); });
  EXPECT_NE(message.find("2 feature columns, the model reads 3"), std::string::npos) << message;
  std::filesystem::remove(path);
  std::filesystem::remove(ChecksumPath(path));
}

}  // namespace
}  // namespace rlsf::cost_learning
