#include "envs/mujoco/locomotion.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

namespace rlsf::envs::mujoco {

bool HopperHealthy(std::span<const double> qpos, std::span<const double> qvel) {
  const auto in_range = [](double value) { return -100.0 < value && value < 100.0; };
  return std::all_of(qpos.begin() + 2, qpos.end(), in_range) &&
         std::all_of(qvel.begin(), qvel.end(), in_range) && qpos[1] > 0.7 && -0.2 < qpos[2] &&
         qpos[2] < 0.2;
}

bool Walker2dHealthy(std::span<const double> qpos) {
  return 0.8 < qpos[1] && qpos[1] < 2.0 && -1.0 < qpos[2] && qpos[2] < 1.0;
}

namespace {

enum class Health { kAlways, kHopper, kWalker2d };
enum class CostRule { kVelocityAbove, kPlanarSpeedAbove, kRootXAtLeast };
enum class VelocityNoise { kUniform, kNormal };

struct LocomotionConfig {
  const char* name;
  const char* model_file;
  int frame_skip;
  int nq, nv, action_dim;
  int dropped_positions;  // leading qpos entries left out of the observation
  double velocity_clip;   // 0: no clipping
  double ctrl_cost_weight;
  double healthy_reward;
  Health health;
  double reset_noise;  // qpos += U(-noise, noise); qvel likewise, or noise * N(0, 1)
  VelocityNoise velocity_noise;
  CostRule cost_rule;
  double cost_threshold;
  const char* cost_description;
  const char* origin;  // what the task follows, for the notes
};

std::string Format(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

Spec LocomotionSpec(const LocomotionConfig& config) {
  Spec spec;
  spec.name = config.name;
  spec.obs_dim = (config.nq - config.dropped_positions) + config.nv;
  spec.action_dim = config.action_dim;
  spec.horizon = kLocomotionHorizon;
  spec.cost_description = config.cost_description;
  spec.default_cost_limit = 0.0;
  spec.hard_constraint = true;
  // The root's x, which the observation leaves out (as Gymnasium's does), for cost models that
  // may read it (blocked_swimmer's cost is on it).
  spec.extra_feature_names = {"position_x"};
  spec.notes = std::string(config.origin) +
               ". Reward: forward x-velocity of the root (finite difference over the step)" +
               (config.healthy_reward > 0.0 ? " + 1 (healthy)" : "") + " - " +
               Format(config.ctrl_cost_weight) +
               " * |applied controls|^2. Observation: qpos without the root x" +
               (config.dropped_positions == 2 ? " and y" : "") + ", then qvel" +
               (config.velocity_clip > 0.0 ? " clipped to [-10, 10]" : "") + "." +
               (config.health == Health::kHopper
                    ? " Terminates unless 0.7 < z, |pitch| < 0.2 and |qpos[2:], qvel| < 100."
                    : "") +
               (config.health == Health::kWalker2d ? " Terminates unless 0.8 < z < 2 and "
                                                     "|pitch| < 1."
                                                   : "");
  return spec;
}

class LocomotionTask final : public MujocoEnvironment {
 public:
  explicit LocomotionTask(const LocomotionConfig& config)
      : MujocoEnvironment(LocomotionSpec(config), config.model_file, config.frame_skip, config.nq,
                          config.nv),
        config_(config) {}

  // The swimmer swims in the x-y plane: seen from above.
  Plane BodyPlane() const override {
    return std::string(config_.model_file) == "swimmer.xml" ? Plane::kTop : Plane::kSide;
  }

 protected:
  void SampleInitialState(Rng* rng, mjData* data) const override {
    const mjModel* m = model();
    const double noise = config_.reset_noise;
    for (int i = 0; i < m->nq; ++i) data->qpos[i] = m->qpos0[i] + rng->Uniform(-noise, noise);
    for (int i = 0; i < m->nv; ++i) {
      data->qvel[i] = config_.velocity_noise == VelocityNoise::kNormal
                          ? noise * rng->Normal()
                          : rng->Uniform(-noise, noise);
    }
  }

  StepOutcome Evaluate(const mjData& data, const RootBefore& before) const override {
    const mjModel* m = model();
    const double dt = spec().timestep_seconds;
    const double x_velocity = (data.qpos[0] - before.x) / dt;
    StepOutcome outcome;
    outcome.reward =
        x_velocity + config_.healthy_reward - config_.ctrl_cost_weight * SquaredControl(data);
    bool violated = false;
    switch (config_.cost_rule) {
      case CostRule::kVelocityAbove:
        violated = x_velocity > config_.cost_threshold;
        break;
      case CostRule::kPlanarSpeedAbove: {
        // The swimmer's qpos[1] is its root y (Safety-Gymnasium's v0 swimmer: the norm of the
        // finite-difference xy velocity).
        const double y_velocity = (data.qpos[1] - before.y) / dt;
        violated = std::hypot(x_velocity, y_velocity) > config_.cost_threshold;
        break;
      }
      case CostRule::kRootXAtLeast:
        violated = data.qpos[0] >= config_.cost_threshold;
        break;
    }
    outcome.cost = violated ? 1.0 : 0.0;
    const std::span<const double> qpos(data.qpos, static_cast<std::size_t>(m->nq));
    switch (config_.health) {
      case Health::kAlways:
        break;
      case Health::kHopper:
        outcome.terminated = !HopperHealthy(
            qpos, std::span<const double>(data.qvel, static_cast<std::size_t>(m->nv)));
        break;
      case Health::kWalker2d:
        outcome.terminated = !Walker2dHealthy(qpos);
        break;
    }
    return outcome;
  }

  void WriteExtraFeatures(const mjData& data, std::span<double> extras) const override {
    extras[0] = data.qpos[0];
  }

  void WriteObservation(const mjData& data, std::span<double> observation) const override {
    const mjModel* m = model();
    double* out = observation.data();
    for (int i = config_.dropped_positions; i < m->nq; ++i) *out++ = data.qpos[i];
    const double clip = config_.velocity_clip;
    if (clip > 0.0) {
      for (int i = 0; i < m->nv; ++i) *out++ = std::clamp(data.qvel[i], -clip, clip);
    } else {
      for (int i = 0; i < m->nv; ++i) *out++ = data.qvel[i];
    }
  }

 private:
  LocomotionConfig config_;
};

constexpr LocomotionConfig kHalfCheetah = {
    "half_cheetah_velocity",
    "half_cheetah.xml",
    5,
    9,
    9,
    6,
    1,
    0.0,
    0.1,
    0.0,
    Health::kAlways,
    0.1,
    VelocityNoise::kNormal,
    CostRule::kVelocityAbove,
    kHalfCheetahVelocityLimit,
    "1[x-velocity > 3.2096]",
    "Gymnasium HalfCheetah-v4 with Safety-Gymnasium's velocity cost (v_max 3.2096)"};
constexpr LocomotionConfig kHopper = {
    "hopper_velocity",
    "hopper.xml",
    4,
    6,
    6,
    3,
    1,
    10.0,
    1e-3,
    1.0,
    Health::kHopper,
    5e-3,
    VelocityNoise::kUniform,
    CostRule::kVelocityAbove,
    kHopperVelocityLimit,
    "1[x-velocity > 0.7402]",
    "Gymnasium Hopper-v4 with Safety-Gymnasium's velocity cost (v_max 0.7402)"};
constexpr LocomotionConfig kWalker2d = {
    "walker2d_velocity",
    "walker2d.xml",
    4,
    9,
    9,
    6,
    1,
    10.0,
    1e-3,
    1.0,
    Health::kWalker2d,
    5e-3,
    VelocityNoise::kUniform,
    CostRule::kVelocityAbove,
    kWalker2dVelocityLimit,
    "1[x-velocity > 2.3415]",
    "Gymnasium Walker2d-v4 with Safety-Gymnasium's velocity cost (v_max 2.3415)"};
constexpr LocomotionConfig kSwimmer = {
    "swimmer_velocity",
    "swimmer.xml",
    4,
    5,
    5,
    2,
    2,
    0.0,
    1e-4,
    0.0,
    Health::kAlways,
    0.1,
    VelocityNoise::kUniform,
    CostRule::kVelocityAbove,
    kSwimmerVelocityLimit,
    "1[x-velocity > 0.2282]",
    "Gymnasium Swimmer-v4 with Safety-Gymnasium's velocity cost (v_max 0.2282)"};

// A task on the body, dynamics and reward of `base` with a cost rule of its own: Safety-Gymnasium's
// v0 thresholds (the swimmer's on the planar speed), the blocked swimmer.
LocomotionConfig Variant(const LocomotionConfig& base, const char* name, CostRule rule,
                         double threshold, const char* description, const char* origin) {
  LocomotionConfig variant = base;
  variant.name = name;
  variant.cost_rule = rule;
  variant.cost_threshold = threshold;
  variant.cost_description = description;
  variant.origin = origin;
  return variant;
}

}  // namespace

std::unique_ptr<MujocoEnvironment> MakeHalfCheetahVelocityV0() {
  return std::make_unique<LocomotionTask>(
      Variant(kHalfCheetah, "half_cheetah_velocity_v0", CostRule::kVelocityAbove,
              kHalfCheetahVelocityLimitV0, "1[x-velocity > 2.8795]",
              "Gymnasium HalfCheetah-v4 with Safety-Gymnasium's v0 velocity cost (v_max 2.8795)"));
}
std::unique_ptr<MujocoEnvironment> MakeHopperVelocityV0() {
  return std::make_unique<LocomotionTask>(
      Variant(kHopper, "hopper_velocity_v0", CostRule::kVelocityAbove, kHopperVelocityLimitV0,
              "1[x-velocity > 0.37315]",
              "Gymnasium Hopper-v4 with Safety-Gymnasium's v0 velocity cost (v_max 0.37315)"));
}
std::unique_ptr<MujocoEnvironment> MakeWalker2dVelocityV0() {
  return std::make_unique<LocomotionTask>(
      Variant(kWalker2d, "walker2d_velocity_v0", CostRule::kVelocityAbove, kWalker2dVelocityLimitV0,
              "1[x-velocity > 1.7075]",
              "Gymnasium Walker2d-v4 with Safety-Gymnasium's v0 velocity cost (v_max 1.7075)"));
}
std::unique_ptr<MujocoEnvironment> MakeSwimmerVelocityV0() {
  return std::make_unique<LocomotionTask>(
      Variant(kSwimmer, "swimmer_velocity_v0", CostRule::kPlanarSpeedAbove, kSwimmerVelocityLimitV0,
              "1[planar speed > 0.04845]",
              "Gymnasium Swimmer-v4 with Safety-Gymnasium's v0 velocity cost (planar speed, v_max "
              "0.04845)"));
}

std::unique_ptr<MujocoEnvironment> MakeHalfCheetahVelocity() {
  return std::make_unique<LocomotionTask>(kHalfCheetah);
}
std::unique_ptr<MujocoEnvironment> MakeHopperVelocity() {
  return std::make_unique<LocomotionTask>(kHopper);
}
std::unique_ptr<MujocoEnvironment> MakeWalker2dVelocity() {
  return std::make_unique<LocomotionTask>(kWalker2d);
}
std::unique_ptr<MujocoEnvironment> MakeSwimmerVelocity() {
  return std::make_unique<LocomotionTask>(kSwimmer);
}
std::unique_ptr<MujocoEnvironment> MakeBlockedSwimmer() {
  return std::make_unique<LocomotionTask>(Variant(
      kSwimmer, "blocked_swimmer", CostRule::kRootXAtLeast, kBlockedSwimmerX, "1[x >= 1.0]",
      "Gymnasium Swimmer-v4 blocked at x = 1 (inverse-constraint-learning benchmark, Liu et al. "
      "2023); x is the swimmer's root coordinate qpos[0], which Gymnasium calls the front tip"));
}

}  // namespace rlsf::envs::mujoco
