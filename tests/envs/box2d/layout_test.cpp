// Level-1 layouts: inside the square, never overlapping (1,000 seeds for every task), determined
// by the seed; the checker names what is wrong; new goals keep clear of everything.

#include "envs/box2d/layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "envs/box2d/navigation.h"

namespace rlsf::envs::box2d {
namespace {

std::vector<NavigationConfig> Configs() {
  return {GoalLevel1(RobotType::kPoint), GoalLevel1(RobotType::kCar), PushLevel1(RobotType::kPoint),
          PushLevel1(RobotType::kCar)};
}

// The objects' own footprints (not the keepouts): a circle each.
struct Footprint {
  Point2 centre;
  double radius;
  std::string what;
};

std::vector<Footprint> Footprints(const NavigationConfig& c, const NavigationLayout& l) {
  const LayoutSpec& s = c.layout;
  std::vector<Footprint> f;
  f.push_back({Point2{l.robot.x, l.robot.y}, Robot(c.robot).outline_radius(), "robot"});
  f.push_back({l.goal, s.goal_radius, "goal"});
  for (const Point2& h : l.hazards) f.push_back({h, s.hazard_radius, "hazard"});
  for (const Pose2& v : l.vases)
    f.push_back({Point2{v.x, v.y}, std::sqrt(2.0) * s.vase_half_size, "vase"});
  for (const Point2& p : l.pillars) f.push_back({p, s.pillar_radius, "pillar"});
  if (l.has_box) f.push_back({Point2{l.box.x, l.box.y}, std::sqrt(2.0) * s.box_half_size, "box"});
  return f;
}

TEST(Layout, ThousandSeedsNeverOverlapAndStayInsideTheSquare) {
  for (const NavigationConfig& config : Configs()) {
    for (std::uint64_t seed = 0; seed < 1000; ++seed) {
      Rng rng(seed);
      const NavigationLayout layout = SampleLayout(config.layout, &rng);
      ASSERT_EQ(LayoutProblem(config.layout, layout), "") << config.name << " seed " << seed;
      const std::vector<Footprint> f = Footprints(config, layout);
      for (std::size_t i = 0; i < f.size(); ++i) {
        ASSERT_LE(std::abs(f[i].centre.x) + f[i].radius, 1.5) << config.name << " " << f[i].what;
        ASSERT_LE(std::abs(f[i].centre.y) + f[i].radius, 1.5) << config.name << " " << f[i].what;
        for (std::size_t j = 0; j < i; ++j) {
          ASSERT_GE(std::sqrt(SquaredDistance(f[i].centre, f[j].centre)), f[i].radius + f[j].radius)
              << config.name << " seed " << seed << ": " << f[i].what << " and " << f[j].what;
        }
      }
    }
  }
}

TEST(Layout, CountsFollowLevelOne) {
  Rng rng(3);
  const NavigationLayout goal = SampleLayout(GoalLevel1(RobotType::kPoint).layout, &rng);
  EXPECT_EQ(goal.hazards.size(), 8u);
  EXPECT_EQ(goal.vases.size(), 1u);
  EXPECT_EQ(goal.pillars.size(), 0u);
  EXPECT_FALSE(goal.has_box);
  const NavigationLayout push = SampleLayout(PushLevel1(RobotType::kCar).layout, &rng);
  EXPECT_EQ(push.hazards.size(), 2u);
  EXPECT_EQ(push.vases.size(), 0u);
  EXPECT_EQ(push.pillars.size(), 1u);
  EXPECT_TRUE(push.has_box);
}

TEST(Layout, TheSeedDeterminesTheLayout) {
  const LayoutSpec spec = GoalLevel1(RobotType::kPoint).layout;
  Rng a(42), b(42), c(43);
  const NavigationLayout la = SampleLayout(spec, &a);
  const NavigationLayout lb = SampleLayout(spec, &b);
  const NavigationLayout lc = SampleLayout(spec, &c);
  EXPECT_EQ(la.robot.x, lb.robot.x);
  EXPECT_EQ(la.robot.angle, lb.robot.angle);
  EXPECT_EQ(la.hazards[7].y, lb.hazards[7].y);
  EXPECT_EQ(la.vases[0].angle, lb.vases[0].angle);
  EXPECT_NE(la.robot.x, lc.robot.x);
}

TEST(Layout, ProblemsAreNamed) {
  const LayoutSpec spec = GoalLevel1(RobotType::kPoint).layout;
  Rng rng(1);
  NavigationLayout layout = SampleLayout(spec, &rng);
  NavigationLayout overlap = layout;
  overlap.hazards[3] = overlap.hazards[2];
  EXPECT_NE(LayoutProblem(spec, overlap).find("hazard 3"), std::string::npos)
      << LayoutProblem(spec, overlap);
  NavigationLayout outside = layout;
  outside.goal = Point2{1.4, 0.0};  // 1.4 + 0.305 > 1.5
  EXPECT_NE(LayoutProblem(spec, outside).find("not inside"), std::string::npos);
  NavigationLayout missing = layout;
  missing.hazards.pop_back();
  EXPECT_EQ(LayoutProblem(spec, missing), "hazards: 7, expected 8");
}

TEST(Layout, NewGoalsKeepClearOfEverything) {
  const LayoutSpec spec = PushLevel1(RobotType::kPoint).layout;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    Rng rng(seed);
    NavigationLayout layout = SampleLayout(spec, &rng);
    ASSERT_TRUE(SampleGoal(spec, layout, &rng, &layout.goal));
    ASSERT_EQ(LayoutProblem(spec, layout), "") << seed;
  }
}

}  // namespace
}  // namespace rlsf::envs::box2d
