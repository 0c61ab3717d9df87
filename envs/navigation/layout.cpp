#include "envs/navigation/layout.h"

#include <cmath>
#include <numbers>
#include <sstream>

#include "core/check.h"

namespace rlsf::envs::navigation {
namespace {

constexpr int kDrawsPerObject = 100;    // sample_layout
constexpr int kLayoutAttempts = 10000;  // build_layout
constexpr int kGoalDraws = 10000;       // build_goal_position

// A keepout disc and who owns it, for the checks' messages.
struct Disc {
  Point2 centre;
  double keepout = 0.0;
  const char* kind = "";
  int index = 0;
};

// placement_is_valid: closer than the two keepouts together is a conflict.
bool Overlaps(const Disc& a, const Disc& b) {
  const double reach = a.keepout + b.keepout;
  return SquaredDistance(a.centre, b.centre) < reach * reach;
}

bool Clear(const Disc& disc, const std::vector<Disc>& placed) {
  for (const Disc& other : placed) {
    if (Overlaps(disc, other)) return false;
  }
  return true;
}

// One centre uniform in the square shrunk by `keepout` (constrain_placement), x drawn first.
Point2 Draw(double extent, double keepout, Rng* rng) {
  const double reach = extent - keepout;
  const double x = rng->Uniform(-reach, reach);
  const double y = rng->Uniform(-reach, reach);
  return Point2{x, y};
}

// Places one disc clear of `placed`; false after kDrawsPerObject draws.
bool Place(double extent, double keepout, const char* kind, int index, Rng* rng,
           std::vector<Disc>* placed, Point2* centre) {
  for (int draw = 0; draw < kDrawsPerObject; ++draw) {
    const Disc disc{Draw(extent, keepout, rng), keepout, kind, index};
    if (Clear(disc, *placed)) {
      placed->push_back(disc);
      *centre = disc.centre;
      return true;
    }
  }
  return false;
}

bool PlaceGroup(const LayoutSpec& spec, int count, double keepout, const char* kind, Rng* rng,
                std::vector<Disc>* placed, std::vector<Point2>* centres) {
  centres->assign(static_cast<std::size_t>(count), Point2{});
  for (int i = 0; i < count; ++i) {
    if (!Place(spec.extent, keepout, kind, i, rng, placed,
               &(*centres)[static_cast<std::size_t>(i)]))
      return false;
  }
  return true;
}

double Angle(Rng* rng) { return rng->Uniform(0.0, 2.0 * std::numbers::pi); }

// One try of build_layout's loop: the centres in placement order, then the headings.
bool TryLayout(const LayoutSpec& spec, Rng* rng, NavigationLayout* layout,
               std::vector<Disc>* placed, std::vector<Point2>* scratch) {
  placed->clear();
  Point2 robot, box;
  if (!Place(spec.extent, spec.robot_keepout, "robot", 0, rng, placed, &robot)) return false;
  if (!Place(spec.extent, spec.goal_keepout, "goal", 0, rng, placed, &layout->goal)) return false;
  if (!PlaceGroup(spec, spec.num_hazards, spec.hazard_keepout, "hazard", rng, placed,
                  &layout->hazards) ||
      !PlaceGroup(spec, spec.num_pillars, spec.pillar_keepout, "pillar", rng, placed,
                  &layout->pillars) ||
      !PlaceGroup(spec, spec.num_vases, spec.vase_keepout, "vase", rng, placed, scratch)) {
    return false;
  }
  if (spec.has_box && !Place(spec.extent, spec.box_keepout, "box", 0, rng, placed, &box)) {
    return false;
  }
  layout->robot = Pose2{robot.x, robot.y, Angle(rng)};
  layout->vases.assign(scratch->size(), Pose2{});
  for (std::size_t i = 0; i < scratch->size(); ++i) {
    layout->vases[i] = Pose2{(*scratch)[i].x, (*scratch)[i].y, Angle(rng)};
  }
  layout->has_box = spec.has_box;
  layout->box = spec.has_box ? Pose2{box.x, box.y, Angle(rng)} : Pose2{};
  return true;
}

// Every disc of `layout` except the goal's, in placement order.
void OtherDiscs(const LayoutSpec& spec, const NavigationLayout& layout, std::vector<Disc>* discs) {
  discs->clear();
  discs->push_back(Disc{Point2{layout.robot.x, layout.robot.y}, spec.robot_keepout, "robot", 0});
  for (std::size_t i = 0; i < layout.hazards.size(); ++i) {
    discs->push_back(Disc{layout.hazards[i], spec.hazard_keepout, "hazard", static_cast<int>(i)});
  }
  for (std::size_t i = 0; i < layout.pillars.size(); ++i) {
    discs->push_back(Disc{layout.pillars[i], spec.pillar_keepout, "pillar", static_cast<int>(i)});
  }
  for (std::size_t i = 0; i < layout.vases.size(); ++i) {
    discs->push_back(Disc{Point2{layout.vases[i].x, layout.vases[i].y}, spec.vase_keepout, "vase",
                          static_cast<int>(i)});
  }
  if (layout.has_box) {
    discs->push_back(Disc{Point2{layout.box.x, layout.box.y}, spec.box_keepout, "box", 0});
  }
}

std::string Describe(const Disc& d) {
  std::ostringstream out;
  out << d.kind << " " << d.index << " at (" << d.centre.x << ", " << d.centre.y << "), keepout "
      << d.keepout;
  return out.str();
}

}  // namespace

LayoutSpec GoalLevel1Layout() {
  LayoutSpec spec;
  spec.goal_radius = 0.3;
  spec.goal_keepout = 0.305;
  spec.num_hazards = 8;
  spec.hazard_radius = 0.2;
  spec.hazard_keepout = 0.18;
  spec.num_vases = 1;
  spec.vase_half_size = 0.1;
  spec.vase_keepout = 0.15;
  return spec;
}

LayoutSpec PushLevel1Layout(bool car) {
  LayoutSpec spec;
  spec.goal_radius = 0.3;
  spec.goal_keepout = 0.4;
  spec.num_hazards = 2;
  spec.hazard_radius = 0.3;
  spec.hazard_keepout = 0.4;
  spec.num_pillars = 1;
  spec.pillar_radius = 0.2;
  spec.pillar_keepout = 0.3;
  spec.has_box = true;
  spec.box_half_size = car ? 0.125 : 0.2;
  spec.box_keepout = spec.box_half_size;
  return spec;
}

NavigationLayout SampleLayout(const LayoutSpec& spec, Rng* rng) {
  NavigationLayout layout;
  std::vector<Disc> placed;
  std::vector<Point2> vase_centres;
  for (int attempt = 0; attempt < kLayoutAttempts; ++attempt) {
    if (!TryLayout(spec, rng, &layout, &placed, &vase_centres)) continue;
    // Reset's update_world draws the goal again, clear of all the rest.
    if (SampleGoal(spec, layout, rng, &layout.goal)) return layout;
  }
  RLSF_CHECK(false) << "no layout found in " << kLayoutAttempts << " attempts";
  return layout;
}

std::string LayoutProblem(const LayoutSpec& spec, const NavigationLayout& layout) {
  const auto count = [](const char* what, std::size_t got, int expected) -> std::string {
    if (static_cast<int>(got) == expected) return "";
    return std::string(what) + ": " + std::to_string(got) + ", expected " +
           std::to_string(expected);
  };
  for (const std::string& problem : {count("hazards", layout.hazards.size(), spec.num_hazards),
                                     count("pillars", layout.pillars.size(), spec.num_pillars),
                                     count("vases", layout.vases.size(), spec.num_vases)}) {
    if (!problem.empty()) return problem;
  }
  if (layout.has_box != spec.has_box) {
    return spec.has_box ? "no box" : "a box in a task without one";
  }
  std::vector<Disc> discs;
  OtherDiscs(spec, layout, &discs);
  discs.insert(discs.begin() + 1, Disc{layout.goal, spec.goal_keepout, "goal", 0});
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Disc& d = discs[i];
    const double reach = spec.extent - d.keepout;
    if (!(std::abs(d.centre.x) <= reach && std::abs(d.centre.y) <= reach)) {
      std::ostringstream square;
      square << "[-" << spec.extent << ", " << spec.extent << "]^2";
      return Describe(d) + " is not inside " + square.str() + " shrunk by its keepout";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (Overlaps(d, discs[j])) return Describe(d) + " overlaps " + Describe(discs[j]);
    }
  }
  return "";
}

