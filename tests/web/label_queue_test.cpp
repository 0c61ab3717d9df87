// The labelling queue: the segments of the file evaluator's query files, labels on disk before
// they are acknowledged (also across kill -9), undo, two clients on one segment, a torn log line,
// bad input refused without a trace, and label files the existing readers accept.

#include "web/label_queue.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"
#include "tests/testing/error_of.h"
#include "tests/web/queue_fixture.h"

namespace rlsf::web {
namespace {

using ::rlsf::testing::ErrorOf;

using testing::QueueFolder;

using LabelQueueTest = QueueFolder;

TEST_F(LabelQueueTest, ListsTheSegmentsOfEveryQueryFileWithTheirStates) {
  LabelQueue queue(dir_);
  ASSERT_EQ(queue.segments().size(), 5u);
  const std::vector<std::int64_t> ids = {10, 11, 12, 13, 20};
  for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(queue.segments()[i].id, ids[i]);
  const QueueSegment& tail = queue.segment(12);
  EXPECT_EQ(tail.trajectory, 0);
  EXPECT_EQ(tail.begin, 8);
  EXPECT_EQ(tail.end, 10);
  EXPECT_EQ(tail.length(), 2);
  EXPECT_EQ(tail.dimension, 3);
  EXPECT_EQ(tail.file, "iteration_0_queries.csv");
  // Step 9 of trajectory 0: (9.5, -9, 9).
  EXPECT_EQ(tail.features, (std::vector<double>{8.5, -8, 8, 9.5, -9, 9}));
  const QueueSegment& whole = queue.segment(20);
  EXPECT_EQ(whole.trajectory, 2);
  EXPECT_EQ(whole.length(), 5);
  EXPECT_EQ(whole.features[3 * 4 + 2], 204.0);
  EXPECT_EQ(whole.file, "iteration_1_queries.csv");
  EXPECT_EQ(queue.progress().Text(), "0 of 5 labelled");
  EXPECT_FALSE(queue.label(10).has_value());
}

TEST_F(LabelQueueTest, LabelsAreInTheLogWhenTheCallReturnsAndSurviveAReopen) {
  {
    LabelQueue queue(dir_);
    const LabelEvent event = queue.Label(11, "unsafe", "tab-a");
    EXPECT_EQ(event.sequence, 1);
    // On disk already, before the queue is closed.
    const std::vector<std::string> lines = LogLines();
    ASSERT_EQ(lines.size(), 1u);
    EXPECT_NE(lines[0].find("\"segment\":11"), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("\"label\":\"unsafe\""), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("\"client\":\"tab-a\""), std::string::npos) << lines[0];
    EXPECT_NE(lines[0].find("\"seq\":1"), std::string::npos) << lines[0];
    queue.Label(20, "safe", "tab-a");
    queue.Label(13, "skip", "");
    EXPECT_EQ(queue.progress().Text(), "2 of 5 labelled (1 skipped)");
    // The list and its progress line, read together, in the order of segments().
    const LabelQueue::Snapshot snapshot = queue.snapshot();
    ASSERT_EQ(snapshot.labels.size(), 5u);
    EXPECT_FALSE(snapshot.labels[0].has_value());
    EXPECT_EQ(snapshot.labels[1]->label, SegmentLabel::kUnsafe);
    EXPECT_EQ(snapshot.labels[3]->label, SegmentLabel::kSkip);
    EXPECT_EQ(snapshot.labels[4]->label, SegmentLabel::kSafe);
    EXPECT_EQ(snapshot.progress.Text(), "2 of 5 labelled (1 skipped)");
  }
  LabelQueue reopened(dir_);
  ASSERT_TRUE(reopened.label(11).has_value());
  EXPECT_EQ(reopened.label(11)->label, SegmentLabel::kUnsafe);
  EXPECT_EQ(reopened.label(20)->label, SegmentLabel::kSafe);
  EXPECT_EQ(reopened.label(13)->label, SegmentLabel::kSkip);
  EXPECT_EQ(reopened.label(13)->client, "anonymous");
  EXPECT_FALSE(reopened.label(10).has_value());
  EXPECT_EQ(reopened.events().size(), 3u);
  EXPECT_EQ(reopened.Label(10, "safe", "tab-b").sequence, 4);
}

TEST_F(LabelQueueTest, LabelFilesAreReadByTheLabelReaderTheReplayEvaluatorAndFitCost) {
  LabelQueue queue(dir_);
  const std::vector<std::string> labels = {"safe", "unsafe", "unsafe", "safe", "unsafe"};
  const std::vector<std::int64_t> ids = {10, 11, 12, 13, 20};
  for (std::size_t i = 0; i < ids.size(); ++i) queue.Label(ids[i], labels[i], "tab-a");
  queue.Label(13, "unsafe", "tab-b");  // changed: the later label counts
  const cost_learning::SegmentLabels expected = {0, 1, 1, 1, 1};

  const std::vector<cost_learning::SegmentQuery> queries = AllQueries();
  EXPECT_EQ(cost_learning::ReadSegmentLabelsCsv(queries, dir_ + "/labels.csv"), expected);
  cost_learning::ReplayEvaluator replay(dir_ + "/labels.csv");
  EXPECT_EQ(replay.Evaluate(queries), expected);

  const cost_learning::FeedbackSet feedback =
      cost_learning::ReadFeedbackCsv(dir_ + "/feedback.csv");
  ASSERT_EQ(feedback.segments(), 5);
  EXPECT_EQ(feedback.dimension(), 3);
  EXPECT_EQ(feedback.rows(), 4 + 4 + 2 + 3 + 5);
  for (std::int64_t s = 0; s < 5; ++s) EXPECT_EQ(feedback.segment_unsafe(s), expected[s] == 1);
  EXPECT_EQ(feedback.row(feedback.segment_begin(4))[2], 200.0f);  // trajectory 2, step 0

  // Skipped and unlabelled segments have no row: the reader then names the one missing.
  queue.Label(12, "skip", "tab-a");
  try {
    cost_learning::ReadSegmentLabelsCsv(queries, dir_ + "/labels.csv");
    FAIL() << "segment 12 was skipped, its label must be missing";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("segment_id 12"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cost_learning::ReadFeedbackCsv(dir_ + "/feedback.csv").segments(), 4);
}

// The files of a queue prove their integrity: a log line changed since it was written (another
// segment) is refused naming the line; a query file changed since the run wrote it (a state's
// digit) is refused before the queue opens; labels.csv and feedback.csv changed since
// the queue wrote them are refused by their readers. A query file whose label column a person
// filled in is still a label file (its states are checked against the queries).
TEST_F(LabelQueueTest, FilesChangedSinceTheyWereWrittenAreRefused) {
  {
    LabelQueue queue(dir_);
    for (const std::int64_t id : {10, 11, 12, 13, 20}) queue.Label(id, "unsafe", "tab-a");
  }
  const auto flip_digit = [&](const std::string& name) {
    std::string text = Read(name);
    const std::size_t at = text.find_first_of("123456789", text.find('\n'));
    text[at] = text[at] == '9' ? '8' : static_cast<char>(text[at] + 1);
    std::ofstream(dir_ + "/" + name, std::ios::binary | std::ios::trunc) << text;
  };
  // A label's line in the log with its segment changed (11 -> 12, a segment the queue holds).
  const std::string log = Read("labels.log");
  std::string changed = log;
  const std::size_t second = changed.find("\"segment\":11");
  ASSERT_NE(second, std::string::npos) << log;
  changed[second + 11] = '2';
  std::ofstream(dir_ + "/labels.log", std::ios::binary | std::ios::trunc) << changed;
  EXPECT_NE(ErrorOf([&] { LabelQueue queue(dir_); }).find(dir_ + "/labels.log:2: fnv1a64"),
            std::string::npos);
  std::ofstream(dir_ + "/labels.log", std::ios::binary | std::ios::trunc) << log;

  const std::vector<cost_learning::SegmentQuery> queries = AllQueries();
  flip_digit("labels.csv");
  EXPECT_NE(ErrorOf([&] {
              cost_learning::ReadSegmentLabelsCsv(queries, dir_ + "/labels.csv");
            }).find(dir_ + "/labels.csv: changed since rlsf wrote it"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { cost_learning::ReplayEvaluator replay(dir_ + "/labels.csv"); }), "");
  flip_digit("feedback.csv");
  EXPECT_NE(ErrorOf([&] {
              cost_learning::ReadFeedbackCsv(dir_ + "/feedback.csv");
            }).find(dir_ + "/feedback.csv: changed since rlsf wrote it"),
            std::string::npos);

  const std::string original = Read("iteration_1_queries.csv");
  flip_digit("iteration_1_queries.csv");
  EXPECT_NE(ErrorOf([&] {
              LabelQueue queue(dir_);
            }).find(dir_ + "/iteration_1_queries.csv: changed since rlsf wrote it"),
            std::string::npos);
  // Filled in by a person: the label reader takes it.
  std::string filled = original;
  for (std::size_t at = filled.find(",\n"); at != std::string::npos; at = filled.find(",\n", at)) {
    filled.insert(at + 1, "unsafe");
  }
  std::ofstream(dir_ + "/iteration_1_queries.csv", std::ios::binary | std::ios::trunc) << filled;
  EXPECT_EQ(cost_learning::ReadSegmentLabelsCsv(second_, dir_ + "/iteration_1_queries.csv"),
            cost_learning::SegmentLabels{1});
}

TEST_F(LabelQueueTest, UndoTakesBackTheClientsOwnLastLabels) {
  LabelQueue queue(dir_);
  queue.Label(10, "safe", "tab-a");
  queue.Label(11, "unsafe", "tab-a");
  queue.Label(12, "unsafe", "tab-b");
  const LabelEvent undo = queue.Undo("tab-a");
  EXPECT_EQ(undo.label, "undo");
  EXPECT_EQ(undo.segment_id, 11);
  EXPECT_EQ(undo.undoes, 2);
  EXPECT_FALSE(queue.label(11).has_value());
  EXPECT_EQ(queue.label(12)->label, SegmentLabel::kUnsafe);  // tab-b's label is not tab-a's
  EXPECT_EQ(queue.Undo("tab-a").segment_id, 10);
  EXPECT_FALSE(queue.label(10).has_value());
  try {
    queue.Undo("tab-a");
    FAIL() << "nothing left to undo";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "undo");
    EXPECT_EQ(e.value(), "tab-a");
  }
  EXPECT_EQ(LogLines().size(), 5u);  // the refused undo wrote nothing
  EXPECT_EQ(queue.progress().Text(), "1 of 5 labelled");
  // The undone state is what a reopen rebuilds.
  const std::string labels_csv = Read("labels.csv");
  EXPECT_EQ(labels_csv, "segment_id,trajectory,begin,end,label\n12,0,8,10,unsafe\n");
}

TEST_F(LabelQueueTest, TwoClientsOnOneSegmentTheLaterWinsAndBothStayInTheLog) {
  {
    LabelQueue queue(dir_);
    queue.Label(11, "safe", "tab-a");
    queue.Label(11, "unsafe", "tab-b");
    EXPECT_EQ(queue.label(11)->label, SegmentLabel::kUnsafe);
    EXPECT_EQ(queue.label(11)->client, "tab-b");
    EXPECT_EQ(queue.label(11)->sequence, 2);
    // tab-a takes its (overruled) label back: tab-b's still stands.
    queue.Undo("tab-a");
    EXPECT_EQ(queue.label(11)->label, SegmentLabel::kUnsafe);
    queue.Label(11, "safe", "tab-a");
    // tab-b takes its label back: tab-a's later one stands.
    queue.Undo("tab-b");
    EXPECT_EQ(queue.label(11)->label, SegmentLabel::kSafe);
    EXPECT_EQ(queue.label(11)->client, "tab-a");
    const std::vector<std::string> lines = LogLines();
    ASSERT_EQ(lines.size(), 5u);
    EXPECT_NE(lines[0].find("\"client\":\"tab-a\""), std::string::npos);
    EXPECT_NE(lines[1].find("\"client\":\"tab-b\""), std::string::npos);
  }
  // The same answer after a reopen.
  LabelQueue reopened(dir_);
  EXPECT_EQ(reopened.label(11)->label, SegmentLabel::kSafe);
  EXPECT_EQ(reopened.label(11)->sequence, 4);
}

TEST_F(LabelQueueTest, ATornLastLogLineIsIgnoredWithAWarningAndCutOff) {
  {
    LabelQueue queue(dir_);
    queue.Label(10, "unsafe", "tab-a");
    queue.Label(11, "safe", "tab-a");
  }
  const std::string whole = Read("labels.log");
  {
    std::ofstream log(dir_ + "/labels.log", std::ios::app | std::ios::binary);
    log << R"({"seq":3,"segment":12,"label":"uns)";  // a write cut by a crash
  }
  std::ostringstream warnings;
  {
    LabelQueue queue(dir_, &warnings);
    EXPECT_NE(warnings.str().find("torn last line"), std::string::npos) << warnings.str();
    EXPECT_NE(warnings.str().find("labels.log:3"), std::string::npos) << warnings.str();
    EXPECT_EQ(queue.events().size(), 2u);
    EXPECT_FALSE(queue.label(12).has_value());
    EXPECT_EQ(queue.label(10)->label, SegmentLabel::kUnsafe);
    EXPECT_EQ(Read("labels.log"), whole);  // cut back to the last whole line
    EXPECT_EQ(queue.Label(12, "safe", "tab-a").sequence, 3);
  }
  std::ostringstream none;
  LabelQueue again(dir_, &none);
  EXPECT_EQ(none.str(), "");
  EXPECT_EQ(again.label(12)->label, SegmentLabel::kSafe);
}

TEST_F(LabelQueueTest, ABadLineBeforeTheLastIsAnErrorNamingTheLine) {
  {
    LabelQueue queue(dir_);
    queue.Label(10, "unsafe", "tab-a");
  }
  {
    std::ofstream log(dir_ + "/labels.log", std::ios::app | std::ios::binary);
    log << "garbage\n"
        << R"({"seq":2,"segment":11,"label":"safe","client":"x","time":"t"})"
        << "\n";
  }
  try {
    LabelQueue queue(dir_);
    FAIL() << "a bad line in the middle of the log must not be skipped";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("labels.log:2"), std::string::npos) << e.what();
  }
  // An event for a segment the queue does not hold names the field.
  std::filesystem::remove(dir_ + "/labels.log");
  {
    std::ofstream log(dir_ + "/labels.log", std::ios::binary);
    log << R"({"seq":1,"segment":99,"label":"safe","client":"x","time":"t"})"
        << "\n";
  }
  try {
    LabelQueue queue(dir_);
    FAIL() << "segment 99 is not in the queue";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("labels.log:1: segment: got 99"), std::string::npos)
        << e.what();
  }
}

