// The drawing module: PNG canvases of the size asked, atomic writes that name the field on
// failure, an episode recorded from above as `rlsf rollout` runs it, and the cost map's bins.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/error.h"
#include "envs/classic/pendulum.h"
#include "envs/registry.h"
#include "render/canvas.h"
#include "render/cost_map.h"
#include "render/top_down.h"

namespace rlsf::render {
namespace {

// Width and height from a PNG's IHDR chunk.
std::pair<int, int> PngSize(const std::string& png) {
  EXPECT_GE(png.size(), 24u);
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto big_endian = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  return {static_cast<int>(big_endian(16)), static_cast<int>(big_endian(20))};
}

TEST(Canvas, PngOfTheSizeAskedAndAtomicWrites) {
  int calls = 0;
  const std::string png = RenderPng({123, 45}, [&](cairo_t* cr) {
    ++calls;
    cairo_set_source_rgb(cr, 1, 0, 0);
    cairo_paint(cr);
  });
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(PngSize(png), (std::pair<int, int>{123, 45}));
  const std::string path =
      (std::filesystem::temp_directory_path() / "rlsf_render_test.png").string();
  WritePngFile(path, png, "--out");
  EXPECT_EQ(std::filesystem::file_size(path), png.size());
  std::filesystem::remove(path);
  try {
    WritePngFile("/no/such/folder/x.png", png, "--out");
    ADD_FAILURE() << "wrote into a missing folder";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--out");
  }
}

TEST(TopDown, RecordsTheEpisodeRolloutRuns) {
  const auto env = envs::MakeEnvironment("driver_blocked");
  const envs::TopDownView* view = envs::AsTopDownView(*env);
  ASSERT_NE(view, nullptr);
  const TopDownEpisode episode = RecordEpisode(*env, *view, 5, true);
  EXPECT_EQ(episode.scenes.size(), episode.costs.size() + 1);  // the start, then each step
  EXPECT_EQ(episode.costs.size(), 100u);                       // the Driver's horizon
  double total = 0.0;
  for (double c : episode.costs) total += c;
  EXPECT_EQ(total, episode.total_cost);
  // The same seed, the same episode; the picture is drawn from it.
  EXPECT_EQ(RecordEpisode(*env, *view, 5, true).episode_return, episode.episode_return);
  const std::string png = RenderPng({400, 300}, [&](cairo_t* cr) {
    DrawEpisode(cr, episode, "title", {400, 300});
  });
  EXPECT_EQ(PngSize(png), (std::pair<int, int>{400, 300}));
  EXPECT_STREQ(KindLabel(envs::SceneKind::kHazard), "hazard");
  const std::vector<std::string> planar = PlanarTaskNames();
  EXPECT_NE(std::find(planar.begin(), planar.end(), "driver_blocked"), planar.end());
  EXPECT_EQ(std::find(planar.begin(), planar.end(), "pendulum"), planar.end());
}

// Every task has a frame (its top-down view, or its bodies), drawable at every step.
TEST(Frames, EveryTaskHasOne) {
  for (const std::string& name : envs::TaskNames()) {
    SCOPED_TRACE(name);
    const auto env = envs::MakeEnvironment(name);
    std::unique_ptr<envs::State> state = env->NewState();
    envs::Transition t(env->spec().obs_dim);
    env->Reset(3, state.get(), t.observation);
    envs::TopDownScene scene;
    ASSERT_TRUE(DescribeFrame(*env, *state, &scene));
    EXPECT_FALSE(scene.shapes.empty());
    EXPECT_LT(scene.min_x, scene.max_x);
    EXPECT_LT(scene.min_y, scene.max_y);
    const std::string png = RenderPng({200, 150}, [&](cairo_t* cr) {
      DrawFrame(cr, scene, {200, 150}, name, false);
    });
    EXPECT_EQ(PngSize(png), (std::pair<int, int>{200, 150}));
  }
}

// The side views: the pendulum's pole from its pivot, the hopper's body above its ground line.
TEST(Frames, BodiesWhereThePhysicsPutsThem) {
  const auto pendulum = envs::MakeEnvironment("pendulum");
  envs::PendulumState upright;  // theta 0: the tip straight above the pivot
  envs::TopDownScene scene;
  envs::AsBodyView(*pendulum)->DescribeBodies(upright, &scene);
  EXPECT_NEAR(scene.robot_x, 0.0, 1e-12);
  EXPECT_NEAR(scene.robot_y, 1.0, 1e-12);
  upright.theta = 0.5 * std::acos(-1.0);  // a quarter turn counter-clockwise: the tip at -x
  envs::AsBodyView(*pendulum)->DescribeBodies(upright, &scene);
  EXPECT_NEAR(scene.robot_x, -1.0, 1e-12);
  EXPECT_NEAR(scene.robot_y, 0.0, 1e-12);

  const auto hopper = envs::MakeEnvironment("hopper_velocity");
  std::unique_ptr<envs::State> state = hopper->NewState();
  envs::Transition t(hopper->spec().obs_dim);
  hopper->Reset(1, state.get(), t.observation);
  ASSERT_EQ(envs::AsTopDownView(*hopper), nullptr);
  envs::AsBodyView(*hopper)->DescribeBodies(*state, &scene);
  ASSERT_EQ(scene.shapes.front().kind, envs::SceneKind::kGround);
  const double ground = scene.shapes.front().y;
  for (std::size_t k = 1; k < scene.shapes.size(); ++k) {
    EXPECT_EQ(scene.shapes[k].kind, envs::SceneKind::kBody);
    EXPECT_GT(scene.shapes[k].y, ground) << k;  // standing: every part's centre above the floor
  }
  EXPECT_NEAR(scene.robot_y, 1.25, 0.05);  // the torso starts at z = 1.25 (Gymnasium's)
}

TEST(CostMap, CountsTheBinsVisited) {
  envs::TopDownScene layout;  // [-1, 1]^2
  const std::vector<double> x = {-0.9, -0.9, 0.9}, y = {-0.9, -0.9, 0.9};
  const std::vector<std::uint8_t> truly = {1, 0, 0}, learnt = {1, 1, 0};
  const CostMapPicture picture = DrawCostMap(layout, x, y, truly, learnt, 4, {300, 200}, "t");
  EXPECT_EQ(picture.visited_bins, 2);  // two visits share a bin
  EXPECT_EQ(PngSize(picture.png), (std::pair<int, int>{300, 200}));
}

}  // namespace
}  // namespace rlsf::render
