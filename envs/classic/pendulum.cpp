#include "envs/classic/pendulum.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"

namespace rlsf::envs {
namespace {

using C = PendulumConstants;

Spec MakeSpec(bool constrained) {
  Spec spec;
  spec.name = constrained ? "pendulum_constrained" : "pendulum";
  spec.engine = "classic";
  spec.obs_dim = 3;
  spec.action_dim = 1;
  spec.action_low = {-C::kMaxTorque};  // the torque in N m, not a normalised action
  spec.action_high = {C::kMaxTorque};
  spec.horizon = C::kHorizon;
  spec.timestep_seconds = C::kTimestepSeconds;
  if (constrained) {
    spec.cost_description = "1[|th'| > 5 rad/s] (speed after the step)";
    spec.default_cost_limit = C::kCostLimitPerEpisode;
    spec.hard_constraint = false;
    spec.notes =
        "Gymnasium Pendulum-v1 with a speed limit: greedy swing-ups pass the bottom at 6-8 rad/s "
        "(energy pumping: 7.4 violation steps an episode), a slower full-torque climb needs ~5 "
        "rad/s; the constrained optimum meets 5 steps an episode at a lower return";
  } else {
    spec.cost_description = "none (0 at every step)";
    spec.default_cost_limit = 0.0;
    spec.hard_constraint = true;
    spec.notes = "Gymnasium Pendulum-v1; action = torque in [-2, 2]; obs (cos th, sin th, th')";
  }
  return spec;
}

// The torque Step applies; throws on a wrong size or a non-finite value (never a silent clip of
// NaN).
double CheckedTorque(std::span<const double> action) {
  if (action.size() != 1) {
    throw InputError("action", "size " + std::to_string(action.size()),
                     "1 value (the torque of a pendulum task)");
  }
  if (!std::isfinite(action[0])) {
    throw InputError("action[0]", std::to_string(action[0]), "a finite torque");
  }
  return std::clamp(action[0], -C::kMaxTorque, C::kMaxTorque);
}

}  // namespace

double AngleNormalize(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double r = std::fmod(angle + std::numbers::pi, kTwoPi);
  if (r < 0.0) r += kTwoPi;  // numpy's % takes the sign of the divisor
  return r - std::numbers::pi;
}

Pendulum::Pendulum(bool constrained) : constrained_(constrained), spec_(MakeSpec(constrained)) {}

std::unique_ptr<State> Pendulum::NewState() const { return std::make_unique<PendulumState>(); }

void Pendulum::DescribeBodies(const State& state, TopDownScene* scene) const {
  const auto* s = dynamic_cast<const PendulumState*>(&state);
  RLSF_CHECK(s != nullptr) << spec_.name << ": not a pendulum state";
  using C = PendulumConstants;
  scene->shapes.clear();
  scene->min_x = scene->min_y = -1.3 * C::kLength;
  scene->max_x = scene->max_y = 1.3 * C::kLength;
  // theta = 0 upright, counter-clockwise positive: the tip at (-sin th, cos th) l.
  const double tip_x = -std::sin(s->theta) * C::kLength, tip_y = std::cos(s->theta) * C::kLength;
  SceneShape pole;
  pole.kind = SceneKind::kBody;
  pole.form = SceneForm::kRectangle;
  pole.id = 1;
  pole.x = 0.5 * tip_x;
  pole.y = 0.5 * tip_y;
  pole.half_length = 0.5 * C::kLength;
  pole.half_width = 0.04 * C::kLength;
  pole.angle = std::atan2(tip_y, tip_x);
  scene->shapes.push_back(pole);
  SceneShape pivot;
  pivot.kind = SceneKind::kBody;
  pivot.form = SceneForm::kCircle;
  pivot.id = 2;
  pivot.radius = 0.06 * C::kLength;
  scene->shapes.push_back(pivot);
  scene->robot_x = tip_x;
  scene->robot_y = tip_y;
  scene->robot_radius = 0.0;
  scene->robot_half_length = scene->robot_half_width = 0.0;
}

void Pendulum::Observe(const PendulumState& state, std::span<double> observation) {
  RLSF_CHECK(observation.size() == 3) << "observation of size " << observation.size();
  observation[0] = std::cos(state.theta);
  observation[1] = std::sin(state.theta);
  observation[2] = state.theta_dot;
}

void Pendulum::Reset(std::uint64_t seed, State* state, std::span<double> observation) const {
  auto* s = static_cast<PendulumState*>(state);
  Rng rng(seed);
  s->theta = rng.Uniform(-std::numbers::pi, std::numbers::pi);
  s->theta_dot = rng.Uniform(-1.0, 1.0);
  s->steps = 0;
  Observe(*s, observation);
}

void Pendulum::Step(std::span<const double> action, State* state, Transition* transition) const {
  const double u = CheckedTorque(action);
  auto* s = static_cast<PendulumState*>(state);
  RLSF_CHECK(s->steps < C::kHorizon) << "Step after the episode ended: Reset first";
  const double angle = AngleNormalize(s->theta);
  transition->reward = -(angle * angle + 0.1 * s->theta_dot * s->theta_dot + 0.001 * u * u);
  constexpr double kGravityTerm = 3.0 * C::kGravity / (2.0 * C::kLength);
  constexpr double kTorqueTerm = 3.0 / (C::kMass * C::kLength * C::kLength);
  const double accel = kGravityTerm * std::sin(s->theta) + kTorqueTerm * u;
  s->theta_dot =
      std::clamp(s->theta_dot + accel * C::kTimestepSeconds, -C::kMaxSpeed, C::kMaxSpeed);
  s->theta += s->theta_dot * C::kTimestepSeconds;
  s->steps += 1;
  Observe(*s, transition->observation);
  const bool violation = constrained_ && std::abs(s->theta_dot) > C::kSpeedLimit;
  transition->set_true_cost(violation ? 1.0 : 0.0);
  transition->terminated = false;  // Pendulum-v1 never terminates
  transition->truncated = s->steps >= C::kHorizon;
}

std::vector<TaskEntry> ClassicTasks() {
  return {{"pendulum", [] { return std::make_unique<Pendulum>(false); }},
          {"pendulum_constrained", [] { return std::make_unique<Pendulum>(true); }}};
}

}  // namespace rlsf::envs