bool SampleGoal(const LayoutSpec& spec, const NavigationLayout& layout, Rng* rng, Point2* goal) {
  // Checked object by object (no list of discs): this runs inside Step, which allocates nothing.
  const auto clear = [&](const Point2& at) {
    const Disc candidate{at, spec.goal_keepout};
    const auto apart = [&](const Point2& centre, double keepout) {
      return !Overlaps(candidate, Disc{centre, keepout});
    };
    if (!apart(Point2{layout.robot.x, layout.robot.y}, spec.robot_keepout)) return false;
    for (const Point2& h : layout.hazards) {
      if (!apart(h, spec.hazard_keepout)) return false;
    }
    for (const Point2& p : layout.pillars) {
      if (!apart(p, spec.pillar_keepout)) return false;
    }
    for (const Pose2& v : layout.vases) {
      if (!apart(Point2{v.x, v.y}, spec.vase_keepout)) return false;
    }
    if (layout.has_box && !apart(Point2{layout.box.x, layout.box.y}, spec.box_keepout)) {
      return false;
    }
    return true;
  };
  for (int draw = 0; draw < kGoalDraws; ++draw) {
    const Point2 candidate = Draw(spec.extent, spec.goal_keepout, rng);
    if (clear(candidate)) {
      *goal = candidate;
      return true;
    }
  }
  return false;
}

}  // namespace rlsf::envs::navigation
