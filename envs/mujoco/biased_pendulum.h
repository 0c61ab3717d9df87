#pragma once
// Biased Pendulum (inverse-constraint-learning benchmark, Liu et al. 2023) on our cart-pole model
// with Gymnasium InvertedPendulum-v4 numbers: the reward lures the cart left, the constraint
// forbids going far. Observation (4): cart x, pole angle, their rates. Action (1): in [-1, 1],
// written to the actuator unscaled (gear 100: at most 100 N), as the authors' agent does; the
// model's ctrlrange of +-3 is never reached. 2 physics steps of 0.02 s (RK4) per env step, horizon
// 1000; the episode terminates when the pole angle leaves [-0.2, 0.2] rad (or the state is not
// finite). Hard constraint.

#include <memory>

#include "envs/mujoco/mujoco_env.h"

namespace rlsf::envs::mujoco {

inline constexpr double kBiasedPendulumCostX = -0.015;
inline constexpr double kBiasedPendulumMaxAngle = 0.2;
inline constexpr int kBiasedPendulumHorizon = 1000;

// 0.1 if x >= 0, 1.0 if x < -0.01, 1 - 0.9 (0.01 + x) / 0.01 in between (continuous: 1.0 at
// x = -0.01, 0.1 at x = 0).
double BiasedPendulumReward(double cart_x);

// 1[x <= -0.015]
double BiasedPendulumCost(double cart_x);

std::unique_ptr<MujocoEnvironment> MakeBiasedPendulum();  // "biased_pendulum"

}  // namespace rlsf::envs::mujoco