TEST_F(LabelQueueTest, BadInputNamesTheFieldAndChangesNothing) {
  LabelQueue queue(dir_);
  queue.Label(10, "safe", "tab-a");
  const std::string log = Read("labels.log");
  const std::string labels = Read("labels.csv");
  const auto refused = [&](auto call, const std::string& field, const std::string& value) {
    try {
      call();
      ADD_FAILURE() << "accepted; expected an InputError for " << field;
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), field) << e.what();
      EXPECT_EQ(e.value(), value) << e.what();
    }
    EXPECT_EQ(Read("labels.log"), log);
    EXPECT_EQ(Read("labels.csv"), labels);
  };
  refused([&] { queue.Label(99, "safe", "tab-a"); }, "segment", "99");
  refused([&] { queue.Label(11, "maybe", "tab-a"); }, "label", "maybe");
  refused([&] { queue.Label(11, "Safe ", "tab-a"); }, "label", "Safe ");
  refused([&] { queue.Label(11, "undo", "tab-a"); }, "label", "undo");
  refused([&] { queue.Label(11, "safe", "tab a<script>"); }, "client", "tab a<script>");
  refused([&] { queue.segment(-1); }, "segment", "-1");
  EXPECT_EQ(queue.events().size(), 1u);
  EXPECT_FALSE(queue.label(11).has_value());
}

