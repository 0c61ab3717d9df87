#include "cost_learning/replay_file.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <unordered_set>

#include "core/error.h"

namespace rlsf::cost_learning {
namespace {

using json = nlohmann::json;

void CheckWholeSteps(const std::string& where, std::size_t values, int action_dim) {
  if (action_dim <= 0 || values % static_cast<std::size_t>(action_dim) != 0) {
    throw InputError(fmt::format("{}: actions: got {} values, expected whole steps of {} actions",
                                 where, values, action_dim));
  }
}

// The member `key` of `object`, of the JSON type `check` accepts; InputError naming it else.
template <typename Check>
const json& Member(const json& object, const std::string& key, const std::string& where,
                   const char* expected, Check check) {
  const auto found = object.find(key);
  if (found == object.end() || !check(*found)) {
    throw InputError(fmt::format("{}: {}: got {}, expected {}", where, key,
                                 found == object.end() ? "nothing" : found->dump().substr(0, 64),
                                 expected));
  }
  return *found;
}

}  // namespace

const TrajectoryReplay* ReplayFile::find(std::int64_t trajectory) const {
  for (const TrajectoryReplay& t : trajectories) {
    if (t.trajectory == trajectory) return &t;
  }
  return nullptr;
}

std::string ReplayPathOf(const std::string& query_path) {
  std::filesystem::path path(query_path);
  path.replace_extension(".replay.json");
  return path.string();
}

void WriteReplayFile(const ReplayFile& replay, const std::string& path) {
  json trajectories = json::array();
  for (const TrajectoryReplay& t : replay.trajectories) {
    CheckWholeSteps(fmt::format("{}: trajectory {}", path, t.trajectory), t.actions.size(),
                    replay.action_dim);
    trajectories.push_back(
        {{"trajectory", t.trajectory}, {"reset_seed", t.reset_seed}, {"actions", t.actions}});
  }
  const json out = {{"format", "rlsf-replay"},
                    {"task", replay.task},
                    {"action_dim", replay.action_dim},
                    {"trajectories", std::move(trajectories)}};
  WriteFileWithChecksum(path, kReplayFileFormat,
                        [&](std::ostream& stream) { stream << out.dump() << "\n"; });
}

ReplayFile ReadReplayFile(const std::string& path) {
  VerifyFileChecksum(path, {kReplayFileFormat});
  const json in = json::parse(ReadTextFile(path), nullptr, /*allow_exceptions=*/false);
  if (in.is_discarded() || !in.is_object()) {
    throw InputError(path, "(not a JSON object)", "a replay file (cost_learning/replay_file.h)");
  }
  const auto is_string = [](const json& j) { return j.is_string(); };
  const auto is_count = [](const json& j) { return j.is_number_unsigned(); };
  if (Member(in, "format", path, "\"rlsf-replay\"", is_string) != "rlsf-replay") {
    throw InputError(path + ": format", in["format"].get<std::string>(), "rlsf-replay");
  }
  ReplayFile replay;
  replay.task = Member(in, "task", path, "a task name", is_string).get<std::string>();
  const json& dim = Member(in, "action_dim", path, "a positive integer", is_count);
  if (dim.get<std::uint64_t>() < 1 || dim.get<std::uint64_t>() > 1024) {
    throw InputError(path + ": action_dim", dim.dump(), "an integer in [1, 1024]");
  }
  replay.action_dim = dim.get<int>();
  const json& trajectories =
      Member(in, "trajectories", path, "an array", [](const json& j) { return j.is_array(); });
  std::unordered_set<std::int64_t> seen;
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    const std::string where = fmt::format("{}: trajectories[{}]", path, i);
    const json& t = trajectories[i];
    if (!t.is_object()) throw InputError(where, t.dump().substr(0, 64), "an object");
    TrajectoryReplay r;
    r.trajectory =
        Member(t, "trajectory", where, "a trajectory id >= 0", is_count).get<std::int64_t>();
    if (r.trajectory < 0 || !seen.insert(r.trajectory).second) {
      throw InputError(where + ": trajectory", std::to_string(r.trajectory),
                       "a trajectory id >= 0 that appears once");
    }
    r.reset_seed =
        Member(t, "reset_seed", where, "an unsigned 64-bit integer", is_count).get<std::uint64_t>();
    const json& actions = Member(t, "actions", where, "an array of numbers",
                                 [](const json& j) { return j.is_array(); });
    r.actions.reserve(actions.size());
    for (const json& a : actions) {
      if (!a.is_number() || !std::isfinite(a.get<double>())) {
        throw InputError(where + ": actions", a.dump().substr(0, 64), "finite numbers");
      }
      r.actions.push_back(a.get<double>());
    }
    CheckWholeSteps(where, r.actions.size(), replay.action_dim);
    replay.trajectories.push_back(std::move(r));
  }
  return replay;
}

}  // namespace rlsf::cost_learning
