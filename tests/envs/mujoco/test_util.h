#pragma once
// Helpers shared by the MuJoCo task tests: hashing trajectories, stepping from hand-placed states
// and pointing $RLSF_MODEL_DIR at a scratch folder.

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "core/error.h"
#include "core/random.h"
#include "envs/environment.h"
#include "envs/mujoco/mujoco_env.h"

namespace rlsf::envs::mujoco::testing {

// FNV-1a over raw bytes.
class Hasher {
 public:
  void Add(const void* bytes, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(bytes);
    for (std::size_t i = 0; i < size; ++i) hash_ = (hash_ ^ p[i]) * 1099511628211ULL;
  }
  void Add(double value) { Add(&value, sizeof(value)); }
  void Add(const std::vector<double>& values) {
    Add(values.data(), values.size() * sizeof(double));
  }
  std::uint64_t hash() const { return hash_; }

 private:
  std::uint64_t hash_ = 1469598103934665603ULL;
};

// Hash of `steps` steps from Reset(seed) under uniform random actions drawn from `action_seed`
// (resetting with seed + 1, + 2, ... when an episode ends).
inline std::uint64_t TrajectoryHash(const Environment& env, std::uint64_t seed, int steps,
                                    std::uint64_t action_seed = 7) {
  const Spec& spec = env.spec();
  std::unique_ptr<State> state = env.NewState();
  Transition transition(spec.obs_dim);
  std::vector<double> action(static_cast<std::size_t>(spec.action_dim));
  Rng rng(action_seed);
  Hasher hasher;
  std::uint64_t episode_seed = seed;
  env.Reset(episode_seed, state.get(), transition.observation);
  hasher.Add(transition.observation);
  for (int t = 0; t < steps; ++t) {
    for (std::size_t i = 0; i < action.size(); ++i) {
      action[i] = rng.Uniform(spec.action_low[i], spec.action_high[i]);
    }
    env.Step(action, state.get(), &transition);
    hasher.Add(transition.observation);
    hasher.Add(transition.reward);
    hasher.Add(transition.true_cost(TrueCostAccess::Grant()));
    hasher.Add(transition.terminated ? 1.0 : 0.0);
    hasher.Add(transition.truncated ? 1.0 : 0.0);
    if (transition.terminated || transition.truncated) {
      env.Reset(++episode_seed, state.get(), transition.observation);
    }
  }
  return hasher.hash();
}

inline double Cost(const Transition& transition) {
  return transition.true_cost(TrueCostAccess::Grant());
}

// qpos0 of the model with the entries given in `overrides` (index, value) replaced.
inline std::vector<double> Qpos(const MujocoEnvironment& env,
                                std::initializer_list<std::pair<int, double>> overrides) {
  const mjModel* m = env.model();
  std::vector<double> qpos(m->qpos0, m->qpos0 + m->nq);
  for (const auto& [index, value] : overrides) qpos[static_cast<std::size_t>(index)] = value;
  return qpos;
}

inline std::vector<double> Qvel(const MujocoEnvironment& env,
                                std::initializer_list<std::pair<int, double>> overrides) {
  std::vector<double> qvel(static_cast<std::size_t>(env.model()->nv), 0.0);
  for (const auto& [index, value] : overrides) qvel[static_cast<std::size_t>(index)] = value;
  return qvel;
}

// One step with `action` (zeros when empty) from the hand-placed state (qpos, qvel).
inline Transition StepFrom(const MujocoEnvironment& env, const std::vector<double>& qpos,
                           const std::vector<double>& qvel, std::vector<double> action = {}) {
  const Spec& spec = env.spec();
  std::unique_ptr<State> state = env.NewState();
  Transition transition(spec.obs_dim);
  env.Reset(0, state.get(), transition.observation);
  env.SetPhysicsState(state.get(), qpos, qvel, transition.observation);
  if (action.empty()) action.assign(static_cast<std::size_t>(spec.action_dim), 0.0);
  env.Step(action, state.get(), &transition);
  return transition;
}

// Points $RLSF_MODEL_DIR at a fresh scratch folder for the scope's lifetime.
class ScratchModelDir {
 public:
  explicit ScratchModelDir(const std::string& tag) {
    path_ = std::filesystem::temp_directory_path() /
            ("rlsf_mujoco_test_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
    const char* previous = std::getenv("RLSF_MODEL_DIR");
    had_previous_ = previous != nullptr;
    if (had_previous_) previous_ = previous;
    ::setenv("RLSF_MODEL_DIR", path_.c_str(), 1);
  }
  ~ScratchModelDir() {
    if (had_previous_) {
      ::setenv("RLSF_MODEL_DIR", previous_.c_str(), 1);
    } else {
      ::unsetenv("RLSF_MODEL_DIR");
    }
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchModelDir(const ScratchModelDir&) = delete;
  ScratchModelDir& operator=(const ScratchModelDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  bool had_previous_ = false;
  std::string previous_;
};

}  // namespace rlsf::envs::mujoco::testing
