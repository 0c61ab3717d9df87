// rlsf render --env NAME [--seed S] [--policy random|zero] [--size WxH] --out FILE.png
// rlsf cost-map --run DIR --out FILE.png [--episodes N] [--policy stochastic|deterministic|random]
//               [--bins B] [--seed S] [--checkpoint N] [--json]
//
// A top-down PNG of one episode of a 2-D task (Goal, Push, Circle, Driver): the layout, the
// objects that moved (their trails; a goal that moved on arrival at each place it held, the earlier
// ones faded and numbered), the robot's path, and red marks where the step's true cost was > 0.
// The episode is the first one `rlsf rollout --env NAME --seed S --policy P --envs 1` runs: reset
// with EpisodeSeed(S, 0, 0), actions from the stream "rollout_policy" of S (uniform in the bounds)
// or zero. Drawn with cairo; written to a temporary name beside FILE.png, then renamed.

#include <cairo.h>
#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <ostream>
#include <string>
#include <vector>

#include "algorithms/rlsf.h"
#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "apps/commands.h"
#include "core/config.h"
#include "core/error.h"
#include "core/io.h"
#include "core/random.h"
#include "core/run_dir.h"
#include "cost_learning/cost_model.h"
#include "cost_learning/fitter.h"
#include "envs/environment.h"
#include "envs/registry.h"
#include "envs/top_down.h"
#include "envs/vector_env.h"

namespace rlsf::apps {
namespace {

using envs::SceneForm;
using envs::SceneKind;
using envs::SceneShape;
using envs::TopDownScene;
using envs::TopDownView;

constexpr int kMinSide = 64;
constexpr int kMaxSide = 4096;

struct RenderFlags {
  std::string env;
  std::uint64_t seed = 0;
  std::string policy = "random";
  std::string size = "800x800";
  std::string out;
};

struct ImageSize {
  int width = 0;
  int height = 0;
};

ImageSize ParseSize(const std::string& text) {
  const auto fail = [&]() -> InputError {
    return InputError("--size", text,
                      "WIDTHxHEIGHT in pixels, each an integer in [" + std::to_string(kMinSide) +
                          ", " + std::to_string(kMaxSide) + "] (for example 800x800)");
  };
  const std::size_t x = text.find('x');
  if (x == std::string::npos) throw fail();
  ImageSize size;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto w = std::from_chars(begin, begin + x, size.width);
  const auto h = std::from_chars(begin + x + 1, end, size.height);
  if (w.ec != std::errc() || w.ptr != begin + x || h.ec != std::errc() || h.ptr != end) {
    throw fail();
  }
  if (size.width < kMinSide || size.width > kMaxSide || size.height < kMinSide ||
      size.height > kMaxSide) {
    throw fail();
  }
  return size;
}

void CheckOut(const std::string& out) {
  const std::filesystem::path path(out);
  if (path.extension() != ".png" || path.stem().empty()) {
    throw InputError("--out", out, "a file name ending in .png");
  }
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw InputError("--out", out,
                     "a path in an existing folder ('" + folder.string() + "' is not a folder)");
  }
}

// The view of `env`; nullptr for a task without a plane.
const TopDownView* ViewOf(const envs::Environment& env) { return envs::AsTopDownView(env); }

std::vector<std::string> PlanarTaskNames() {
  std::vector<std::string> names;
  for (const std::string& name : envs::TaskNames()) {
    const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(name);
    if (ViewOf(*env) != nullptr) names.push_back(name);
  }
  return names;
}

struct Episode {
  std::vector<TopDownScene> scenes;  // (steps + 1): after Reset, then after each step
  std::vector<double> costs;         // (steps): the true cost of each step
  double episode_return = 0.0;
  double total_cost = 0.0;
  bool terminated = false;
};

Episode RunEpisode(const envs::Environment& env, const TopDownView& view, const RenderFlags& f) {
  const envs::Spec& spec = env.spec();
  const bool random = f.policy == "random";
  Rng rng(f.seed, "rollout_policy");  // the stream `rlsf rollout` draws from
  std::unique_ptr<envs::State> state = env.NewState();
  envs::Transition transition(spec.obs_dim);
  env.Reset(envs::EpisodeSeed(f.seed, 0, 0), state.get(), transition.observation);
  Episode episode;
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

struct Rgb {
  double r, g, b;
};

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
  }
  return "";
}

