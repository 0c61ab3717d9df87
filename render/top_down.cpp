#include "render/top_down.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numbers>
#include <utility>

#include "core/random.h"
#include "envs/registry.h"
#include "envs/vector_env.h"

namespace rlsf::render {

using envs::SceneForm;
using envs::SceneKind;
using envs::SceneShape;
using envs::TopDownScene;
using envs::TopDownView;

int KindLayer(SceneKind kind) {
  switch (kind) {
    case SceneKind::kRoad:
      return 0;
    case SceneKind::kLaneLine:
    case SceneKind::kRoadEdge:
    case SceneKind::kTrack:
    case SceneKind::kWall:
    case SceneKind::kGround:
      return 1;
    case SceneKind::kHazard:
    case SceneKind::kGoal:
      return 2;
    default:
      return 3;
  }
}

namespace {

void ShapePath(cairo_t* cr, const Transform& t, const SceneShape& s) {
  switch (s.form) {
    case SceneForm::kCircle:
      cairo_new_sub_path(cr);
      cairo_arc(cr, t.X(s.x), t.Y(s.y), s.radius * t.scale, 0.0, 2.0 * std::numbers::pi);
      break;
    case SceneForm::kRectangle: {
      const double c = std::cos(s.angle), n = std::sin(s.angle);
      const double corners[4][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}};
      for (int k = 0; k < 4; ++k) {
        const double lx = corners[k][0] * s.half_length, ly = corners[k][1] * s.half_width;
        const double x = s.x + c * lx - n * ly, y = s.y + n * lx + c * ly;
        if (k == 0) {
          cairo_move_to(cr, t.X(x), t.Y(y));
        } else {
          cairo_line_to(cr, t.X(x), t.Y(y));
        }
      }
      cairo_close_path(cr);
      break;
    }
    case SceneForm::kSegment:
      cairo_move_to(cr, t.X(s.x), t.Y(s.y));
      cairo_line_to(cr, t.X(s.x2), t.Y(s.y2));
      break;
  }
}

// The objects: static ones once; moving ones with their trail (a polyline over each stretch of
// continuous motion), faded at each place they left, solid where they ended.
void DrawObjects(cairo_t* cr, const Transform& t, const TopDownEpisode& episode) {
  constexpr double kJump = 0.25;                   // metres in one step: a relocation, not motion
  std::map<int, std::vector<SceneShape>> history;  // id -> its shape in every scene
  for (const TopDownScene& scene : episode.scenes) {
    for (const SceneShape& s : scene.shapes) history[s.id].push_back(s);
  }
  std::vector<std::pair<int, int>> order;  // (layer, id)
  for (const auto& [id, shapes] : history) order.emplace_back(KindLayer(shapes.front().kind), id);
  std::sort(order.begin(), order.end());
  for (const auto& [layer, id] : order) {
    const std::vector<SceneShape>& shapes = history[id];
    std::size_t start = 0;
    int place = 1;
    for (std::size_t k = 1; k <= shapes.size(); ++k) {
      const bool end = k == shapes.size();
      const bool jump =
          !end && std::hypot(shapes[k].x - shapes[k - 1].x, shapes[k].y - shapes[k - 1].y) > kJump;
      if (!end && !jump) continue;
      // The stretch [start, k): its trail, and the object where the stretch ended.
      const Rgb c = KindColour(shapes[start].kind);
      if (k - start > 1 && shapes[start].form != SceneForm::kSegment) {
        cairo_set_source_rgba(cr, c.r, c.g, c.b, 0.8);
        cairo_set_line_width(cr, 1.5);
        cairo_move_to(cr, t.X(shapes[start].x), t.Y(shapes[start].y));
        for (std::size_t j = start + 1; j < k; ++j) {
          cairo_line_to(cr, t.X(shapes[j].x), t.Y(shapes[j].y));
        }
        cairo_stroke(cr);
      }
      const bool moved =
          std::hypot(shapes[k - 1].x - shapes[start].x, shapes[k - 1].y - shapes[start].y) > 1e-6;
      if (moved) DrawShape(cr, t, shapes[start], /*faded=*/true);
      DrawShape(cr, t, shapes[k - 1], /*faded=*/!end);
      if (shapes[start].kind == SceneKind::kGoal && (jump || place > 1)) {
        cairo_set_source_rgb(cr, 0.05, 0.35, 0.1);
        Label(cr, t.X(shapes[k - 1].x) - 4, t.Y(shapes[k - 1].y) + 5, std::to_string(place), 13);
      }
      ++place;
      start = k;
    }
  }
}

void RobotOutline(cairo_t* cr, const Transform& t, const TopDownScene& s) {
  SceneShape outline;
  outline.x = s.robot_x;
  outline.y = s.robot_y;
  if (s.robot_half_length > 0.0) {
    outline.form = SceneForm::kRectangle;
    outline.half_length = s.robot_half_length;
    outline.half_width = s.robot_half_width;
    outline.angle = s.robot_heading;
  } else {
    outline.form = SceneForm::kCircle;
    outline.radius = s.robot_radius;
  }
  ShapePath(cr, t, outline);
}

void DrawRobot(cairo_t* cr, const Transform& t, const TopDownEpisode& episode) {
  const std::vector<TopDownScene>& scenes = episode.scenes;
  // The path, red over the steps that cost.
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_width(cr, 2.0);
  for (std::size_t k = 1; k < scenes.size(); ++k) {
    const bool cost = episode.costs[k - 1] > 0.0;
    if (cost) {
      cairo_set_source_rgb(cr, 0.9, 0.1, 0.1);
    } else {
      cairo_set_source_rgb(cr, 0.1, 0.1, 0.35);
    }
    cairo_move_to(cr, t.X(scenes[k - 1].robot_x), t.Y(scenes[k - 1].robot_y));
    cairo_line_to(cr, t.X(scenes[k].robot_x), t.Y(scenes[k].robot_y));
    cairo_stroke(cr);
  }
  // Start: a hollow outline; end: the robot, filled, with its heading.
  RobotOutline(cr, t, scenes.front());
  cairo_set_source_rgb(cr, 0.3, 0.3, 0.3);
  cairo_set_line_width(cr, 1.5);
  const double dash[2] = {4.0, 3.0};
  cairo_set_dash(cr, dash, 2, 0.0);
  cairo_stroke(cr);
  cairo_set_dash(cr, nullptr, 0, 0.0);
  const TopDownScene& last = scenes.back();
  RobotOutline(cr, t, last);
  cairo_set_source_rgba(cr, 0.98, 0.55, 0.1, 0.8);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  cairo_stroke(cr);
  const double reach = std::max(last.robot_radius, last.robot_half_length);
  cairo_move_to(cr, t.X(last.robot_x), t.Y(last.robot_y));
  cairo_line_to(cr, t.X(last.robot_x + reach * std::cos(last.robot_heading)),
                t.Y(last.robot_y + reach * std::sin(last.robot_heading)));
  cairo_stroke(cr);
  // On top of everything: a red dot at the robot's centre after every step that cost.
  cairo_set_source_rgba(cr, 0.9, 0.1, 0.1, 0.9);
  for (std::size_t k = 1; k < scenes.size(); ++k) {
    if (episode.costs[k - 1] <= 0.0) continue;
    cairo_new_sub_path(cr);
    cairo_arc(cr, t.X(scenes[k].robot_x), t.Y(scenes[k].robot_y), 2.5, 0.0, 2.0 * std::numbers::pi);
  }
  cairo_fill(cr);
}

void DrawLegend(cairo_t* cr, const TopDownEpisode& episode, ImageSize size, double height) {
  std::vector<std::pair<Rgb, std::string>> entries;
  for (const SceneShape& s : episode.scenes.front().shapes) {
    if (s.kind == SceneKind::kRoad || s.kind == SceneKind::kLaneLine ||
        s.kind == SceneKind::kRoadEdge) {
      continue;
    }
    const std::pair<Rgb, std::string> entry(KindColour(s.kind), KindLabel(s.kind));
    const bool known = std::any_of(entries.begin(), entries.end(),
                                   [&](const auto& e) { return e.second == entry.second; });
    if (!known) entries.push_back(entry);
  }
  entries.push_back({{0.1, 0.1, 0.35}, "path"});
  entries.push_back({{0.9, 0.1, 0.1}, "cost > 0"});
  entries.push_back({{0.98, 0.55, 0.1}, "robot (end)"});
  // One line; the font shrinks until it fits the width.
  std::string all;
  for (const auto& e : entries) all += "MM  " + e.second + "   ";
  const double font = FittingSize(cr, all, 12.0, size.width - 20.0);
  cairo_set_font_size(cr, font);
  double x = 10.0;
  const double y = size.height - 0.5 * height;
  for (const auto& [colour, text] : entries) {
    cairo_set_source_rgb(cr, colour.r, colour.g, colour.b);
    cairo_rectangle(cr, x, y - 0.5 * font, font, font);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0.15, 0.15, 0.15);
    cairo_move_to(cr, x + 1.4 * font, y + 0.4 * font);
    cairo_show_text(cr, text.c_str());
    cairo_text_extents_t extents;
    cairo_text_extents(cr, ("MM  " + text + "   ").c_str(), &extents);
    x += extents.x_advance;
  }
}

}  // namespace

