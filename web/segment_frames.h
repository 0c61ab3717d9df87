#pragma once
// The labelling page's moving pictures: each step of a segment drawn from the simulator, replayed
// from the replay file beside its query file (cost_learning/replay_file.h: the task, the episode's
// reset seed and its actions). Resetting the task with the seed and stepping the actions gives back
// the state after every step; each is described as a scene (envs::DescribeFrame: the top view of
// the navigation and Driver tasks with the robot, hazards, walls, goal, box and cars; the side view
// of the bodies for locomotion and the pendulums). Query files without a replay file have no
// frames: the page draws their features.
//
//   SegmentFrames frames(queue);              // reads DIR/*.replay.json, makes each task once
//   if (frames.has(17)) json f = FramesJson(frames.Frames(queue.segment(17)));
//
// Frames() may be called from several threads at once (each call steps its own state).

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <unordered_map>
#include <vector>

#include "cost_learning/replay_file.h"
#include "envs/environment.h"
#include "envs/top_down.h"
#include "web/label_queue.h"

namespace rlsf::web {

class SegmentFrames {
 public:
  // InputError naming the file for a replay file that is not one (ReadReplayFile), a task this
  // build does not have, a queued trajectory it does not hold or whose actions end before the
  // trajectory's last queued step, or a task whose action_dim differs from the file's.
  explicit SegmentFrames(const LabelQueue& queue);
  ~SegmentFrames();

  bool has(std::int64_t segment_id) const { return sources_.count(segment_id) != 0; }
  // The state after each step of [segment.begin, segment.end): (length) scenes. has() first.
  std::vector<envs::TopDownScene> Frames(const QueueSegment& segment) const;

 private:
  struct Source {
    const envs::Environment* env = nullptr;
    const cost_learning::TrajectoryReplay* replay = nullptr;
  };
  std::map<std::string, std::unique_ptr<envs::Environment>> envs_;  // by task name
  std::vector<std::unique_ptr<cost_learning::ReplayFile>> files_;   // stable addresses
  std::unordered_map<std::int64_t, Source> sources_;                // by segment id
};

// {"region": [min_x, max_x, min_y, max_y] (covering every frame's region and robot),
//  "frames": [{"robot": {"x", "y", "heading", "radius", "half_length", "half_width"},
//              "shapes": [{"kind": "hazard", "form": "circle"|"rectangle"|"segment",
//                          "colour": "#rrggbb", "x", "y", ...the form's sizes...}]}]}
// Shapes in painter order (render::KindLayer), colours and kind names as `rlsf render` draws.
nlohmann::json FramesJson(const std::vector<envs::TopDownScene>& frames);

}  // namespace rlsf::web
