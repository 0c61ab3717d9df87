#pragma once
// What is needed to draw a query file's segments: for each trajectory the segments come from, the
// task, the reset seed of its episode and the actions taken in it. Environments are deterministic
// in (reset seed, actions) (algorithms/env_slots.h relies on the same), so resetting the task with
// the seed and stepping the actions gives back the simulator's state at every step: the labelling
// page (web/segment_frames.h) draws each step from it (the robot, the hazards, the box; the
// bodies; the road).
//
//   ReplayFile replay{"point_goal", 2, {{7, seed, actions}}};
//   WriteReplayFile(replay, ReplayPathOf("feedback/iteration_3_queries.csv"));
//
// THE FILE: QUERIES.replay.json beside QUERIES.csv, with QUERIES.replay.json.sum (core/io.h):
//   {"format": "rlsf-replay", "task": "point_goal", "action_dim": 2,
//    "trajectories": [{"trajectory": 7, "reset_seed": 1234, "actions": [a0, a1, a0, a1, ...]}]}
// actions: (steps x action_dim), row-major, the actions of steps 0, 1, ... of the episode, at least
// as far as its last queried step (doubles written so that they read back bit for bit). A
// trajectory id appears once. The file is optional: a query file without one is drawn from its
// features.

#include <cstdint>
#include <string>
#include <vector>

#include "core/io.h"

namespace rlsf::cost_learning {

inline const FileFormat kReplayFileFormat{"replay-json", 1};

struct TrajectoryReplay {
  std::int64_t trajectory = 0;  // the query file's trajectory id
  std::uint64_t reset_seed = 0;
  std::vector<double> actions;  // (steps x action_dim)
};

struct ReplayFile {
  std::string task;  // a task name of envs/registry.h
  int action_dim = 0;
  std::vector<TrajectoryReplay> trajectories;

  // The trajectory with this id; nullptr when there is none.
  const TrajectoryReplay* find(std::int64_t trajectory) const;
};

// "DIR/NAME.csv" -> "DIR/NAME.replay.json".
std::string ReplayPathOf(const std::string& query_path);

// Writes atomically with its checksum file; InputError for actions that are not whole steps.
void WriteReplayFile(const ReplayFile& replay, const std::string& path);

// Checked against its checksum file first; InputError naming the file and the field for anything
// else than the format above (a trajectory id twice, actions that are not whole steps or not
// finite, a negative or missing field).
ReplayFile ReadReplayFile(const std::string& path);

}  // namespace rlsf::cost_learning