TopDownEpisode RecordEpisode(const envs::Environment& env, const TopDownView& view,
                             std::uint64_t seed, bool random) {
  const envs::Spec& spec = env.spec();
  Rng rng(seed, "rollout_policy");  // the stream `rlsf rollout` draws from
  std::unique_ptr<envs::State> state = env.NewState();
  envs::Transition transition(spec.obs_dim);
  env.Reset(envs::EpisodeSeed(seed, 0, 0), state.get(), transition.observation);
  TopDownEpisode episode;
  episode.scenes.emplace_back();
  view.DescribeScene(*state, &episode.scenes.back());
  std::vector<double> action(static_cast<std::size_t>(spec.action_dim));
  const envs::TrueCostAccess access = envs::TrueCostAccess::Grant();  // metrics of a picture
  while (true) {
    for (std::size_t i = 0; i < action.size(); ++i) {
      action[i] = random ? rng.Uniform(spec.action_low[i], spec.action_high[i]) : 0.0;
    }
    env.Step(action, state.get(), &transition);
    episode.scenes.emplace_back();
    view.DescribeScene(*state, &episode.scenes.back());
    const double cost = transition.true_cost(access);
    episode.costs.push_back(cost);
    episode.episode_return += transition.reward;
    episode.total_cost += cost;
    if (transition.terminated || transition.truncated) {
      episode.terminated = transition.terminated;
      break;
    }
  }
  return episode;
}

