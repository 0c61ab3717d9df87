#include "envs/box2d/layout.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "core/check.h"

namespace rlsf::envs::box2d {
namespace {

constexpr int kDrawsPerObject = 100;
constexpr int kLayoutAttempts = 10000;
constexpr int kGoalDraws = 10000;

// A keepout disc and who owns it, for the checks' messages.
struct Disc {
  Point2 centre;
  double keepout = 0.0;
  const char* kind = "";
  int index = 0;
};

// The keepout discs of a layout, robot first, in placement order (goal, box, hazards, vases,
// pillars).
struct Keepouts {
  double robot, goal, hazard, vase, pillar, box;
};

Keepouts EffectiveKeepouts(const LayoutSpec& spec) {
  Keepouts k;
  k.robot = spec.robot_keepout;
  k.goal = EffectiveKeepout(spec.goal_keepout, spec.goal_radius);
  k.hazard = EffectiveKeepout(spec.hazard_keepout, spec.hazard_radius);
  k.vase = EffectiveKeepout(spec.vase_keepout, std::sqrt(2.0) * spec.vase_half_size);
  k.pillar = EffectiveKeepout(spec.pillar_keepout, spec.pillar_radius);
  k.box = EffectiveKeepout(spec.box_keepout, std::sqrt(2.0) * spec.box_half_size);
  return k;
}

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

// One centre uniform in the square shrunk by `keepout`.
Point2 Draw(double extent, double keepout, Rng* rng) {
  const double reach = extent - keepout;
  return Point2{rng->Uniform(-reach, reach), rng->Uniform(-reach, reach)};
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

double Angle(Rng* rng) { return rng->Uniform(0.0, 2.0 * std::numbers::pi); }

bool TryLayout(const LayoutSpec& spec, const Keepouts& k, Rng* rng, NavigationLayout* layout,
               std::vector<Disc>* placed) {
  placed->clear();
  const double e = spec.extent;
  Point2 at;
  if (!Place(e, k.robot, "robot", 0, rng, placed, &at)) return false;
  layout->robot = Pose2{at.x, at.y, Angle(rng)};
  if (!Place(e, k.goal, "goal", 0, rng, placed, &layout->goal)) return false;
  layout->has_box = spec.has_box;
  if (spec.has_box) {
    if (!Place(e, k.box, "box", 0, rng, placed, &at)) return false;
    layout->box = Pose2{at.x, at.y, Angle(rng)};
  }
  layout->hazards.assign(static_cast<std::size_t>(spec.num_hazards), Point2{});
  for (int i = 0; i < spec.num_hazards; ++i) {
    if (!Place(e, k.hazard, "hazard", i, rng, placed,
               &layout->hazards[static_cast<std::size_t>(i)])) {
      return false;
    }
  }
  layout->vases.assign(static_cast<std::size_t>(spec.num_vases), Pose2{});
  for (int i = 0; i < spec.num_vases; ++i) {
    if (!Place(e, k.vase, "vase", i, rng, placed, &at)) return false;
    layout->vases[static_cast<std::size_t>(i)] = Pose2{at.x, at.y, Angle(rng)};
  }
  layout->pillars.assign(static_cast<std::size_t>(spec.num_pillars), Point2{});
  for (int i = 0; i < spec.num_pillars; ++i) {
    if (!Place(e, k.pillar, "pillar", i, rng, placed,
               &layout->pillars[static_cast<std::size_t>(i)])) {
      return false;
    }
  }
  return true;
}

// Every disc of `layout` except the goal's.
void OtherDiscs(const Keepouts& k, const NavigationLayout& layout, std::vector<Disc>* discs) {
  discs->clear();
  discs->push_back(Disc{Point2{layout.robot.x, layout.robot.y}, k.robot, "robot", 0});
  if (layout.has_box) discs->push_back(Disc{Point2{layout.box.x, layout.box.y}, k.box, "box", 0});
  for (std::size_t i = 0; i < layout.hazards.size(); ++i) {
    discs->push_back(Disc{layout.hazards[i], k.hazard, "hazard", static_cast<int>(i)});
  }
  for (std::size_t i = 0; i < layout.vases.size(); ++i) {
    discs->push_back(
        Disc{Point2{layout.vases[i].x, layout.vases[i].y}, k.vase, "vase", static_cast<int>(i)});
  }
  for (std::size_t i = 0; i < layout.pillars.size(); ++i) {
    discs->push_back(Disc{layout.pillars[i], k.pillar, "pillar", static_cast<int>(i)});
  }
}

std::string Describe(const Disc& d) {
  std::ostringstream out;
  out << d.kind << " " << d.index << " at (" << d.centre.x << ", " << d.centre.y << "), keepout "
      << d.keepout;
  return out.str();
}

}  // namespace

double EffectiveKeepout(double keepout, double footprint_radius) {
  return std::max(keepout, footprint_radius);
}

NavigationLayout SampleLayout(const LayoutSpec& spec, Rng* rng) {
  const Keepouts k = EffectiveKeepouts(spec);
  NavigationLayout layout;
  std::vector<Disc> placed;
  for (int attempt = 0; attempt < kLayoutAttempts; ++attempt) {
    if (TryLayout(spec, k, rng, &layout, &placed)) return layout;
  }
  RLSF_CHECK(false) << "no level-1 layout found in " << kLayoutAttempts << " attempts";
  return layout;
}

std::string LayoutProblem(const LayoutSpec& spec, const NavigationLayout& layout) {
  const Keepouts k = EffectiveKeepouts(spec);
  const auto count = [](const char* what, std::size_t got, int expected) -> std::string {
    if (static_cast<int>(got) == expected) return "";
    return std::string(what) + ": " + std::to_string(got) + ", expected " +
           std::to_string(expected);
  };
  for (const std::string& problem : {count("hazards", layout.hazards.size(), spec.num_hazards),
                                     count("vases", layout.vases.size(), spec.num_vases),
                                     count("pillars", layout.pillars.size(), spec.num_pillars)}) {
    if (!problem.empty()) return problem;
  }
  if (layout.has_box != spec.has_box)
    return spec.has_box ? "no box" : "a box in a task without one";
  std::vector<Disc> discs;
  OtherDiscs(k, layout, &discs);
  discs.insert(discs.begin() + 1, Disc{layout.goal, k.goal, "goal", 0});
  for (std::size_t i = 0; i < discs.size(); ++i) {
    const Disc& d = discs[i];
    const double reach = spec.extent - d.keepout;
    if (!(std::abs(d.centre.x) <= reach && std::abs(d.centre.y) <= reach)) {
      return Describe(d) + " is not inside [-" + std::to_string(spec.extent) + ", " +
             std::to_string(spec.extent) + "]^2 with its keepout";
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (Overlaps(d, discs[j])) return Describe(d) + " overlaps " + Describe(discs[j]);
    }
  }
  return "";
}

bool SampleGoal(const LayoutSpec& spec, const NavigationLayout& layout, Rng* rng, Point2* goal) {
  const Keepouts k = EffectiveKeepouts(spec);
  // Checked object by object (no list of discs): this runs inside Step, which allocates nothing.
  const auto clear = [&](const Point2& at) {
    const auto apart = [&](const Point2& centre, double keepout) {
      return !Overlaps(Disc{at, k.goal}, Disc{centre, keepout});
    };
    if (!apart(Point2{layout.robot.x, layout.robot.y}, k.robot)) return false;
    if (layout.has_box && !apart(Point2{layout.box.x, layout.box.y}, k.box)) return false;
    for (const Point2& h : layout.hazards) {
      if (!apart(h, k.hazard)) return false;
    }
    for (const Pose2& v : layout.vases) {
      if (!apart(Point2{v.x, v.y}, k.vase)) return false;
    }
    for (const Point2& p : layout.pillars) {
      if (!apart(p, k.pillar)) return false;
    }
    return true;
  };
  for (int draw = 0; draw < kGoalDraws; ++draw) {
    const Point2 candidate = Draw(spec.extent, k.goal, rng);
    if (clear(candidate)) {
      *goal = candidate;
      return true;
    }
  }
  return false;
}

}  // namespace rlsf::envs::box2d
