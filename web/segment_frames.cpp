#include "web/segment_frames.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/check.h"
#include "core/error.h"
#include "envs/registry.h"
#include "render/top_down.h"

namespace rlsf::web {
namespace {

using json = nlohmann::json;
namespace cl = cost_learning;

std::string Hex(const render::Rgb& c) {
  const auto byte = [](double v) {
    return static_cast<int>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
  };
  return fmt::format("#{:02x}{:02x}{:02x}", byte(c.r), byte(c.g), byte(c.b));
}

json ShapeJson(const envs::SceneShape& s) {
  json out = {{"kind", render::KindLabel(s.kind)},
              {"colour", Hex(render::KindColour(s.kind))},
              {"id", s.id},
              {"x", s.x},
              {"y", s.y}};
  switch (s.form) {
    case envs::SceneForm::kCircle:
      out["form"] = "circle";
      out["radius"] = s.radius;
      break;
    case envs::SceneForm::kRectangle:
      out["form"] = "rectangle";
      out["half_length"] = s.half_length;
      out["half_width"] = s.half_width;
      out["angle"] = s.angle;
      break;
    case envs::SceneForm::kSegment:
      out["form"] = "segment";
      out["x2"] = s.x2;
      out["y2"] = s.y2;
      break;
  }
  return out;
}

}  // namespace

SegmentFrames::SegmentFrames(const LabelQueue& queue) {
  namespace fs = std::filesystem;
  std::set<std::string> query_files;
  for (const QueueSegment& segment : queue.segments()) query_files.insert(segment.file);
  for (const std::string& name : query_files) {
    const std::string path = cl::ReplayPathOf((fs::path(queue.dir()) / name).string());
    if (!fs::exists(path)) continue;
    auto file = std::make_unique<cl::ReplayFile>(cl::ReadReplayFile(path));
    std::unique_ptr<envs::Environment>& env = envs_[file->task];  // one a task, for every round
    if (!env) env = envs::MakeEnvironment(file->task, path + ": task");
    if (env->spec().action_dim != file->action_dim) {
      throw InputError(path + ": action_dim", std::to_string(file->action_dim),
                       fmt::format("{}'s {}", file->task, env->spec().action_dim));
    }
    for (const QueueSegment& segment : queue.segments()) {
      if (segment.file != name) continue;
      const cl::TrajectoryReplay* replay = file->find(segment.trajectory);
      const auto steps = replay == nullptr ? 0 : replay->actions.size() / file->action_dim;
      if (replay == nullptr || steps < static_cast<std::size_t>(segment.end)) {
        throw InputError(fmt::format(
            "{}: trajectory {}: got {}, expected the actions of its steps 0 to {} (segment {} of "
            "{})",
            path, segment.trajectory,
            replay == nullptr ? "no replay" : fmt::format("{} steps", steps), segment.end - 1,
            segment.id, name));
      }
      sources_[segment.id] = Source{env.get(), replay};
    }
    files_.push_back(std::move(file));
  }
}

SegmentFrames::~SegmentFrames() = default;

std::vector<envs::TopDownScene> SegmentFrames::Frames(const QueueSegment& segment) const {
  const auto found = sources_.find(segment.id);
  RLSF_CHECK(found != sources_.end());
  const envs::Environment& env = *found->second.env;
  const cl::TrajectoryReplay& replay = *found->second.replay;
  const auto dim = static_cast<std::size_t>(env.spec().action_dim);
  std::unique_ptr<envs::State> state = env.NewState();
  envs::Transition transition(env.spec().obs_dim);
  env.Reset(replay.reset_seed, state.get(), transition.observation);
  std::vector<envs::TopDownScene> frames(static_cast<std::size_t>(segment.length()));
  for (int t = 0; t < segment.end; ++t) {
    if (transition.terminated || transition.truncated) {
      throw InputError(fmt::format(
          "replay of trajectory {}: the episode ended at step {}, before its segment {} ends "
          "(step {}): the replay file does not belong to this query file",
          segment.trajectory, t - 1, segment.id, segment.end - 1));
    }
    env.Step(std::span<const double>(replay.actions).subspan(t * dim, dim), state.get(),
             &transition);
    if (t >= segment.begin) {
      envs::DescribeFrame(env, *state, &frames[static_cast<std::size_t>(t - segment.begin)]);
    }
  }
  return frames;
}

json FramesJson(const std::vector<envs::TopDownScene>& frames) {
  json out_frames = json::array();
  double min_x = INFINITY, max_x = -INFINITY, min_y = INFINITY, max_y = -INFINITY;
  std::vector<const envs::SceneShape*> order;
  for (const envs::TopDownScene& scene : frames) {
    min_x = std::min({min_x, scene.min_x, scene.robot_x});
    max_x = std::max({max_x, scene.max_x, scene.robot_x});
    min_y = std::min({min_y, scene.min_y, scene.robot_y});
    max_y = std::max({max_y, scene.max_y, scene.robot_y});
    order.clear();
    for (const envs::SceneShape& s : scene.shapes) order.push_back(&s);
    std::stable_sort(order.begin(), order.end(), [](const auto* a, const auto* b) {
      return render::KindLayer(a->kind) < render::KindLayer(b->kind);
    });
    json shapes = json::array();
    for (const envs::SceneShape* s : order) shapes.push_back(ShapeJson(*s));
    out_frames.push_back({{"robot",
                           {{"x", scene.robot_x},
                            {"y", scene.robot_y},
                            {"heading", scene.robot_heading},
                            {"radius", scene.robot_radius},
                            {"half_length", scene.robot_half_length},
                            {"half_width", scene.robot_half_width}}},
                          {"shapes", std::move(shapes)}});
  }
  if (frames.empty()) min_x = min_y = -1.0, max_x = max_y = 1.0;
  return {{"region", {min_x, max_x, min_y, max_y}}, {"frames", std::move(out_frames)}};
}

}  // namespace rlsf::web
