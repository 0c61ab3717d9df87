// Replay files (cost_learning/replay_file.h): what they hold reads back bit for bit, and anything
// else than the format is refused naming the file and the field.

#include "cost_learning/replay_file.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "tests/testing/error_of.h"

namespace rlsf::cost_learning {
namespace {

using rlsf::testing::ErrorOf;

class ReplayFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        std::filesystem::temp_directory_path() / ("rlsf_replay_file_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
    path_ = (dir_ / "iteration_3_queries.replay.json").string();
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  // `text` as a hand-made file (no checksum file).
  void WriteText(const std::string& text) {
    std::filesystem::remove(ChecksumPath(path_));
    std::ofstream(path_) << text;
  }

  std::filesystem::path dir_;
  std::string path_;
};

TEST_F(ReplayFileTest, ItsPathIsTheQueryFilesWithAnotherEnding) {
  EXPECT_EQ(ReplayPathOf("run/feedback/iteration_3_queries.csv"),
            "run/feedback/iteration_3_queries.replay.json");
  EXPECT_EQ(ReplayPathOf("queries.csv"), "queries.replay.json");
}

TEST_F(ReplayFileTest, SeedsAndActionsReadBackBitForBit) {
  ReplayFile replay{"point_goal", 2, {}};
  replay.trajectories.push_back(
      {7,
       std::numeric_limits<std::uint64_t>::max(),
       {0.1, -1.0 / 3.0, std::nextafter(1.0, 2.0), -0.0, 1e-300, 5e-324}});
  replay.trajectories.push_back({12, 0, {}});
  WriteReplayFile(replay, path_);
  EXPECT_TRUE(std::filesystem::exists(ChecksumPath(path_)));
  const ReplayFile back = ReadReplayFile(path_);
  EXPECT_EQ(back.task, "point_goal");
  EXPECT_EQ(back.action_dim, 2);
  ASSERT_EQ(back.trajectories.size(), 2u);
  EXPECT_EQ(back.trajectories[0].trajectory, 7);
  EXPECT_EQ(back.trajectories[0].reset_seed, std::numeric_limits<std::uint64_t>::max());
  ASSERT_EQ(back.trajectories[0].actions.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.trajectories[0].actions[i]),
              std::bit_cast<std::uint64_t>(replay.trajectories[0].actions[i]))
        << i;
  }
  EXPECT_EQ(back.find(12), &back.trajectories[1]);
  EXPECT_EQ(back.find(8), nullptr);
}

TEST_F(ReplayFileTest, AFileChangedSinceItWasWrittenIsRefused) {
  WriteReplayFile({"pendulum", 1, {{0, 5, {0.25, 0.5}}}}, path_);
  std::string text;
  {
    std::ifstream in(path_);
    std::getline(in, text);
  }
  text[text.find("0.25")] = '1';
  std::ofstream(path_) << text << "\n";
  EXPECT_NE(ErrorOf([&] { ReadReplayFile(path_); }).find(path_), std::string::npos);
}

TEST_F(ReplayFileTest, AnythingElseIsRefusedNamingTheField) {
  EXPECT_NE(ErrorOf([&] {
              WriteReplayFile({"pendulum", 2, {{0, 5, {0.25}}}}, path_);
            }).find("whole steps of 2"),
            std::string::npos);
  const std::string good_head =
      R"({"format": "rlsf-replay", "task": "pendulum", "action_dim": 1, )";
  const std::pair<std::string, std::string> cases[] = {
      {"not json", "not a JSON object"},
      {R"({"format": "other", "task": "x", "action_dim": 1, "trajectories": []})", "format"},
      {R"({"format": "rlsf-replay", "action_dim": 1, "trajectories": []})", "task: got nothing"},
      {R"({"format": "rlsf-replay", "task": "p", "action_dim": 0, "trajectories": []})",
       "action_dim"},
      {R"({"format": "rlsf-replay", "task": "p", "action_dim": -2, "trajectories": []})",
       "action_dim: got -2"},
      {good_head + R"("trajectories": {}})", "trajectories: got {}"},
      {good_head + R"("trajectories": [3]})", "trajectories[0]"},
      {good_head + R"("trajectories": [{"trajectory": -1, "reset_seed": 1, "actions": []}]})",
       "trajectory: got -1"},
      {good_head + R"("trajectories": [{"trajectory": 1, "reset_seed": 1, "actions": []},
                                       {"trajectory": 1, "reset_seed": 2, "actions": []}]})",
       "trajectories[1]: trajectory"},
      {good_head + R"("trajectories": [{"trajectory": 1, "reset_seed": 1.5, "actions": []}]})",
       "reset_seed: got 1.5"},
      {good_head + R"("trajectories": [{"trajectory": 1, "reset_seed": 1, "actions": ["a"]}]})",
       "actions: got '\"a\"'"},
      {good_head + R"("trajectories": [{"trajectory": 1, "reset_seed": 1, "actions": [null]}]})",
       "actions: got 'null'"},
  };
  for (const auto& [text, expected] : cases) {
    WriteText(text);
    const std::string error = ErrorOf([&] { ReadReplayFile(path_); });
    EXPECT_NE(error.find(expected), std::string::npos) << text << "\n -> " << error;
    EXPECT_NE(error.find(path_), std::string::npos) << error;
  }
  // Whole steps of the file's action_dim.
  WriteText(R"({"format": "rlsf-replay", "task": "p", "action_dim": 2, "trajectories": [)"
            R"({"trajectory": 1, "reset_seed": 1, "actions": [1, 2, 3]}]})");
  EXPECT_NE(ErrorOf([&] { ReadReplayFile(path_); }).find("3 values, expected whole steps of 2"),
            std::string::npos);
}

}  // namespace
}  // namespace rlsf::cost_learning