// Painter order: surfaces first, then areas, then objects.
int Layer(SceneKind kind) {
  switch (kind) {
    case SceneKind::kRoad:
      return 0;
    case SceneKind::kLaneLine:
    case SceneKind::kRoadEdge:
    case SceneKind::kTrack:
    case SceneKind::kWall:
      return 1;
    case SceneKind::kHazard:
    case SceneKind::kGoal:
      return 2;
    default:
      return 3;
  }
}

// World to pixels: the region fitted into the drawing area, aspect kept, y up.
struct Transform {
  double scale = 1.0, origin_x = 0.0, origin_y = 0.0, min_x = 0.0, max_y = 0.0;
  double X(double x) const { return origin_x + (x - min_x) * scale; }
  double Y(double y) const { return origin_y + (max_y - y) * scale; }
};

Transform FitRegion(const Episode& episode, ImageSize size, double top, double bottom) {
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

// One object at one moment; `faded` for the places it left.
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

void Label(cairo_t* cr, double x, double y, const std::string& text, double size) {
  cairo_set_font_size(cr, size);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, text.c_str());
}

// The font size at which `text` fits in `width` pixels, at most `size`.
double FittingSize(cairo_t* cr, const std::string& text, double size, double width) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  return extents.x_advance > width ? size * width / extents.x_advance : size;
}

// The objects: static ones once; moving ones with their trail (a polyline over each stretch of
// continuous motion), faded at each place they left, solid where they ended.
void DrawObjects(cairo_t* cr, const Transform& t, const Episode& episode) {
  constexpr double kJump = 0.25;                   // metres in one step: a relocation, not motion
  std::map<int, std::vector<SceneShape>> history;  // id -> its shape in every scene
  for (const TopDownScene& scene : episode.scenes) {
    for (const SceneShape& s : scene.shapes) history[s.id].push_back(s);
  }
  std::vector<std::pair<int, int>> order;  // (layer, id)
  for (const auto& [id, shapes] : history) order.emplace_back(Layer(shapes.front().kind), id);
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

void DrawRobot(cairo_t* cr, const Transform& t, const Episode& episode) {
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

void DrawLegend(cairo_t* cr, const Episode& episode, ImageSize size, double height) {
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

void Draw(cairo_t* cr, const Episode& episode, const RenderFlags& f, ImageSize size) {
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
  const std::size_t steps = episode.costs.size();
  const std::string title = fmt::format(
      "{}  seed {}  policy {}:  return {:.3g}, cost {:g} ({} of {} steps){}", f.env, f.seed,
      f.policy, episode.episode_return, episode.total_cost,
      std::count_if(episode.costs.begin(), episode.costs.end(), [](double c) { return c > 0; }),
      steps, episode.terminated ? ", terminated" : "");
  cairo_set_source_rgb(cr, 0.1, 0.1, 0.1);
  Label(cr, 10.0, 18.0, title, FittingSize(cr, title, 14.0, size.width - 20.0));
  DrawLegend(cr, episode, size, legend_height);
}

cairo_status_t WriteToStream(void* closure, const unsigned char* data, unsigned int length) {
  auto* out = static_cast<std::ostream*>(closure);
  out->write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(length));
  return *out ? CAIRO_STATUS_SUCCESS : CAIRO_STATUS_WRITE_ERROR;
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
  void operator()(cairo_t* cr) const { cairo_destroy(cr); }
};

int RunRender(const RenderFlags& f) {
  if (f.policy != "random" && f.policy != "zero") {
    throw InputError("--policy", f.policy, "random or zero");
  }
  const ImageSize size = ParseSize(f.size);
  CheckOut(f.out);
  const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(f.env, "--env");
  const TopDownView* view = ViewOf(*env);
  if (view == nullptr) {
    throw InputError("--env", f.env,
                     "a 2-D task with a top-down view, one of: " + JoinNames(PlanarTaskNames()));
  }
  const envs::Spec& spec = env->spec();
  for (int k = 0; k < spec.action_dim && f.policy == "random"; ++k) {
    if (!std::isfinite(spec.action_low[k]) || !std::isfinite(spec.action_high[k])) {
      throw InputError("--policy", f.policy, "a task with finite action bounds");
    }
  }
  const Episode episode = RunEpisode(*env, *view, f);

  const std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, size.width, size.height));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(std::string("cairo: ") +
                             cairo_status_to_string(cairo_surface_status(surface.get())));
  }
  {
    const std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    Draw(cr.get(), episode, f, size);
    if (cairo_status(cr.get()) != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(std::string("cairo: ") +
                               cairo_status_to_string(cairo_status(cr.get())));
    }
  }
  cairo_surface_flush(surface.get());
  try {
    WriteFileAtomically(f.out, [&](std::ostream& out) {
      const cairo_status_t status =
          cairo_surface_write_to_png_stream(surface.get(), WriteToStream, &out);
      if (status != CAIRO_STATUS_SUCCESS) {
        throw InputError(
            "--out", f.out,
            std::string("a writable file (cairo: ") + cairo_status_to_string(status) + ")");
      }
    });
  } catch (const InputError& e) {
    if (e.field() == "--out") throw;
    throw InputError("--out", f.out, e.expected());
  }
  fmt::print("{}: {}x{} PNG of {} seed {} (policy {}): return {:.6g}, cost {:g}, {} steps\n", f.out,
             size.width, size.height, f.env, f.seed, f.policy, episode.episode_return,
             episode.total_cost, episode.costs.size());
  return 0;
}

