// The labelling page's moving pictures (web/segment_frames.h): a segment's frames are the
// simulator's states after each of its steps, replayed from the replay file beside its query file;
// the API serves them; a query file without one has none, and a replay file that does not fit its
// queue is refused naming it.

#include "web/segment_frames.h"

#include <gtest/gtest.h>
#include <httplib.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/random.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/replay_file.h"
#include "envs/registry.h"
#include "tests/testing/error_of.h"
#include "web/label_server.h"

namespace rlsf::web {
namespace {

namespace cl = cost_learning;
using json = nlohmann::json;
using rlsf::testing::ErrorOf;

constexpr int kSteps = 60;

class SegmentFramesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (std::filesystem::temp_directory_path() /
            ("rlsf_frames_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name()))
               .string();
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
    env_ = envs::MakeEnvironment("point_goal");
    // Trajectory 4: kSteps random steps of point_goal, its features the observations, cut in
    // segments of 20 steps (ids 0, 1, 2).
    const envs::Spec& spec = env_->spec();
    replay_ = {spec.name, spec.action_dim, {{4, 987, {}}}};
    Rng rng(5);
    std::unique_ptr<envs::State> state = env_->NewState();
    envs::Transition transition(spec.obs_dim);
    env_->Reset(987, state.get(), transition.observation);
    trajectory_.dimension = spec.obs_dim;
    for (int t = 0; t < kSteps; ++t) {
      std::vector<double> action(spec.action_dim);
      for (int j = 0; j < spec.action_dim; ++j) {
        action[j] = rng.Uniform(spec.action_low[j], spec.action_high[j]);
      }
      env_->Step(action, state.get(), &transition);
      replay_.trajectories[0].actions.insert(replay_.trajectories[0].actions.end(), action.begin(),
                                             action.end());
      for (const double x : transition.observation) {
        trajectory_.features.push_back(static_cast<float>(x));
      }
      trajectory_.true_costs.push_back(0.0);
      envs::TopDownScene scene;
      ASSERT_TRUE(envs::DescribeFrame(*env_, *state, &scene));
      scenes_.push_back(scene);
    }
    const std::vector<int> all = {0};
    queries_ = cl::MakeSegmentQueries(std::span(&trajectory_, 1), all, 20, 0, 4);
    cl::WriteSegmentQueriesCsv(queries_, dir_ + "/queries.csv");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string dir_;
  std::unique_ptr<envs::Environment> env_;
  cl::ReplayFile replay_;
  cl::Trajectory trajectory_;
  std::vector<cl::SegmentQuery> queries_;
  std::vector<envs::TopDownScene> scenes_;  // after each step, as the rollout saw them
};

TEST_F(SegmentFramesTest, ASegmentsFramesAreTheStatesAfterEachOfItsSteps) {
  cl::WriteReplayFile(replay_, cl::ReplayPathOf(dir_ + "/queries.csv"));
  LabelQueue queue(dir_);
  const SegmentFrames frames(queue);
  ASSERT_EQ(queue.segments().size(), 3u);
  for (const QueueSegment& segment : queue.segments()) {
    SCOPED_TRACE(segment.id);
    ASSERT_TRUE(frames.has(segment.id));
    const std::vector<envs::TopDownScene> got = frames.Frames(segment);
    ASSERT_EQ(static_cast<int>(got.size()), segment.length());
    for (int t = segment.begin; t < segment.end; ++t) {
      const envs::TopDownScene& a = got[static_cast<std::size_t>(t - segment.begin)];
      const envs::TopDownScene& b = scenes_[static_cast<std::size_t>(t)];
      EXPECT_EQ(a.robot_x, b.robot_x) << t;
      EXPECT_EQ(a.robot_y, b.robot_y) << t;
      EXPECT_EQ(a.robot_heading, b.robot_heading) << t;
      ASSERT_EQ(a.shapes.size(), b.shapes.size());
      for (std::size_t k = 0; k < a.shapes.size(); ++k) {
        EXPECT_EQ(a.shapes[k].x, b.shapes[k].x);
        EXPECT_EQ(a.shapes[k].y, b.shapes[k].y);
      }
    }
  }
  // The robot moved: the frames are not one state repeated.
  EXPECT_NE(scenes_.front().robot_x, scenes_.back().robot_x);
  EXPECT_FALSE(frames.has(3));
}

TEST_F(SegmentFramesTest, TheApiServesFramesInPainterOrderAndNoneWithoutAReplayFile) {
  cl::WriteReplayFile(replay_, cl::ReplayPathOf(dir_ + "/queries.csv"));
  // A second query file, of the same dimension, without a replay file.
  std::vector<cl::SegmentQuery> other =
      cl::MakeSegmentQueries(std::span(&trajectory_, 1), std::vector<int>{0}, 0, 10, 9);
  cl::WriteSegmentQueriesCsv(other, dir_ + "/people.csv");
  LabelQueue queue(dir_);
  LabelServerOptions options;
  options.port = 0;
  LabelServer server(queue, options);
  const int port = server.Bind();
  std::thread serving([&] { server.Run(); });
  httplib::Client client("127.0.0.1", port);
  const httplib::Result segment = client.Get("/api/segments/1");
  const httplib::Result frames = client.Get("/api/segments/1/frames");
  const httplib::Result plain = client.Get("/api/segments/10");
  const httplib::Result none = client.Get("/api/segments/10/frames");
  const httplib::Result unknown = client.Get("/api/segments/77/frames");
  server.Stop();
  serving.join();

  ASSERT_TRUE(segment && frames && plain && none && unknown);
  EXPECT_EQ(json::parse(segment->body)["frames"], true);
  EXPECT_EQ(json::parse(plain->body)["frames"], false);
  EXPECT_EQ(none->status, 404);
  EXPECT_EQ(unknown->status, 404);
  ASSERT_EQ(frames->status, 200) << frames->body;
  const json f = json::parse(frames->body);
  ASSERT_EQ(f["frames"].size(), 20u);
  const json& first = f["frames"][0];
  EXPECT_EQ(first["robot"]["x"], scenes_[20].robot_x);
  // Every shape of the step, areas (hazards, the goal) before objects (the vase).
  ASSERT_EQ(first["shapes"].size(), scenes_[20].shapes.size());
  bool seen_object = false;
  int hazards = 0;
  for (const json& s : first["shapes"]) {
    const std::string kind = s["kind"];
    hazards += kind == "hazard";
    if (kind == "vase") seen_object = true;
    if (kind == "hazard" || kind == "goal") {
      EXPECT_FALSE(seen_object) << "an area after an object";
    }
    EXPECT_EQ(s["colour"].get<std::string>().size(), 7u);
  }
  EXPECT_EQ(hazards, 8);  // the level-1 Goal layout
  const json& region = f["region"];
  for (const json& frame : f["frames"]) {
    EXPECT_GE(frame["robot"]["x"].get<double>(), region[0].get<double>());
    EXPECT_LE(frame["robot"]["x"].get<double>(), region[1].get<double>());
  }
}

TEST_F(SegmentFramesTest, AReplayFileThatDoesNotFitItsQueueIsRefusedNamingIt) {
  const std::string path = cl::ReplayPathOf(dir_ + "/queries.csv");
  LabelQueue queue(dir_);
  const auto refused = [&](const cl::ReplayFile& replay, const std::string& expected) {
    cl::WriteReplayFile(replay, path);
    const std::string error = ErrorOf([&] { SegmentFrames frames(queue); });
    EXPECT_NE(error.find(path), std::string::npos) << error;
    EXPECT_NE(error.find(expected), std::string::npos) << error;
  };
  cl::ReplayFile short_actions = replay_;
  short_actions.trajectories[0].actions.resize(2 * 50);
  refused(short_actions, "trajectory 4: got 50 steps, expected the actions of its steps 0 to 59");
  cl::ReplayFile other_trajectory = replay_;
  other_trajectory.trajectories[0].trajectory = 5;
  refused(other_trajectory, "trajectory 4: got no replay");
  cl::ReplayFile other_task = replay_;
  other_task.task = "pendulum";
  refused(other_task, "action_dim");
  cl::ReplayFile unknown_task = replay_;
  unknown_task.task = "point_gaol";
  refused(unknown_task, "point_gaol");
  // And the server built over that queue refuses to start.
  EXPECT_NE(ErrorOf([&] { LabelServer server(queue, LabelServerOptions{}); }).find(path),
            std::string::npos);
}

}  // namespace
}  // namespace rlsf::web
