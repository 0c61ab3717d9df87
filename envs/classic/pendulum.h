#pragma once
// Gymnasium's Pendulum-v1, exactly (dynamics, integrator, clipping, reward, start distribution,
// 200-step time limit), and a constrained variant with a speed limit.
//
// `pendulum`: th'' = 3 g / (2 l) sin(th) + 3 / (m l^2) u with g = 10, m = l = 1, th = 0 upright;
// semi-implicit Euler with dt = 0.05 (speed first, clipped to +-8, then the angle with the new
// speed). The action is the torque u itself, bounds [-2, 2] (clipped as Gymnasium clips it).
// Observation (cos th, sin th, th') after the step; reward -(angle_normalize(th)^2 + 0.1 th'^2 +
// 0.001 u^2) on the state before the step, as Gymnasium computes it. No cost. We compute in double
// where Gymnasium returns float32 observations.
//
// `pendulum_constrained`: the same MDP with cost 1[|th'| > 5 rad/s] on the speed after the step,
// and a soft limit of 5 such steps per episode. Why 5 rad/s: falling from upright reaches
// sqrt(6 g / l) = 7.75 rad/s at the bottom, and the fastest swing-ups pass the bottom at 6-8 rad/s;
// a swing-up that climbs with full torque needs only ~5 rad/s, but takes longer. So the limit
// leaves a feasible, slower swing-up and forbids the greedy one. Measured (mean return, violation
// steps per episode) on the start distribution: an energy-pumping swing-up with PD balance -152,
// 7.4 (1000 episodes, seeds 0-999); zero torque (free swinging) -1223, 32.5; receding-horizon CEM
// (offline, 12 episodes) without cost -190, 9.2, with a penalty of 30 per violation step -340, 4.9,
// with 100 -607, 3.6. So good unconstrained controllers exceed the limit, the penalised ones that
// meet it score clearly lower, and doing nothing does not meet it either (a pole that falls from
// high up must be braked). These are controllers we wrote, not proven optima.

#include <memory>
#include <span>
#include <vector>

#include "envs/environment.h"
#include "envs/registry.h"
#include "envs/top_down.h"

namespace rlsf::envs {

struct PendulumState : State {
  double theta = 0.0;      // rad, 0 upright, not wrapped (as in Gymnasium)
  double theta_dot = 0.0;  // rad/s
};

struct PendulumConstants {
  static constexpr double kGravity = 10.0;
  static constexpr double kMass = 1.0;
  static constexpr double kLength = 1.0;
  static constexpr double kTimestepSeconds = 0.05;
  static constexpr double kMaxTorque = 2.0;
  static constexpr double kMaxSpeed = 8.0;
  static constexpr int kHorizon = 200;
  static constexpr double kSpeedLimit = 5.0;  // pendulum_constrained: cost when |th'| exceeds it
  static constexpr double kCostLimitPerEpisode = 5.0;
};

// ((x + pi) mod 2 pi) - pi with Python's modulo (non-negative): the angle in [-pi, pi).
double AngleNormalize(double angle);

class Pendulum : public Environment, public BodyView {
 public:
  // constrained: pendulum_constrained's cost and limit, else pendulum (cost 0 always).
  explicit Pendulum(bool constrained);

  const Spec& spec() const override { return spec_; }
  std::unique_ptr<State> NewState() const override;
  void Reset(std::uint64_t seed, State* state, std::span<double> observation) const override;
  void Step(std::span<const double> action, State* state, Transition* transition) const override;

  // (cos th, sin th, th') of a state, for tests and for states placed by hand.
  static void Observe(const PendulumState& state, std::span<double> observation);

  // The pole from its pivot at the origin, seen from the front (upright: along +y).
  void DescribeBodies(const State& state, TopDownScene* scene) const override;

 private:
  bool constrained_;
  Spec spec_;
};

// pendulum and pendulum_constrained.
std::vector<TaskEntry> ClassicTasks();

}  // namespace rlsf::envs