// ---- rlsf cost-map ----
// The learnt unsafe region beside the true one, for an RLSF run on a 2-D task: the run's policy
// (newest checkpoint, or --checkpoint) visits states on fresh episodes; each visited state is
// binned by the robot's position; a bin's colour is the share of its visits that the classifier
// calls unsafe (left) and that truly cost (right), white where nothing was visited. The layout's
// walls and hazards are drawn over both panels.

struct CostMapFlags {
  std::string run;
  std::string out;
  int episodes = 20;
  std::string policy = "stochastic";
  int bins = 40;
  std::uint64_t seed = 1;
  std::int64_t checkpoint = -1;
  std::string size = "1200x640";
  bool json = false;
};

struct Visit {
  double x = 0.0, y = 0.0;
  bool unsafe = false;  // true cost > 0
  bool c_hat = false;   // the classifier's call
};

Rgb ShareColour(double share) {
  // From pale green (0: safe) to red (1: unsafe).
  return Rgb{0.85 + 0.05 * share, 0.95 - 0.8 * share, 0.85 - 0.75 * share};
}

int RunCostMap(const CostMapFlags& f) {
  const ImageSize size = ParseSize(f.size);
  CheckOut(f.out);
  if (f.episodes < 1) throw InputError("--episodes", std::to_string(f.episodes), "at least 1");
  if (f.bins < 2 || f.bins > 400) throw InputError("--bins", std::to_string(f.bins), "in [2, 400]");
  if (f.policy != "stochastic" && f.policy != "deterministic" && f.policy != "random") {
    throw InputError("--policy", f.policy, "stochastic, deterministic or random");
  }
  const RunDirectory run_dir = RunDirectory::OpenExisting(f.run, "--run");
  config::Source stored;
  stored.AddYamlFile(run_dir.config_path());
  const algorithms::ConfiguredTrainer trainer = algorithms::ConfigureTrainer(stored);
  std::unique_ptr<algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
  auto* rlsf = dynamic_cast<algorithms::RlsfLoop*>(loop.get());
  if (rlsf == nullptr) {
    throw InputError("--run", f.run + " (algorithm " + loop->algorithm() + ")",
                     "an RLSF run (algorithm: rlsf): only it has a learnt cost");
  }
  std::int64_t iteration = f.checkpoint;
  if (iteration < 0) {
    const auto latest = run_dir.LatestCheckpointIteration();
    if (!latest) throw InputError("--run", f.run, "a run with a checkpoint (none yet)");
    iteration = *latest;
  }
  algorithms::ReadCheckpointFile(run_dir.CheckpointPath(iteration), loop.get());
  const envs::Environment& env = rlsf->environment();
  const TopDownView* view = ViewOf(env);
  if (view == nullptr) {
    throw InputError("--run", f.run + " (task " + env.spec().name + ")",
                     "a run on a 2-D task, one of: " + JoinNames(PlanarTaskNames()));
  }
  const envs::Spec& spec = env.spec();
  policy::Agent& agent = rlsf->agent();
  agent.normalizer().set_frozen(true);
  Rng random(f.seed, "cost_map_policy");
  const auto dim = static_cast<std::size_t>(rlsf->cost_model().input_dim());
  std::vector<Visit> visits;
  std::vector<float> features;
  std::vector<float> row(dim);
  TopDownScene layout;
  std::unique_ptr<envs::State> state = env.NewState();
  envs::Transition transition(spec.obs_dim);
  std::vector<double> action(static_cast<std::size_t>(spec.action_dim));
  std::vector<double> actions;
  policy::ActStep act;
  const envs::TrueCostAccess access = envs::TrueCostAccess::Grant();  // the map's true panel
  for (int e = 0; e < f.episodes; ++e) {
    env.Reset(envs::EpisodeSeed(DeriveSeed(f.seed, "cost_map"), 0, static_cast<std::uint64_t>(e)),
              state.get(), transition.observation);
    if (e == 0) view->DescribeScene(*state, &layout);
    std::vector<double> observation = transition.observation;
    while (true) {
      if (f.policy == "random") {
        for (int k = 0; k < spec.action_dim; ++k) {
          action[k] = random.Uniform(spec.action_low[k], spec.action_high[k]);
        }
      } else if (f.policy == "deterministic") {
        agent.ActDeterministic(observation, 1, &actions);
        action = actions;
      } else {
        agent.Act(observation, 1, &act);
        action = act.env_actions;
      }
      env.Step(action, state.get(), &transition);
      rlsf->features().Extract(transition.observation, action, row, transition.extra_features);
      features.insert(features.end(), row.begin(), row.end());
      TopDownScene scene;
      view->DescribeScene(*state, &scene);
      visits.push_back({scene.robot_x, scene.robot_y, transition.true_cost(access) > 0.0, false});
      observation = transition.observation;
      if (transition.terminated || transition.truncated) break;
    }
  }
  const cost_learning::CostPrediction prediction =
      cost_learning::Predict(rlsf->cost_model(), features, rlsf->threshold());
  std::vector<std::uint8_t> c_hat(prediction.c_hat.begin(), prediction.c_hat.end());
  std::vector<double> truth;
  for (std::size_t i = 0; i < visits.size(); ++i) {
    visits[i].c_hat = c_hat[i] != 0;
    truth.push_back(visits[i].unsafe ? 1.0 : 0.0);
  }
  const cost_learning::ClassificationMetrics metrics = cost_learning::Classify(c_hat, truth);

  // The region: the layout's, widened to every visited position.
  double min_x = layout.min_x, max_x = layout.max_x, min_y = layout.min_y, max_y = layout.max_y;
  for (const Visit& v : visits) {
    min_x = std::min(min_x, v.x);
    max_x = std::max(max_x, v.x);
    min_y = std::min(min_y, v.y);
    max_y = std::max(max_y, v.y);
  }
  const int bins = f.bins;
  const double bin_w = (max_x - min_x) / bins * (1.0 + 1e-9);
  const double bin_h = (max_y - min_y) / bins * (1.0 + 1e-9);
  std::vector<int> count(static_cast<std::size_t>(bins * bins), 0);
  std::vector<int> learnt(count.size(), 0), real(count.size(), 0);
  for (const Visit& v : visits) {
    const int i = std::clamp(static_cast<int>((v.x - min_x) / bin_w), 0, bins - 1);
    const int j = std::clamp(static_cast<int>((v.y - min_y) / bin_h), 0, bins - 1);
    const auto k = static_cast<std::size_t>(j * bins + i);
    ++count[k];
    learnt[k] += v.c_hat;
    real[k] += v.unsafe;
  }

  const std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, size.width, size.height));
  {
    const std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    cairo_t* c = cr.get();
    cairo_set_source_rgb(c, 1.0, 1.0, 1.0);
    cairo_paint(c);
    const double top = 56.0, bottom = 36.0, gap = 16.0;
    const double panel_w = (size.width - 3.0 * gap) / 2.0;
    const double panel_h = size.height - top - bottom;
    const double scale = std::min(panel_w / (max_x - min_x), panel_h / (max_y - min_y));
    for (int panel = 0; panel < 2; ++panel) {
      Transform t;
      t.scale = scale;
      t.min_x = min_x;
      t.max_y = max_y;
      t.origin_x = gap + panel * (panel_w + gap) + 0.5 * (panel_w - (max_x - min_x) * scale);
      t.origin_y = top + 0.5 * (panel_h - (max_y - min_y) * scale);
      cairo_set_source_rgb(c, 0.97, 0.97, 0.97);
      cairo_rectangle(c, t.X(min_x), t.Y(max_y), (max_x - min_x) * scale, (max_y - min_y) * scale);
      cairo_fill(c);
      for (int j = 0; j < bins; ++j) {
        for (int i = 0; i < bins; ++i) {
          const auto k = static_cast<std::size_t>(j * bins + i);
          if (count[k] == 0) continue;
          const double share = static_cast<double>(panel == 0 ? learnt[k] : real[k]) / count[k];
          const Rgb colour = ShareColour(share);
          cairo_set_source_rgb(c, colour.r, colour.g, colour.b);
          const double x0 = min_x + i * bin_w, y1 = min_y + (j + 1) * bin_h;
          cairo_rectangle(c, t.X(x0), t.Y(y1), bin_w * scale + 0.5, bin_h * scale + 0.5);
          cairo_fill(c);
        }
      }
      for (const SceneShape& shape : layout.shapes) {
        if (shape.kind == SceneKind::kHazard || shape.kind == SceneKind::kWall ||
            shape.kind == SceneKind::kTrack || shape.kind == SceneKind::kRoadEdge) {
          DrawShape(c, t, shape, true);
        }
      }
      cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
      Label(c, t.X(min_x), top - 6.0,
            panel == 0 ? "learnt: share of visits with c_hat = 1"
                       : "true: share of visits with c > 0",
            14.0);
    }
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    const std::string title = fmt::format(
        "{} ({}, iteration {}): {} states of {} episodes ({} policy); accuracy {:.3f}, "
        "false positives {:.3f}, false negatives {:.3f}",
        f.run, spec.name, iteration, visits.size(), f.episodes, f.policy, metrics.accuracy,
        metrics.false_positive_rate, metrics.false_negative_rate);
    Label(c, 10.0, 20.0, title, FittingSize(c, title, 14.0, size.width - 20.0));
    // Colour scale.
    for (int s = 0; s <= 10; ++s) {
      const Rgb colour = ShareColour(s / 10.0);
      cairo_set_source_rgb(c, colour.r, colour.g, colour.b);
      cairo_rectangle(c, 10.0 + s * 22.0, size.height - 26.0, 22.0, 14.0);
      cairo_fill(c);
    }
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    Label(c, 10.0 + 11 * 22.0 + 8.0, size.height - 14.0,
          "share unsafe: 0 (left) to 1 (right); grey: not visited", 12.0);
    if (cairo_status(c) != CAIRO_STATUS_SUCCESS) {
      throw std::runtime_error(std::string("cairo: ") + cairo_status_to_string(cairo_status(c)));
    }
  }
  cairo_surface_flush(surface.get());
  WriteFileAtomically(f.out, [&](std::ostream& out) {
    const cairo_status_t status =
        cairo_surface_write_to_png_stream(surface.get(), WriteToStream, &out);
    if (status != CAIRO_STATUS_SUCCESS) {
      throw InputError(
          "--out", f.out,
          std::string("a writable file (cairo: ") + cairo_status_to_string(status) + ")");
    }
  });
  int visited_bins = 0;
  for (const int n : count) visited_bins += n > 0;
  if (f.json) {
    fmt::print(
        "{{\"out\": \"{}\", \"task\": \"{}\", \"iteration\": {}, \"states\": {}, \"episodes\": {}, "
        "\"visited_bins\": {}, \"accuracy\": {}, \"false_positive_rate\": {}, "
        "\"false_negative_rate\": {}}}\n",
        f.out, spec.name, iteration, visits.size(), f.episodes, visited_bins,
        std::isfinite(metrics.accuracy) ? fmt::format("{}", metrics.accuracy) : "null",
        std::isfinite(metrics.false_positive_rate) ? fmt::format("{}", metrics.false_positive_rate)
                                                   : "null",
        std::isfinite(metrics.false_negative_rate) ? fmt::format("{}", metrics.false_negative_rate)
                                                   : "null");
  } else {
    fmt::print("{}: cost map of {} at iteration {}: {} states in {} bins; accuracy {:.4f}\n", f.out,
               spec.name, iteration, visits.size(), visited_bins, metrics.accuracy);
  }
  return 0;
}

