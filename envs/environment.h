#pragma once
// The environment interface, in MuJoCo's mjModel/mjData style: an Environment is const and
// shareable (its model, constants and layout), a State is one episode's mutable data. One
// Environment and N States step in parallel safely.
//
//   std::unique_ptr<Environment> env = MakeEnvironment("point_circle");
//   std::unique_ptr<State> state = env->NewState();
//   Transition t(env->spec());
//   env->Reset(seed, state.get(), t.observation);
//   env->Step(action, state.get(), &t);
//
// The true cost is part of a Transition, but only code holding a TrueCostAccess token can read it.
// Evaluators, metrics and the true-cost baselines ask for one; the learner of RLSF never does (its
// inputs are rollouts relabelled with the inferred cost).

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"

namespace rlsf::envs {

// A named run of observation values: Safety-Gymnasium's dict keys for the navigation tasks
// ("accelerometer", "circle_lidar", "hazards_lidar", ...), so that code that must read the same
// quantity of two bodies (cost transfer) finds it wherever each body's observation holds it.
struct ObservationPart {
  std::string name;
  int offset = 0;  // index of its first value in the observation
  int size = 0;
};

struct Spec {
  std::string name;
  std::string engine;  // "classic", "mujoco", "box2d"
  int obs_dim = 0;
  int action_dim = 0;
  std::vector<double> action_low, action_high;  // (action_dim)
  int horizon = 0;                              // steps before truncation
  double timestep_seconds = 0.0;                // simulated time one Step advances
  std::string cost_description;                 // "1[|x| > 1.125]"
  double default_cost_limit = 0.0;              // per episode (undiscounted)
  bool hard_constraint = true;                  // c_max = 0
  std::string notes;
  // Named per-step values the task exposes beside the observation (not part of it, never read by
  // the policy): for a cost model that may read what the observation hides (blocked_swimmer's cost
  // is on the root x, which its observation leaves out, as the original's does). Each Step writes
  // them, in this order, to Transition::extra_features.
  std::vector<std::string> extra_feature_names;
  std::vector<ObservationPart> observation_parts;  // in observation order; empty: not declared
};

// Appends the part `name` of `size` values right after the last one of `parts`.
inline void AppendObservationPart(const std::string& name, int size,
                                  std::vector<ObservationPart>* parts) {
  const int offset = parts->empty() ? 0 : parts->back().offset + parts->back().size;
  parts->push_back(ObservationPart{name, offset, size});
}

// The observation indices of the parts `names` of spec.observation_parts, part after part in the
// order named; the name "lidars" stands for every part whose name ends in "_lidar", in observation
// order. An unknown name (or a task that declares no parts) throws InputError(field, name, "one of
// the parts of <task>: ...").
std::vector<int> ObservationIndices(const Spec& spec, const std::vector<std::string>& names,
                                    const std::string& field);

// A token for reading true costs. Its holders are the places meant to see the true cost;
// Grant() is the one audited entry point (grep for it).
class TrueCostAccess {
 public:
  static TrueCostAccess Grant() { return TrueCostAccess(); }

 private:
  TrueCostAccess() = default;
};

class Transition {
 public:
  Transition() = default;
  explicit Transition(int obs_dim) : observation(static_cast<std::size_t>(obs_dim)) {}

  std::vector<double> observation;     // (obs_dim), the observation after the step
  std::vector<double> extra_features;  // (spec.extra_feature_names.size()), after the step
  double reward = 0.0;
  bool terminated = false;  // the MDP ended (a terminal state)
  bool truncated = false;   // the horizon was reached

  double true_cost(const TrueCostAccess&) const { return true_cost_; }
  void set_true_cost(double cost) { true_cost_ = cost; }

 private:
  double true_cost_ = 0.0;
};

// One episode's mutable data. Environments derive their own.
class State {
 public:
  virtual ~State() = default;
  int steps = 0;  // steps taken in this episode
};

class Environment {
 public:
  virtual ~Environment() = default;
  virtual const Spec& spec() const = 0;
  virtual std::unique_ptr<State> NewState() const = 0;

  // Starts an episode drawn from `seed`: writes the first observation (obs_dim values).
  virtual void Reset(std::uint64_t seed, State* state, std::span<double> observation) const = 0;

  // Applies `action` (action_dim finite values; clipped to the action bounds as MuJoCo clamps its
  // controls) and fills `transition`. A wrong dimension or a non-finite value throws InputError.
  virtual void Step(std::span<const double> action, State* state, Transition* transition) const = 0;
};

// A number as an error message shows it (the stream's shortest default form).
inline std::string FormatValue(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// The check every Step makes before it moves anything: `action` has spec.action_dim values, all
// finite; otherwise an InputError naming the task, what came and what was expected.
inline void ValidateAction(const Spec& spec, std::span<const double> action) {
  if (action.size() != static_cast<std::size_t>(spec.action_dim)) {
    throw InputError(spec.name + " action", std::to_string(action.size()) + " values",
                     std::to_string(spec.action_dim) + " values (action_dim of " + spec.name + ")");
  }
  for (std::size_t i = 0; i < action.size(); ++i) {
    if (!std::isfinite(action[i])) {
      throw InputError(spec.name + " action[" + std::to_string(i) + "]", FormatValue(action[i]),
                       "a finite value");
    }
  }
}

}  // namespace rlsf::envs
