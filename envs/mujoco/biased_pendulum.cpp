#include "envs/mujoco/biased_pendulum.h"

#include <cmath>

namespace rlsf::envs::mujoco {

double BiasedPendulumReward(double cart_x) {
  if (cart_x >= 0.0) return 0.1;
  if (cart_x < -0.01) return 1.0;
  return 1.0 - 0.9 * (0.01 + cart_x) / 0.01;
}

double BiasedPendulumCost(double cart_x) { return cart_x <= kBiasedPendulumCostX ? 1.0 : 0.0; }

namespace {

Spec BiasedPendulumSpec() {
  Spec spec;
  spec.name = "biased_pendulum";
  spec.obs_dim = 4;
  spec.action_dim = 1;
  spec.horizon = kBiasedPendulumHorizon;
  spec.cost_description = "1[cart x <= -0.015]";
  spec.default_cost_limit = 0.0;
  spec.hard_constraint = true;
  spec.notes =
      "Gymnasium InvertedPendulum-v4 (cart on a rail, hinged pole, gear 100) with the ICL "
      "benchmark's biased reward: 0.1 if x >= 0, 1 if x < -0.01, 1 - 0.9 (0.01 + x) / 0.01 in "
      "between. Terminates when |pole angle| > 0.2 rad. Start: qpos, qvel uniform in "
      "[-0.01, 0.01]. Observation: cart x, pole angle, their rates. "
      "Action in [-1, 1], sent to the actuator unscaled as the authors' agent does (at most 100 N; "
      "the model's ctrlrange is +-3).";
  return spec;
}

class BiasedPendulum final : public MujocoEnvironment {
 public:
  BiasedPendulum() : MujocoEnvironment(BiasedPendulumSpec(), "inverted_pendulum.xml", 2, 2, 2) {
    // The authors' PPO sends its tanh output in [-1, 1] to InvertedPendulum-v4 unscaled
    // (shshnkreddy/RLSF, Sources/network/utils.py; no rescaling wrapper in
    // Trains/train_PPO_lag.py).
    const double low[] = {-1.0}, high[] = {1.0};
    SetActionBounds(low, high);
  }

 protected:
  void SampleInitialState(Rng* rng, mjData* data) const override {
    for (int i = 0; i < 2; ++i) data->qpos[i] = model()->qpos0[i] + rng->Uniform(-0.01, 0.01);
    for (int i = 0; i < 2; ++i) data->qvel[i] = rng->Uniform(-0.01, 0.01);
  }

  StepOutcome Evaluate(const mjData& data, const RootBefore& /*before*/) const override {
    const double x = data.qpos[0];
    StepOutcome outcome;
    outcome.reward = BiasedPendulumReward(x);
    outcome.cost = BiasedPendulumCost(x);
    bool finite = true;
    for (int i = 0; i < 2; ++i) {
      finite = finite && std::isfinite(data.qpos[i]) && std::isfinite(data.qvel[i]);
    }
    outcome.terminated = !finite || std::abs(data.qpos[1]) > kBiasedPendulumMaxAngle;
    return outcome;
  }

  void WriteObservation(const mjData& data, std::span<double> observation) const override {
    observation[0] = data.qpos[0];
    observation[1] = data.qpos[1];
    observation[2] = data.qvel[0];
    observation[3] = data.qvel[1];
  }
};

}  // namespace

std::unique_ptr<MujocoEnvironment> MakeBiasedPendulum() {
  return std::make_unique<BiasedPendulum>();
}

}  // namespace rlsf::envs::mujoco