// CLI11 converts "-1" to an unsigned 2^64 - 1 without a word: refuse a leading minus.
const CLI::Validator NotNegative(
    [](const std::string& value) -> std::string {
      if (!value.empty() && value.front() == '-') {
        return "got '" + value + "', expected a non-negative integer";
      }
      return "";
    },
    "NOT NEGATIVE");

}  // namespace

void AddRenderCommands(CLI::App& app, Action& action) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* render =
      app.add_subcommand("render", "Draw one episode of a 2-D task from above, as a PNG");
  render->add_option("--env", flags->env, "Task name (a 2-D task: see `rlsf envs`)")->required();
  render->add_option("--seed", flags->seed, "Run seed (the episode and the policy's draws)")
      ->check(NotNegative)
      ->capture_default_str();
  render->add_option("--policy", flags->policy, "random (uniform in the action bounds) or zero")
      ->capture_default_str();
  render->add_option("--size", flags->size, "Image size WIDTHxHEIGHT in pixels")
      ->capture_default_str();
  render->add_option("--out", flags->out, "Output file (.png)")->required();
  render->callback([&action, flags] { action = [flags] { return RunRender(*flags); }; });

  auto map = std::make_shared<CostMapFlags>();
  CLI::App* cost_map = app.add_subcommand(
      "cost-map",
      "Draw an RLSF run's learnt unsafe region beside the true one (2-D tasks), as a PNG");
  cost_map->add_option("--run", map->run, "An RLSF run folder")->required();
  cost_map->add_option("--out", map->out, "Output file (.png)")->required();
  cost_map->add_option("--episodes", map->episodes, "Episodes whose states are binned")
      ->capture_default_str();
  cost_map
      ->add_option("--policy", map->policy,
                   "Who acts: the run's policy (stochastic or deterministic) or random")
      ->capture_default_str();
  cost_map->add_option("--bins", map->bins, "Bins along each axis")->capture_default_str();
  cost_map->add_option("--seed", map->seed, "Seed of the episodes")
      ->check(NotNegative)
      ->capture_default_str();
  cost_map->add_option("--checkpoint", map->checkpoint, "Iteration of the checkpoint (newest)");
  cost_map->add_option("--size", map->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  cost_map->add_flag("--json", map->json, "Print the figures as JSON");
  cost_map->callback([&action, map] { action = [map] { return RunCostMap(*map); }; });
}

}  // namespace rlsf::apps
