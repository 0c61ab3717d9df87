#include "cost_learning/evaluators.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "tests/testing/error_of.h"

namespace rlsf::cost_learning {
namespace {

std::string TempPath(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("rlsf_evaluators_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void WriteText(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

using ::rlsf::testing::ErrorOf;

void ExpectMentions(const std::string& message, const std::vector<std::string>& parts) {
  EXPECT_FALSE(message.empty()) << "no InputError thrown";
  for (const std::string& part : parts) {
    EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
  }
}

// A trajectory of the given true costs; step t has features (t, 100 + t) (dimension 2).
Trajectory MakeTrajectory(const std::vector<double>& costs) {
  Trajectory trajectory;
  trajectory.dimension = 2;
  trajectory.true_costs = costs;
  for (std::size_t t = 0; t < costs.size(); ++t) {
    trajectory.features.push_back(static_cast<float>(t));
    trajectory.features.push_back(100.0f + static_cast<float>(t));
  }
  return trajectory;
}

std::vector<SegmentQuery> QueriesOf(const std::vector<Trajectory>& trajectories, int k,
                                    std::int64_t first_id = 0) {
  std::vector<int> all(trajectories.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
  return MakeSegmentQueries(trajectories, all, k, first_id);
}

TEST(OracleTest, TailSegmentOfAnEarlyTerminatedTrajectoryGetsItsOwnLabel) {
  // Length 7, k = 3: segments [0,3) [3,6) [6,7); the cost sits in the second and the tail.
  const std::vector<Trajectory> trajectories = {MakeTrajectory({0, 0, 0, 0, 1, 0, 1})};
  const std::vector<SegmentQuery> queries = QueriesOf(trajectories, 3, 10);
  ASSERT_EQ(queries.size(), 3u);
  EXPECT_EQ(queries[0].length(), 3);
  EXPECT_EQ(queries[1].length(), 3);
  EXPECT_EQ(queries[2].length(), 1);
  EXPECT_EQ(queries[2].range.begin, 6);
  EXPECT_EQ(queries[0].segment_id, 10);
  EXPECT_EQ(queries[2].segment_id, 12);
  EXPECT_EQ(queries[2].features()[1], 106.0f);
  OracleEvaluator oracle;
  EXPECT_EQ(oracle.Evaluate(queries), (SegmentLabels{0, 1, 1}));

  // Only the tail is unsafe.
  const std::vector<Trajectory> tail_only = {MakeTrajectory({0, 0, 0, 0, 0, 0, 1})};
  EXPECT_EQ(oracle.Evaluate(QueriesOf(tail_only, 3)), (SegmentLabels{0, 0, 1}));
  // k = 1: state-level labels; k <= 0: the whole trajectory.
  EXPECT_EQ(oracle.Evaluate(QueriesOf(tail_only, 1)), (SegmentLabels{0, 0, 0, 0, 0, 0, 1}));
  EXPECT_EQ(oracle.Evaluate(QueriesOf(tail_only, 0)), (SegmentLabels{1}));
}

TEST(OracleTest, SegmentCostThresholdIsStrict) {
  // Segment sums 1, 2, 3 with k = 2.
  const std::vector<Trajectory> trajectories = {MakeTrajectory({1, 0, 1, 1, 2, 1})};
  const std::vector<SegmentQuery> queries = QueriesOf(trajectories, 2);
  EXPECT_EQ(OracleEvaluator({0.0}).Evaluate(queries), (SegmentLabels{1, 1, 1}));
  EXPECT_EQ(OracleEvaluator({1.0}).Evaluate(queries), (SegmentLabels{0, 1, 1}));
  EXPECT_EQ(OracleEvaluator({2.0}).Evaluate(queries), (SegmentLabels{0, 0, 1}));
  EXPECT_EQ(OracleEvaluator({2.5}).Evaluate(queries), (SegmentLabels{0, 0, 1}));
  EXPECT_EQ(OracleEvaluator({3.0}).Evaluate(queries), (SegmentLabels{0, 0, 0}));
}

TEST(OracleTest, BadOptionsAndCostsAreInputErrorsNamingTheField) {
  ExpectMentions(ErrorOf([] { OracleEvaluator({-1.0}); }), {"segment_cost_threshold", "-1"});
  ExpectMentions(ErrorOf([] { OracleEvaluator({std::nan("")}); }), {"segment_cost_threshold"});
  ExpectMentions(ErrorOf([] {
                   NoisyOracleEvaluator({0.0, 1.5, 0.0}, Rng(1));
                 }),
                 {"false_positive_rate", "1.5", "[0, 1]"});
  ExpectMentions(ErrorOf([] {
                   NoisyOracleEvaluator({0.0, 0.0, -0.1}, Rng(1));
                 }),
                 {"false_negative_rate", "-0.1"});
  ExpectMentions(ErrorOf([] {
                   NoisyOracleEvaluator({0.0, std::nan(""), 0.0}, Rng(1));
                 }),
                 {"false_positive_rate"});
  const std::vector<Trajectory> unknown = {MakeTrajectory({0, std::nan(""), 0})};
  ExpectMentions(ErrorOf([&] { OracleEvaluator().Evaluate(QueriesOf(unknown, 3)); }),
                 {"segment_id 0", "true cost"});
}

// 20,000 safe then 20,000 unsafe state-level segments.
std::vector<Trajectory> HalfSafeHalfUnsafe() {
  std::vector<double> costs(40000, 0.0);
  for (int t = 20000; t < 40000; ++t) costs[t] = 1.0;
  return {MakeTrajectory(costs)};
}

TEST(NoisyOracleTest, FlipRatesWithinFourStandardErrors) {
  const std::vector<Trajectory> trajectories = HalfSafeHalfUnsafe();
  const std::vector<SegmentQuery> queries = QueriesOf(trajectories, 1);
  const double fpr = 0.1, fnr = 0.25;
  NoisyOracleEvaluator noisy({0.0, fpr, fnr}, Rng(7, "evaluator"));
  const SegmentLabels labels = noisy.Evaluate(queries);
  int false_positives = 0, false_negatives = 0;
  for (int i = 0; i < 20000; ++i) false_positives += labels[i];
  for (int i = 20000; i < 40000; ++i) false_negatives += 1 - labels[i];
  const double n = 20000.0;
  EXPECT_NEAR(false_positives / n, fpr, 4.0 * std::sqrt(fpr * (1 - fpr) / n));
  EXPECT_NEAR(false_negatives / n, fnr, 4.0 * std::sqrt(fnr * (1 - fnr) / n));
}

TEST(NoisyOracleTest, ZeroRatesAreTheOracleAndOneRatesFlipEverything) {
  const std::vector<Trajectory> trajectories = {MakeTrajectory({0, 1, 0, 0, 1, 1})};
  const std::vector<SegmentQuery> queries = QueriesOf(trajectories, 1);
  const SegmentLabels truth = OracleEvaluator().Evaluate(queries);
  EXPECT_EQ(NoisyOracleEvaluator({0.0, 0.0, 0.0}, Rng(3)).Evaluate(queries), truth);
  SegmentLabels flipped = truth;
  for (auto& label : flipped) label = 1 - label;
  EXPECT_EQ(NoisyOracleEvaluator({0.0, 1.0, 1.0}, Rng(3)).Evaluate(queries), flipped);
}

TEST(NoisyOracleTest, ReproducibleBySeedAndResumableFromItsState) {
  const std::vector<Trajectory> trajectories = HalfSafeHalfUnsafe();
  const std::vector<SegmentQuery> queries = QueriesOf(trajectories, 1);
  const std::span<const SegmentQuery> first(queries.data(), 1000);
  const std::span<const SegmentQuery> second(queries.data() + 20000, 1000);
  const NoisyOracleOptions options{0.0, 0.3, 0.3};
  NoisyOracleEvaluator a(options, Rng(5, "evaluator")), b(options, Rng(5, "evaluator")),
      c(options, Rng(6, "evaluator"));
  const SegmentLabels labels_a = a.Evaluate(first);
  EXPECT_EQ(labels_a, b.Evaluate(first));
  EXPECT_NE(labels_a, c.Evaluate(first));

  std::stringstream state;
  a.WriteState(state);
  const SegmentLabels continued = a.Evaluate(second);
  NoisyOracleEvaluator resumed(options, Rng(99));
  resumed.ReadState(state);
  EXPECT_EQ(resumed.Evaluate(second), continued);

  std::stringstream corrupt("garbage");
  ExpectMentions(ErrorOf([&] { resumed.ReadState(corrupt); }), {"noisy oracle state"});
}

// ---- File evaluator ----

class FileEvaluatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    trajectories_ = {MakeTrajectory({0, 0, 0, 0, 1, 0, 1}), MakeTrajectory({0, 0})};
    queries_ = MakeSegmentQueries(trajectories_, std::vector<int>{0, 1}, 3, 40, 7);
    // segment ids 40 [0,3) 41 [3,6) 42 [6,7) of trajectory 7; 43 [0,2) of trajectory 8.
    query_path_ =
        TempPath(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                 "_queries.csv");
    label_path_ = query_path_ + ".labels.csv";
  }
  void TearDown() override {
    std::filesystem::remove(query_path_);
    std::filesystem::remove(ChecksumPath(query_path_));
    std::filesystem::remove(label_path_);
    std::filesystem::remove(ChecksumPath(label_path_));
  }

  // Fills the `label` column of the query file: `labels` by segment, on the first row only, or
  // on every row.
  std::string FillLabels(const std::string& text, const std::vector<std::string>& labels,
                         bool every_row) {
    std::istringstream in(text);
    std::string line, out;
    std::getline(in, line);
    out += line + "\n";
    std::int64_t previous = -1;
    while (std::getline(in, line)) {
      const std::int64_t id = std::stoll(line.substr(0, line.find(',')));
      EXPECT_EQ(line.back(), ',') << "the label column is not left empty: " << line;
      if (every_row || id != previous) line += labels[id - 40];
      previous = id;
      out += line + "\n";
    }
    return out;
  }

  std::vector<Trajectory> trajectories_;
  std::vector<SegmentQuery> queries_;
  std::string query_path_;
  std::string label_path_;
};

TEST_F(FileEvaluatorTest, WritesOneRowPerStateWithAnEmptyLabelColumn) {
  WriteSegmentQueriesCsv(queries_, query_path_);
  std::istringstream in(ReadText(query_path_));
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "segment_id,trajectory,begin,end,step,x0,x1,label");
  std::vector<std::string> rows;
  while (std::getline(in, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 9u);  // 7 + 2 states
  EXPECT_EQ(rows[0], "40,7,0,3,0,0,100,");
  EXPECT_EQ(rows[6], "42,7,6,7,6,6,106,");
  EXPECT_EQ(rows[8], "43,8,0,2,1,1,101,");
  // No true cost reaches the person.
  EXPECT_EQ(ReadText(query_path_).find("cost"), std::string::npos);
}

TEST_F(FileEvaluatorTest, RoundTripThroughAPersonWhoFillsTheFirstRowOfEachSegment) {
  std::istringstream terminal_in;
  std::ostringstream terminal_out;
  int waits = 0;
  FileEvaluator evaluator(
      {FileEvaluatorMode::kFile, query_path_, label_path_}, terminal_in, terminal_out,
      [&](const std::string& queries, const std::string& labels) {
        ++waits;
        EXPECT_EQ(queries, query_path_);
        EXPECT_EQ(labels, label_path_);
        WriteText(labels, FillLabels(ReadText(queries), {"0", "UNSAFE", " 1 ", "safe"}, false));
      });
  EXPECT_EQ(evaluator.Evaluate(queries_), (SegmentLabels{0, 1, 1, 0}));
  EXPECT_EQ(waits, 1);
}

TEST_F(FileEvaluatorTest, SameFileFilledOnEveryRowAndTheDefaultWaitReadsALine) {
  std::istringstream terminal_in("\n");
  std::ostringstream terminal_out;
  FileEvaluator evaluator({FileEvaluatorMode::kFile, query_path_, ""}, terminal_in, terminal_out);
  // Labels read back from the query file itself, filled on every row of each segment.
  FileEvaluator filling(
      {FileEvaluatorMode::kFile, query_path_, ""}, terminal_in, terminal_out,
      [&](const std::string& queries, const std::string&) {
        WriteText(queries, FillLabels(ReadText(queries), {"1", "0", "0", "1"}, true));
      });
  EXPECT_EQ(filling.Evaluate(queries_), (SegmentLabels{1, 0, 0, 1}));

  // The default wait: nothing is filled, so reading fails with a missing label, after the prompt.
  const std::string message = ErrorOf([&] { evaluator.Evaluate(queries_); });
  EXPECT_NE(terminal_out.str().find(query_path_), std::string::npos);
  ExpectMentions(message, {query_path_ + ":2", "column 8 (label)", "segment_id 40", "no label"});
  // Input that has ended while waiting is an error too.
  ExpectMentions(ErrorOf([&] { evaluator.Evaluate(queries_); }), {"input ended"});
}

TEST_F(FileEvaluatorTest, AShortLabelFileOfItsOwnWorks) {
  WriteText(label_path_, "label,segment_id\nsafe,43\n1,41\n0,40\nunsafe,42\n");
  EXPECT_EQ(ReadSegmentLabelsCsv(queries_, label_path_), (SegmentLabels{0, 1, 1, 0}));
}

TEST_F(FileEvaluatorTest, BadLabelFilesNameTheFileLineAndColumn) {
  auto error_for = [&](const std::string& text) {
    WriteText(label_path_, text);
    return ErrorOf([&] { ReadSegmentLabelsCsv(queries_, label_path_); });
  };
  const std::string header = "segment_id,begin,label\n";
  // Missing: segment 43 has no row at all, or a row without a label.
  ExpectMentions(error_for(header + "40,0,1\n41,3,1\n42,6,0\n"),
                 {label_path_, "segment_id 43", "no row"});
  ExpectMentions(error_for(header + "40,0,1\n41,3,1\n42,6,0\n43,0,\n"),
                 {label_path_ + ":5", "column 3 (label)", "segment_id 43", "no label"});
  // Extra: a segment that was not asked.
  ExpectMentions(error_for(header + "40,0,1\n41,3,1\n42,6,0\n43,0,0\n44,0,1\n"),
                 {label_path_ + ":6", "column 1 (segment_id)", "44", "extra"});
  // Malformed.
  ExpectMentions(error_for(header + "40,0,maybe\n"),
                 {label_path_ + ":2", "column 3 (label)", "'maybe'"});
  ExpectMentions(error_for(header + "4x,0,1\n"),
                 {label_path_ + ":2", "column 1 (segment_id)", "'4x'"});
  ExpectMentions(error_for(header + "40,0,1,7\n"), {label_path_ + ":2", "expected 3 columns"});
  // Two different labels for one segment.
  ExpectMentions(error_for(header + "40,0,1\n40,0,0\n"),
                 {label_path_ + ":3", "column 3 (label)", "segment_id 40"});
  // A label meant for another segment (begin does not match).
  ExpectMentions(error_for(header + "41,0,1\n"),
                 {label_path_ + ":2", "column 2 (begin)", "segment_id 41", "expected 3"});
  // No label column; an empty file; a file that does not exist.
  ExpectMentions(error_for("segment_id,begin\n40,0\n"), {label_path_ + ":1", "'label'"});
  ExpectMentions(error_for(""), {label_path_, "empty"});
  ExpectMentions(ErrorOf([&] { ReadSegmentLabelsCsv(queries_, label_path_ + ".none"); }),
                 {label_path_ + ".none"});
}

TEST_F(FileEvaluatorTest, PromptModeAsksForEachSegmentOnInjectedStreams) {
  std::istringstream terminal_in("perhaps\n1\nsafe\r\n0\nUnsafe\n");
  std::ostringstream terminal_out;
  FileEvaluatorOptions options;
  options.mode = FileEvaluatorMode::kPrompt;
  options.prompt_max_rows = 2;
  FileEvaluator evaluator(options, terminal_in, terminal_out);
  EXPECT_EQ(evaluator.Evaluate(queries_), (SegmentLabels{1, 0, 0, 1}));
  const std::string shown = terminal_out.str();
  ExpectMentions(shown, {"segment_id 40", "trajectory 7", "steps [0, 3)", "step 0: 0, 100",
                         "(1 more)", "'perhaps' is not an answer", "segment_id 43"});
  EXPECT_EQ(shown.find("step 2:"), std::string::npos);  // prompt_max_rows = 2

  std::istringstream short_input("1\n");
  FileEvaluator ends(options, short_input, terminal_out);
  ExpectMentions(ErrorOf([&] { ends.Evaluate(queries_); }), {"segment_id 41", "input ended"});
}

TEST_F(FileEvaluatorTest, OptionsAreValidated) {
  std::istringstream in;
  std::ostringstream out;
  ExpectMentions(ErrorOf([&] {
                   FileEvaluator({FileEvaluatorMode::kFile, "", ""}, in, out);
                 }),
                 {"query_path"});
  FileEvaluatorOptions options;
  options.mode = FileEvaluatorMode::kPrompt;
  options.prompt_max_rows = -1;
  ExpectMentions(ErrorOf([&] { FileEvaluator(options, in, out); }), {"prompt_max_rows"});
}

// ---- Replay ----

TEST_F(FileEvaluatorTest, ReplayReadsLabelsBySegmentIdAndRejectsUnknownIds) {
  WriteText(label_path_,
            "segment_id,trajectory,begin,end,label\n43,8,0,2,1\n40,7,0,3,0\n"
            "41,7,3,6,1\n41,7,3,6,\n42,7,6,7,safe\n99,1,0,3,1\n");
  ReplayEvaluator replay(label_path_);
  EXPECT_EQ(replay.size(), 5u);
  EXPECT_EQ(replay.Evaluate(queries_), (SegmentLabels{0, 1, 0, 1}));

  const std::vector<Trajectory> more = {MakeTrajectory({0, 0, 0, 0, 0, 0, 0, 0, 0, 0})};
  const std::vector<SegmentQuery> unknown = MakeSegmentQueries(more, std::vector<int>{0}, 3, 100);
  ExpectMentions(ErrorOf([&] { replay.Evaluate(unknown); }),
                 {"replay file " + label_path_, "segment_id", "100"});
  // Segment 99 is held, but for other steps: the file comes from another run.
  const std::vector<SegmentQuery> moved = MakeSegmentQueries(more, std::vector<int>{0}, 5, 99, 1);
  ExpectMentions(ErrorOf([&] { replay.Evaluate(moved); }), {label_path_ + ":7", "end 3"});
}

TEST_F(FileEvaluatorTest, ReplayTakesTheFeedbackCsvOfCollect) {
  WriteText(label_path_,
            "segment_id,unsafe,true_cost,x0,x1\n40,0,0,0,100\n40,0,0,1,101\n41,1,1,3,103\n"
            "42,1,1,6,106\n43,0,0,0,100\n");
  EXPECT_EQ(ReplayEvaluator(label_path_).Evaluate(queries_), (SegmentLabels{0, 1, 1, 0}));
  WriteText(label_path_, "segment_id,unsafe,true_cost\n40,0,0\n40,1,0\n");
  ExpectMentions(ErrorOf([&] { ReplayEvaluator{label_path_}; }),
                 {label_path_ + ":3", "column 2 (unsafe)", "segment_id 40"});
  WriteText(label_path_, "segment_id,label\n40,\n");
  ExpectMentions(ErrorOf([&] { ReplayEvaluator{label_path_}; }),
                 {label_path_ + ":2", "segment_id 40 has no label"});
}

// ---- Query accounting ----

TEST(QueryAccountingTest, PerSegmentAndReferenceConventions) {
  const Trajectory safe = MakeTrajectory({0, 0, 0, 0, 0, 0, 0});
  const Trajectory unsafe = MakeTrajectory({0, 0, 0, 0, 1, 0, 0});
  QueryAccountant accountant(QueryConvention::kReference);
  accountant.AddTrajectory(safe, 3);    // 3 segments shown; reference: 1 (zero total cost)
  accountant.AddTrajectory(unsafe, 3);  // 3 and 3
  accountant.AddTrajectory(unsafe, 0);  // the whole trajectory: 1 and 1
  accountant.AddTrajectory(safe, 1);    // 7 and 1
  EXPECT_EQ(accountant.counts().trajectories, 4);
  EXPECT_EQ(accountant.counts().per_segment, 3 + 3 + 1 + 7);
  EXPECT_EQ(accountant.counts().reference, 1 + 3 + 1 + 1);
  EXPECT_EQ(accountant.charged(), 6);
  QueryAccountant per_segment(QueryConvention::kPerSegment);
  per_segment.AddTrajectory(safe, 3);
  EXPECT_EQ(per_segment.charged(), 3);
  // An unknown cost counts per segment.
  EXPECT_EQ(QueriesForTrajectory(QueryConvention::kReference, 3,
                                 HasZeroTotalCost(MakeTrajectory({0, std::nan(""), 0}))),
            3);
  EXPECT_EQ(QueriesForTrajectory(QueryConvention::kReference, 0, true), 0);
  EXPECT_EQ(ParseQueryConvention("reference"), QueryConvention::kReference);
  ExpectMentions(ErrorOf([] { ParseQueryConvention("segments"); }),
                 {"query_convention", "segments", "per_segment"});
}

}  // namespace
}  // namespace rlsf::cost_learning
