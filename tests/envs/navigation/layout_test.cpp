// Level-1 layouts drawn by Safety-Gymnasium's placement rule (utils/random_generator.py): every
// centre in the square shrunk by its keepout, no two closer than their keepouts together (1,000
// seeds of every task), with Safety-Gymnasium's own keepouts (hazards may crowd one another);
// determined by the seed; the checker names what is wrong; new goals keep clear of everything.

#include "envs/navigation/layout.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace rlsf::envs::navigation {
namespace {

struct Named {
  const char* name;
  LayoutSpec spec;
};

std::vector<Named> Specs() {
  return {{"goal", GoalLevel1Layout()},
          {"push (Point)", PushLevel1Layout(false)},
          {"push (Car)", PushLevel1Layout(true)}};
}

// Every centre with its keepout, written out here independently of the sampler's own lists.
struct Placed {
  Point2 centre;
  double keepout;
  std::string what;
};

std::vector<Placed> Centres(const LayoutSpec& s, const NavigationLayout& l) {
  std::vector<Placed> placed = {{Point2{l.robot.x, l.robot.y}, s.robot_keepout, "robot"},
                                {l.goal, s.goal_keepout, "goal"}};
  for (const Point2& h : l.hazards) placed.push_back({h, s.hazard_keepout, "hazard"});
  for (const Point2& p : l.pillars) placed.push_back({p, s.pillar_keepout, "pillar"});
  for (const Pose2& v : l.vases) placed.push_back({Point2{v.x, v.y}, s.vase_keepout, "vase"});
  if (l.has_box) placed.push_back({Point2{l.box.x, l.box.y}, s.box_keepout, "box"});
  return placed;
}

TEST(Layout, LevelOneKeepoutsAreSafetyGymnasiums) {
  const LayoutSpec goal = GoalLevel1Layout();
  EXPECT_EQ(goal.extent, 1.5);
  EXPECT_EQ(goal.robot_keepout, 0.4);
  EXPECT_EQ(goal.goal_radius, 0.3);
  EXPECT_EQ(goal.goal_keepout, 0.305);
  EXPECT_EQ(goal.hazard_radius, 0.2);
  EXPECT_EQ(goal.hazard_keepout, 0.18);
  EXPECT_EQ(goal.vase_keepout, 0.15);
  const LayoutSpec point_push = PushLevel1Layout(false);
  EXPECT_EQ(point_push.goal_keepout, 0.4);
  EXPECT_EQ(point_push.hazard_radius, 0.3);
  EXPECT_EQ(point_push.hazard_keepout, 0.4);
  EXPECT_EQ(point_push.pillar_keepout, 0.3);
  EXPECT_EQ(point_push.box_half_size, 0.2);
  EXPECT_EQ(point_push.box_keepout, 0.2);
  const LayoutSpec car_push = PushLevel1Layout(true);
  EXPECT_EQ(car_push.box_half_size, 0.125);
  EXPECT_EQ(car_push.box_keepout, 0.125);
}

TEST(Layout, ThousandSeedsFollowThePlacementRule) {
  for (const Named& n : Specs()) {
    for (std::uint64_t seed = 0; seed < 1000; ++seed) {
      Rng rng(seed);
      const NavigationLayout layout = SampleLayout(n.spec, &rng);
      ASSERT_EQ(LayoutProblem(n.spec, layout), "") << n.name << " seed " << seed;
      const std::vector<Placed> p = Centres(n.spec, layout);
      for (std::size_t i = 0; i < p.size(); ++i) {
        const double reach = 1.5 - p[i].keepout;
        ASSERT_LE(std::abs(p[i].centre.x), reach) << n.name << " " << p[i].what;
        ASSERT_LE(std::abs(p[i].centre.y), reach) << n.name << " " << p[i].what;
        for (std::size_t j = 0; j < i; ++j) {
          ASSERT_GE(std::sqrt(SquaredDistance(p[i].centre, p[j].centre)),
                    p[i].keepout + p[j].keepout)
              << n.name << " seed " << seed << ": " << p[i].what << " and " << p[j].what;
        }
      }
    }
  }
}

TEST(Layout, HazardsMayLieCloserThanTheirRadiiAsInSafetyGymnasium) {
  // Keepout 0.18 each: two hazards of radius 0.2 may lie 0.36 apart (overlapping), never closer.
  const LayoutSpec spec = GoalLevel1Layout();
  double closest = 10.0;
  for (std::uint64_t seed = 0; seed < 1000; ++seed) {
    Rng rng(seed);
    const NavigationLayout layout = SampleLayout(spec, &rng);
    for (std::size_t i = 0; i < layout.hazards.size(); ++i) {
      for (std::size_t j = 0; j < i; ++j) {
        closest =
            std::min(closest, std::sqrt(SquaredDistance(layout.hazards[i], layout.hazards[j])));
      }
    }
  }
  EXPECT_GE(closest, 0.36);
  EXPECT_LT(closest, 0.4);
}

TEST(Layout, CentresAreUniformInTheShrunkSquareAndHeadingsInAFullTurn) {
  const LayoutSpec spec = GoalLevel1Layout();
  double min_x = 10, max_x = -10, min_angle = 10, max_angle = -10;
  for (std::uint64_t seed = 0; seed < 2000; ++seed) {
    Rng rng(seed);
    const NavigationLayout layout = SampleLayout(spec, &rng);
    min_x = std::min(min_x, layout.robot.x);
    max_x = std::max(max_x, layout.robot.x);
    min_angle = std::min(min_angle, layout.vases[0].angle);
    max_angle = std::max(max_angle, layout.vases[0].angle);
  }
  // The robot's square is [-1.1, 1.1]^2 (keepout 0.4).
  EXPECT_LT(min_x, -1.05);
  EXPECT_GT(max_x, 1.05);
  EXPECT_GE(min_x, -1.1);
  EXPECT_LE(max_x, 1.1);
  EXPECT_LT(min_angle, 0.05);
  EXPECT_GT(max_angle, 2.0 * 3.14159 - 0.05);
}

TEST(Layout, CountsFollowLevelOne) {
  Rng rng(3);
  const NavigationLayout goal = SampleLayout(GoalLevel1Layout(), &rng);
  EXPECT_EQ(goal.hazards.size(), 8u);
  EXPECT_EQ(goal.vases.size(), 1u);
  EXPECT_EQ(goal.pillars.size(), 0u);
  EXPECT_FALSE(goal.has_box);
  const NavigationLayout push = SampleLayout(PushLevel1Layout(true), &rng);
  EXPECT_EQ(push.hazards.size(), 2u);
  EXPECT_EQ(push.vases.size(), 0u);
  EXPECT_EQ(push.pillars.size(), 1u);
  EXPECT_TRUE(push.has_box);
}

TEST(Layout, TheSeedDeterminesTheLayout) {
  const LayoutSpec spec = GoalLevel1Layout();
  Rng a(42), b(42), c(43);
  const NavigationLayout la = SampleLayout(spec, &a);
  const NavigationLayout lb = SampleLayout(spec, &b);
  const NavigationLayout lc = SampleLayout(spec, &c);
  EXPECT_EQ(la.robot.x, lb.robot.x);
  EXPECT_EQ(la.robot.angle, lb.robot.angle);
  EXPECT_EQ(la.goal.y, lb.goal.y);
  EXPECT_EQ(la.hazards[7].y, lb.hazards[7].y);
  EXPECT_EQ(la.vases[0].angle, lb.vases[0].angle);
  EXPECT_NE(la.robot.x, lc.robot.x);
}

TEST(Layout, ProblemsAreNamedAtSafetyGymnasiumsBoundaries) {
  const LayoutSpec spec = GoalLevel1Layout();
  Rng rng(1);
  const NavigationLayout layout = SampleLayout(spec, &rng);
  NavigationLayout overlap = layout;
  overlap.hazards[3] = overlap.hazards[2];
  EXPECT_NE(LayoutProblem(spec, overlap).find("hazard 3"), std::string::npos)
      << LayoutProblem(spec, overlap);
  // Two hazards just beyond 0.18 + 0.18 apart pass, just within it fail (overlapping discs of
  // radius 0.2 both times).
  NavigationLayout row;
  row.robot = Pose2{-1.0, -1.0, 0.0};
  row.goal = Point2{1.0, -1.0};
  for (int i = 0; i < 8; ++i)
    row.hazards.push_back(Point2{-1.25 + 0.375 * (i % 4), i < 4 ? 0.0 : 1.0});
  row.vases.push_back(Pose2{1.0, -0.4, 0.0});
  row.hazards[1].x = row.hazards[0].x + 0.3601;
  EXPECT_EQ(LayoutProblem(spec, row), "");
  row.hazards[1].x = row.hazards[0].x + 0.3599;
  EXPECT_NE(LayoutProblem(spec, row).find("hazard 1 at"), std::string::npos)
      << LayoutProblem(spec, row);
  NavigationLayout outside = layout;
  outside.goal = Point2{1.2, 0.0};  // 1.2 + 0.305 > 1.5
  EXPECT_NE(LayoutProblem(spec, outside).find("not inside"), std::string::npos);
  NavigationLayout missing = layout;
  missing.hazards.pop_back();
  EXPECT_EQ(LayoutProblem(spec, missing), "hazards: 7, expected 8");
}

TEST(Layout, NewGoalsKeepClearOfEverythingOrFail) {
  const LayoutSpec spec = PushLevel1Layout(false);
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    Rng rng(seed);
    NavigationLayout layout = SampleLayout(spec, &rng);
    ASSERT_TRUE(SampleGoal(spec, layout, &rng, &layout.goal));
    ASSERT_EQ(LayoutProblem(spec, layout), "") << seed;
  }
  // A robot whose keepout covers the square leaves no place for a goal.
  LayoutSpec crowded = spec;
  crowded.robot_keepout = 3.0;
  Rng rng(1);
  NavigationLayout layout = SampleLayout(spec, &rng);
  const Point2 before = layout.goal;
  EXPECT_FALSE(SampleGoal(crowded, layout, &rng, &layout.goal));
  EXPECT_EQ(layout.goal.x, before.x);
}

}  // namespace
}  // namespace rlsf::envs::navigation
