// The layout seen from above: every object once, with its size, pose and an id kept by its place
// in the layout; a region that covers the placement square.

#include "envs/navigation/scene.h"

#include <gtest/gtest.h>

#include "tests/envs/navigation/test_layouts.h"

namespace rlsf::envs::navigation {
namespace {

TEST(DescribeLayout, DrawsEveryObjectOnceWithItsSize) {
  TopDownScene scene;
  scene.shapes.resize(3);  // replaced, not appended to
  const NavigationLayout goal = testing::GoalLayout();
  DescribeLayout(GoalLevel1Layout(), goal, &scene);
  EXPECT_EQ(scene.min_x, -1.8);
  EXPECT_EQ(scene.max_y, 1.8);
  ASSERT_EQ(scene.shapes.size(), 10u);  // 8 hazards, the goal, the vase
  for (int i = 0; i < 8; ++i) {
    EXPECT_EQ(scene.shapes[i].kind, SceneKind::kHazard);
    EXPECT_EQ(scene.shapes[i].radius, 0.2);
    EXPECT_EQ(scene.shapes[i].id, i + 1);
  }
  EXPECT_EQ(scene.shapes[3].x, goal.hazards[3].x);
  EXPECT_EQ(scene.shapes[8].kind, SceneKind::kGoal);
  EXPECT_EQ(scene.shapes[8].radius, 0.3);
  EXPECT_EQ(scene.shapes[9].kind, SceneKind::kVase);
  EXPECT_EQ(scene.shapes[9].form, SceneForm::kRectangle);
  EXPECT_EQ(scene.shapes[9].half_width, 0.1);
  EXPECT_EQ(scene.shapes[9].angle, 0.3);

  DescribeLayout(PushLevel1Layout(true), testing::PushLayout(), &scene);
  ASSERT_EQ(scene.shapes.size(), 5u);  // 2 hazards, the pillar, the goal, the box
  EXPECT_EQ(scene.shapes[0].radius, 0.3);
  EXPECT_EQ(scene.shapes[2].kind, SceneKind::kPillar);
  EXPECT_EQ(scene.shapes[4].kind, SceneKind::kBox);
  EXPECT_EQ(scene.shapes[4].half_length, 0.125);
  EXPECT_EQ(scene.shapes[4].x, -0.3);
}

}  // namespace
}  // namespace rlsf::envs::navigation