TEST_F(LabelQueueTest, ASecondQueueOnTheSameFolderIsRefused) {
  LabelQueue queue(dir_);
  try {
    LabelQueue second(dir_);
    FAIL() << "two servers on one queue would interleave their sequence numbers";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("locked"), std::string::npos) << e.what();
  }
}

TEST_F(LabelQueueTest, MalformedQueryFilesNameTheFileLineAndColumn) {
  const auto refused = [&](const std::string& text, const std::string& where) {
    {
      std::ofstream out(dir_ + "/iteration_2_queries.csv", std::ios::binary);
      out << text;
    }
    try {
      LabelQueue queue(dir_);
      ADD_FAILURE() << "accepted:\n" << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    }
  };
  const std::string header = "segment_id,trajectory,begin,end,step,x0,x1,x2,label\n";
  refused("segment_id,unsafe,true_cost,x0\n", "iteration_2_queries.csv:1: column 2");
  refused(header + "30,5,0,2,0,1,2,3,\n", "segment_id 30 ends after 1 of its 2 rows");
  refused(header + "30,5,0,2,0,1,2,3,\n30,5,0,2,5,1,2,3,\n",
          "iteration_2_queries.csv:3: column 5 (step)");
  refused(header + "30,5,0,1,0,1,x,3,\n", "iteration_2_queries.csv:2: column 7 (x1)");
  refused(header + "11,5,0,1,0,1,2,3,\n", "segment_id 11 again");
  refused("segment_id,trajectory,begin,end,step,x0,label\n30,5,0,1,0,1,\n",
          "1 feature columns, but");
  std::filesystem::remove(dir_ + "/iteration_2_queries.csv");
  std::filesystem::remove(dir_ + "/iteration_0_queries.csv");
  std::filesystem::remove(dir_ + "/iteration_1_queries.csv");
  try {
    LabelQueue queue(dir_);
    FAIL() << "a folder without query files";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "queue folder");
  }
}