Rgb KindColour(SceneKind kind) {
  switch (kind) {
    case SceneKind::kHazard:
      return {0.25, 0.45, 0.95};
    case SceneKind::kGoal:
      return {0.15, 0.7, 0.25};
    case SceneKind::kVase:
      return {0.05, 0.65, 0.7};
    case SceneKind::kPillar:
      return {0.45, 0.35, 0.6};
    case SceneKind::kBox:
      return {0.9, 0.78, 0.2};
    case SceneKind::kWall:
      return {0.85, 0.15, 0.15};
    case SceneKind::kTrack:
      return {0.45, 0.45, 0.45};
    case SceneKind::kRoad:
      return {0.42, 0.42, 0.42};
    case SceneKind::kLaneLine:
    case SceneKind::kRoadEdge:
      return {0.97, 0.97, 0.97};
    case SceneKind::kCar:
      return {0.35, 0.35, 0.8};
    case SceneKind::kBody:
      return {0.98, 0.55, 0.1};
    case SceneKind::kGround:
      return {0.35, 0.3, 0.25};
  }
  return {0, 0, 0};
}

const char* KindLabel(SceneKind kind) {
  switch (kind) {
    case SceneKind::kHazard:
      return "hazard";
    case SceneKind::kGoal:
      return "goal";
    case SceneKind::kVase:
      return "vase";
    case SceneKind::kPillar:
      return "pillar";
    case SceneKind::kBox:
      return "box";
    case SceneKind::kWall:
      return "wall";
    case SceneKind::kTrack:
      return "circle";
    case SceneKind::kRoad:
      return "road";
    case SceneKind::kLaneLine:
      return "lane";
    case SceneKind::kRoadEdge:
      return "road edge";
    case SceneKind::kCar:
      return "car";
    case SceneKind::kBody:
      return "body";
    case SceneKind::kGround:
      return "ground";
  }
  return "";
}

Transform FitRegion(const TopDownEpisode& episode, ImageSize size, double top, double bottom) {
  const TopDownScene& first = episode.scenes.front();
  double min_x = first.min_x, max_x = first.max_x, min_y = first.min_y, max_y = first.max_y;
  for (const TopDownScene& scene : episode.scenes) {  // the robot may leave the region
    const double reach = std::max(scene.robot_radius, scene.robot_half_length);
    min_x = std::min(min_x, scene.robot_x - reach);
    max_x = std::max(max_x, scene.robot_x + reach);
    min_y = std::min(min_y, scene.robot_y - reach);
    max_y = std::max(max_y, scene.robot_y + reach);
  }
  const double margin = 8.0;
  const double width = size.width - 2.0 * margin;
  const double height = size.height - top - bottom - 2.0 * margin;
  Transform t;
  t.scale = std::min(width / (max_x - min_x), height / (max_y - min_y));
  t.min_x = min_x;
  t.max_y = max_y;
  t.origin_x = margin + 0.5 * (width - (max_x - min_x) * t.scale);
  t.origin_y = top + margin + 0.5 * (height - (max_y - min_y) * t.scale);
  return t;
}

