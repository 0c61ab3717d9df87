#pragma once
// The Point and Car robots as Box2D bodies seen from above, with the action meaning, the masses and
// the sensors of our MuJoCo models (envs/mujoco/models/point.xml, car.xml). One difference stays:
// this Car drives along its body x axis (the wheels' hinges along body y), where the MuJoCo Car
// follows Safety-Gymnasium's car.xml, whose body x axis is the axle (it drives along body -y), so
// its sensors and lidar bins are turned by 90 degrees against these.
//
// Point (2 actions in [-1, 1]): a disc of radius 0.1 with a square nose (0.1 a side) ahead of it;
// mass 5.19e-3 kg and yaw inertia 2.84e-5 kg m^2 about its centre (the MuJoCo model's).
//   action 0: a push along the heading, F = 0.3 * clamp(a0, -0.05, 0.05) N (MuJoCo's motor with
//             gear 0.3 and force range +-0.05: it saturates from |a0| = 0.05 on, as in MuJoCo);
//   action 1: a yaw-rate servo, torque = 0.3 * clamp(a1 - 0.3 * yaw rate, -0.05, 0.05) N m
//             (MuJoCo's velocity actuator, kv 1, gear 0.3), integrated implicitly (its gain
//             0.09 N m s on 2.84e-5 kg m^2 is far too stiff for an explicit 2 ms step).
//   Resistance: the MuJoCo joint damping, 0.01 N s/m on translation (Box2D linear damping
//   0.01 / m, an implicit viscous force) and 0.005 N m s on yaw (inside the servo's implicit step).
//   The MuJoCo Point slides on its joints with no floor friction to speak of (full push: terminal
//   speed 0.015 / 0.01 = 1.5 m/s, time constant m / 0.01 = 0.52 s, as measured in MuJoCo), so its
//   planar "friction" is exactly this viscous damping. Physics: 10 Box2D steps of 0.002 s per env
//   step (MuJoCo: 10 x 0.002 s).
// Car (2 actions in [-1, 1]): a square chassis (0.2 a side) with bumpers and two rear wheels at
// (-0.1, +-0.13), mass 0.0304 kg, yaw inertia 3.66e-4 kg m^2 about the chassis centre (MuJoCo's).
//   action 0 / 1: the left / right wheel torque, clamp(a, -0.02, 0.02) N m on a wheel of radius
//             0.05 m (MuJoCo's motors, gear 1, force range +-0.02: saturated from |a| = 0.02 on),
//             i.e. a forward force of up to 0.4 N at the wheel's contact point.
//   Planar friction, modelled explicitly at the contacts a top-down world lacks:
//   * the wheels roll: a viscous force 0.5 N s/m per wheel against its rolling speed (wheel damping
//     and rolling losses), calibrated so that both wheels at full torque reach MuJoCo's measured
//     0.80 m/s;
//   * the wheels do not skid sideways: each step an impulse at the rear axle cancels its lateral
//     velocity, limited by Coulomb friction mu m g dt (mu = 1, MuJoCo's default);
//   * turning scrubs the tyres and the front ball: a yaw damping of 0.0524 N m s (Box2D angular
//     damping, implicit), calibrated so that opposite full torques spin the car at MuJoCo's
//     measured 1.5 rad/s.
//   Physics: 10 Box2D steps of 0.004 s per env step (MuJoCo's car: 10 x 0.004 s).
//
// Sensors (in the robot's frame, as the MuJoCo site sensors): accelerometer (3: the planar
// acceleration of the centre over the last physics step, and +9.81 up: the floor's reaction, as
// MuJoCo's accelerometer at rest), velocimeter (3), gyro (3), magnetometer (3: MuJoCo's default
// field (0, -0.5, 0) seen from the robot). The Car adds its front ball (radius 0.05 at (0.1, 0)):
// the rotation matrix of its orientation relative to the chassis (9, row-major) and its angular
// velocity relative to the chassis in the ball's frame (3), from rolling without slipping (the
// ball's spin about the vertical follows the chassis).

#include <box2d/box2d.h>

#include <span>

#include "envs/navigation/geometry.h"

namespace rlsf::envs::box2d {

// The shared navigation value types (envs/navigation), spelled as before inside box2d.
using navigation::Point2;
using navigation::Pose2;

enum class RobotType { kPoint, kCar };

inline constexpr double kGravity = 9.81;       // m/s^2, for the accelerometer and Coulomb limits
inline constexpr double kFloorFriction = 1.0;  // MuJoCo's default friction coefficient

// What a robot's sensors remember between physics steps.
struct RobotSensorState {
  b2Vec2 velocity_before_last_step = b2Vec2(0.0f, 0.0f);  // world frame
  double last_step_seconds = 0.0;  // 0 before the first step: the accelerometer reads rest
  double ball_quaternion[4] = {1.0, 0.0, 0.0, 0.0};   // w, x, y, z; relative to the chassis
  double ball_angular_velocity[3] = {0.0, 0.0, 0.0};  // ball frame
};

class Robot {
 public:
  explicit Robot(RobotType type) : type_(type) {}

  RobotType type() const { return type_; }
  const char* name() const { return type_ == RobotType::kPoint ? "point" : "car"; }
  int sensor_dim() const { return type_ == RobotType::kPoint ? 12 : 24; }
  int substeps() const { return 10; }
  double substep_seconds() const { return type_ == RobotType::kPoint ? 0.002 : 0.004; }
  double mass() const;
  double yaw_inertia() const;
  // Keepout radius for layouts (Safety-Gymnasium's 0.4 for both; the robot's outline fits inside).
  double keepout() const { return 0.4; }
  // Circumscribed radius of the outline (drawing).
  double outline_radius() const { return type_ == RobotType::kPoint ? 0.15 : 0.22; }

  // A dynamic body at `pose` with the robot's fixtures, mass, inertia and damping.
  b2Body* Create(b2World* world, const Pose2& pose) const;

  // Before each physics step of `seconds`: applies the clamped actions (two values in [-1, 1]) and
  // the friction model above, and records what the accelerometer needs.
  void ApplyControls(b2Body* body, double action0, double action1, double seconds,
                     RobotSensorState* sensors) const;
  // After each physics step: advances the Car's ball.
  void AfterStep(const b2Body& body, double seconds, RobotSensorState* sensors) const;

  // sensor_dim() values.
  void WriteSensors(const b2Body& body, const RobotSensorState& sensors,
                    std::span<double> out) const;

 private:
  RobotType type_;
};

}  // namespace rlsf::envs::box2d