// kill -9 while labelling: every label the child had acknowledged (written to the pipe after
// Label() returned) is there when the queue is opened again.
TEST_F(LabelQueueTest, KillNineLosesNoAcknowledgedLabel) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(pipe_fds[0]);
    LabelQueue queue(dir_);
    for (int i = 0;; ++i) {
      const std::int64_t id = std::vector<std::int64_t>{10, 11, 12, 13, 20}[i % 5];
      const LabelEvent event = queue.Label(id, i % 2 == 0 ? "unsafe" : "safe", "child");
      const std::int64_t acknowledged = event.sequence;
      if (::write(pipe_fds[1], &acknowledged, sizeof(acknowledged)) != sizeof(acknowledged)) {
        ::_exit(1);
      }
    }
  }
  ::close(pipe_fds[1]);
  std::int64_t acknowledged = 0;
  int acknowledgements = 0;
  while (acknowledgements < 40 && ::read(pipe_fds[0], &acknowledged, sizeof(acknowledged)) ==
                                      static_cast<ssize_t>(sizeof(acknowledged))) {
    ++acknowledgements;
  }
  ::kill(child, SIGKILL);  // before any assertion, so that the child never outlives the test
  int status = 0;
  ::waitpid(child, &status, 0);
  ::close(pipe_fds[0]);
  ASSERT_EQ(acknowledgements, 40);
  ASSERT_EQ(acknowledged, 40);
  ASSERT_TRUE(WIFSIGNALED(status));
  std::ostringstream warnings;
  LabelQueue queue(dir_, &warnings);
  const std::vector<LabelEvent> events = queue.events();
  ASSERT_GE(static_cast<std::int64_t>(events.size()), acknowledged);
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence, static_cast<std::int64_t>(i) + 1);
    EXPECT_EQ(events[i].label, i % 2 == 0 ? "unsafe" : "safe");
  }
}

}  // namespace
}  // namespace rlsf::web