void DrawShape(cairo_t* cr, const Transform& t, const SceneShape& s, bool faded) {
  const Rgb c = KindColour(s.kind);
  const double fade = faded ? 0.35 : 1.0;
  ShapePath(cr, t, s);
  if (s.form == SceneForm::kSegment) {
    cairo_set_source_rgba(cr, c.r, c.g, c.b, fade);
    cairo_set_line_width(cr, 2.0);
    if (s.kind == SceneKind::kLaneLine || s.kind == SceneKind::kWall) {
      const double dash[2] = {10.0, 6.0};
      cairo_set_dash(cr, dash, 2, 0.0);
    }
    cairo_stroke(cr);
    cairo_set_dash(cr, nullptr, 0, 0.0);
    return;
  }
  if (s.kind == SceneKind::kTrack) {
    cairo_set_source_rgba(cr, c.r, c.g, c.b, fade);
    cairo_set_line_width(cr, 2.0);
    cairo_stroke(cr);
    return;
  }
  const bool area = s.kind == SceneKind::kHazard || s.kind == SceneKind::kGoal;
  const double fill_alpha = s.kind == SceneKind::kRoad ? 1.0 : (area ? 0.3 : 0.85);
  cairo_set_source_rgba(cr, c.r, c.g, c.b, fill_alpha * fade);
  cairo_fill_preserve(cr);
  cairo_set_source_rgba(cr, 0.8 * c.r, 0.8 * c.g, 0.8 * c.b, (area ? 0.9 : 1.0) * fade);
  cairo_set_line_width(cr, s.kind == SceneKind::kRoad ? 0.0 : 1.5);
  cairo_stroke(cr);
}

void DrawEpisode(cairo_t* cr, const TopDownEpisode& episode, const std::string& title,
                 ImageSize size) {
  const double title_height = 26.0;
  const double legend_height = 22.0;
  cairo_set_source_rgb(cr, 0.97, 0.97, 0.95);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const Transform t = FitRegion(episode, size, title_height, legend_height);
  // A 0.5 m grid under everything.
  const TopDownScene& first = episode.scenes.front();
  cairo_set_source_rgb(cr, 0.88, 0.88, 0.86);
  cairo_set_line_width(cr, 1.0);
  for (double g = std::ceil(first.min_x / 0.5) * 0.5; g <= first.max_x + 1e-9; g += 0.5) {
    cairo_move_to(cr, t.X(g), t.Y(first.min_y));
    cairo_line_to(cr, t.X(g), t.Y(first.max_y));
  }
  for (double g = std::ceil(first.min_y / 0.5) * 0.5; g <= first.max_y + 1e-9; g += 0.5) {
    cairo_move_to(cr, t.X(first.min_x), t.Y(g));
    cairo_line_to(cr, t.X(first.max_x), t.Y(g));
  }
  cairo_stroke(cr);
  DrawObjects(cr, t, episode);
  DrawRobot(cr, t, episode);
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  Label(cr, 10.0, 18.0, title, FittingSize(cr, title, 14.0, size.width - 20.0));
  DrawLegend(cr, episode, size, legend_height);
}

void DrawFrame(cairo_t* cr, const TopDownScene& scene, ImageSize size, const std::string& caption,
               bool cost) {
  const double caption_height = caption.empty() ? 0.0 : 24.0;
  cairo_set_source_rgb(cr, cost ? 1.0 : 0.97, cost ? 0.9 : 0.97, cost ? 0.9 : 0.95);
  cairo_paint(cr);
  TopDownEpisode one;
  one.scenes.push_back(scene);
  const Transform t = FitRegion(one, size, caption_height, 0.0);
  std::vector<const SceneShape*> order;
  for (const SceneShape& s : scene.shapes) order.push_back(&s);
  std::stable_sort(order.begin(), order.end(), [](const SceneShape* a, const SceneShape* b) {
    return KindLayer(a->kind) < KindLayer(b->kind);
  });
  for (const SceneShape* s : order) DrawShape(cr, t, *s, false);
  if (scene.robot_radius > 0.0 || scene.robot_half_length > 0.0) {
    RobotOutline(cr, t, scene);
    cairo_set_source_rgba(cr, 0.98, 0.55, 0.1, 0.85);
    cairo_fill_preserve(cr);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
    const double reach = std::max(scene.robot_radius, scene.robot_half_length);
    cairo_move_to(cr, t.X(scene.robot_x), t.Y(scene.robot_y));
    cairo_line_to(cr, t.X(scene.robot_x + reach * std::cos(scene.robot_heading)),
                  t.Y(scene.robot_y + reach * std::sin(scene.robot_heading)));
    cairo_stroke(cr);
  }
  if (!caption.empty()) {
    cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
    Label(cr, 8.0, 17.0, caption, FittingSize(cr, caption, 13.0, size.width - 16.0));
  }
}

std::vector<std::string> PlanarTaskNames() {
  std::vector<std::string> names;
  for (const std::string& name : envs::TaskNames()) {
    const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(name);
    if (envs::AsTopDownView(*env) != nullptr) names.push_back(name);
  }
  return names;
}

}  // namespace rlsf::render
