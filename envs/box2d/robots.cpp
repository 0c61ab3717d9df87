#include "envs/box2d/robots.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.h"

namespace rlsf::envs::box2d {
namespace {

// Point: the MuJoCo model's geometry and actuators (point.xml).
constexpr double kPointShellRadius = 0.1;
constexpr double kPointNoseOffset = 0.1;  // centre of the nose square, along the heading
constexpr double kPointNoseHalfSize = 0.05;
constexpr double kPointShellMass = 4.0 / 3.0 * std::numbers::pi * 0.001;  // sphere, density 1
constexpr double kPointNoseMass = 0.001;                                  // 0.1^3, density 1
constexpr double kPointGear = 0.3;
constexpr double kPointForceLimit = 0.05;     // on the actuator force, before the gear
constexpr double kPointTurnGain = 1.0;        // kv of the velocity actuator
constexpr double kPointLinearDamping = 0.01;  // N s/m (slide joints)
constexpr double kPointYawDamping = 0.005;    // N m s (hinge)

// Car: the MuJoCo model's geometry, mass and actuators (car.xml), and the friction calibration.
constexpr double kCarMass = 0.030445;
constexpr double kCarYawInertia = 3.664e-4;  // about the chassis centre (MuJoCo's mass matrix)
constexpr double kCarWheelX = -0.1;
constexpr double kCarWheelY = 0.13;  // tyre centres (contact points)
constexpr double kCarWheelRadius = 0.05;
constexpr double kCarTorqueLimit = 0.02;    // N m, on each wheel
constexpr double kCarRollingDamping = 0.5;  // N s/m a wheel: full torque -> 0.4 / 0.5 = 0.8 m/s
constexpr double kCarYawDamping = 0.0524;   // N m s: opposite full torques -> 1.5 rad/s
constexpr double kCarBallX = 0.1;
constexpr double kCarBallRadius = 0.05;

constexpr double kMagneticField = -0.5;  // MuJoCo's default field (0, -0.5, 0), world frame

// Box2D pads polygons with a skin of b2_polygonRadius (1 cm); shrinking the half sizes by it keeps
// the collision outline at the nominal size (thin parts keep half their size).
float Inner(double half_size) {
  const double skin = b2_polygonRadius;
  return static_cast<float>(half_size > 2.0 * skin ? half_size - skin : 0.5 * half_size);
}

void AddBox(b2Body* body, double centre_x, double centre_y, double half_x, double half_y) {
  b2PolygonShape shape;
  shape.SetAsBox(Inner(half_x), Inner(half_y),
                 b2Vec2(static_cast<float>(centre_x), static_cast<float>(centre_y)), 0.0f);
  b2FixtureDef fixture;
  fixture.shape = &shape;
  fixture.density = 0.0f;  // the mass comes from SetMassData
  fixture.friction = static_cast<float>(kFloorFriction);
  body->CreateFixture(&fixture);
}

double PointYawInertia() {
  // Sphere about its centre, plus the nose square about the centre (its own inertia and the
  // parallel-axis term).
  const double shell = 0.4 * kPointShellMass * kPointShellRadius * kPointShellRadius;
  const double side = 2.0 * kPointNoseHalfSize;
  const double nose = kPointNoseMass * (side * side + side * side) / 12.0 +
                      kPointNoseMass * kPointNoseOffset * kPointNoseOffset;
  return shell + nose;
}

// The yaw rate after one step of `h` under the Point's velocity servo and hinge damping, solved
// implicitly: w' = w + h / I (gear * f(w') - b w'), f = clamp(kv (u - gear w'), +-limit).
double PointServoYawRate(double yaw_rate, double command, double h, double inertia) {
  const double k = h / inertia;
  const double unclamped =
      (yaw_rate + k * kPointGear * kPointTurnGain * command) /
      (1.0 + k * (kPointGear * kPointGear * kPointTurnGain + kPointYawDamping));
  const double force = kPointTurnGain * (command - kPointGear * unclamped);
  if (std::abs(force) <= kPointForceLimit) return unclamped;
  const double limited = std::copysign(kPointForceLimit, force);
  return (yaw_rate + k * kPointGear * limited) / (1.0 + k * kPointYawDamping);
}

void QuaternionToMatrix(const double q[4], double* m) {
  const double w = q[0], x = q[1], y = q[2], z = q[3];
  m[0] = 1 - 2 * (y * y + z * z);
  m[1] = 2 * (x * y - w * z);
  m[2] = 2 * (x * z + w * y);
  m[3] = 2 * (x * y + w * z);
  m[4] = 1 - 2 * (x * x + z * z);
  m[5] = 2 * (y * z - w * x);
  m[6] = 2 * (x * z - w * y);
  m[7] = 2 * (y * z + w * x);
  m[8] = 1 - 2 * (x * x + y * y);
}

}  // namespace

double Robot::mass() const {
  return type_ == RobotType::kPoint ? kPointShellMass + kPointNoseMass : kCarMass;
}

double Robot::yaw_inertia() const {
  return type_ == RobotType::kPoint ? PointYawInertia() : kCarYawInertia;
}

b2Body* Robot::Create(b2World* world, const Pose2& pose) const {
  b2BodyDef def;
  def.type = b2_dynamicBody;
  def.position.Set(static_cast<float>(pose.x), static_cast<float>(pose.y));
  def.angle = static_cast<float>(pose.angle);
  if (type_ == RobotType::kPoint) {
    def.linearDamping = static_cast<float>(kPointLinearDamping / mass());
    def.angularDamping = 0.0f;  // in the servo's implicit step
  } else {
    def.linearDamping = 0.0f;  // the wheels' forces
    def.angularDamping = static_cast<float>(kCarYawDamping / kCarYawInertia);
  }
  b2Body* body = world->CreateBody(&def);
  if (type_ == RobotType::kPoint) {
    b2CircleShape shell;
    shell.m_radius = static_cast<float>(kPointShellRadius);
    b2FixtureDef fixture;
    fixture.shape = &shell;
    fixture.density = 0.0f;
    fixture.friction = static_cast<float>(kFloorFriction);
    body->CreateFixture(&fixture);
    AddBox(body, kPointNoseOffset, 0.0, kPointNoseHalfSize, kPointNoseHalfSize);
  } else {
    AddBox(body, 0.0, 0.0, 0.1, 0.1);                    // chassis
    AddBox(body, 0.165, 0.0, 0.01, 0.05);                // front bumper
    AddBox(body, -0.15, 0.0, 0.01, 0.1);                 // rear bumper
    AddBox(body, kCarWheelX, kCarWheelY, 0.05, 0.025);   // left wheel
    AddBox(body, kCarWheelX, -kCarWheelY, 0.05, 0.025);  // right wheel
  }
  // The centre of mass at the robot's centre, so that costs, rewards and sensors refer to the
  // point Box2D integrates.
  b2MassData mass_data;
  mass_data.mass = static_cast<float>(mass());
  mass_data.center.SetZero();
  mass_data.I = static_cast<float>(yaw_inertia());
  body->SetMassData(&mass_data);
  return body;
}

void Robot::ApplyControls(b2Body* body, double action0, double action1, double seconds,
                          RobotSensorState* sensors) const {
  sensors->velocity_before_last_step = body->GetLinearVelocity();
  sensors->last_step_seconds = seconds;
  const b2Vec2 forward = body->GetWorldVector(b2Vec2(1.0f, 0.0f));
  if (type_ == RobotType::kPoint) {
    const double push = kPointGear * std::clamp(action0, -kPointForceLimit, kPointForceLimit);
    body->ApplyForceToCenter(static_cast<float>(push) * forward, true);
    const double inertia = body->GetInertia();
    const double yaw_rate = body->GetAngularVelocity();
    const double next = PointServoYawRate(yaw_rate, action1, seconds, inertia);
    body->ApplyTorque(static_cast<float>(inertia * (next - yaw_rate) / seconds), true);
    return;
  }
  // Car: lateral grip at the rear axle first (a velocity projection), then the wheels' forces.
  const b2Vec2 left = body->GetWorldVector(b2Vec2(0.0f, 1.0f));
  const b2Vec2 axle = body->GetWorldPoint(b2Vec2(static_cast<float>(kCarWheelX), 0.0f));
  const double lateral_speed = b2Dot(body->GetLinearVelocityFromWorldPoint(axle), left);
  const b2Vec2 arm = axle - body->GetWorldCenter();
  const double arm_cross = b2Cross(arm, left);
  const double effective_mass =
      1.0 / (1.0 / body->GetMass() + arm_cross * arm_cross / body->GetInertia());
  const double grip_limit = kFloorFriction * body->GetMass() * kGravity * seconds;
  const double impulse = std::clamp(-effective_mass * lateral_speed, -grip_limit, grip_limit);
  body->ApplyLinearImpulse(static_cast<float>(impulse) * left, axle, true);
  const double actions[2] = {action0, action1};
  for (int wheel = 0; wheel < 2; ++wheel) {
    const double side = wheel == 0 ? kCarWheelY : -kCarWheelY;  // 0: left, 1: right
    const b2Vec2 contact =
        body->GetWorldPoint(b2Vec2(static_cast<float>(kCarWheelX), static_cast<float>(side)));
    const double rolling_speed = b2Dot(body->GetLinearVelocityFromWorldPoint(contact), forward);
    const double torque = std::clamp(actions[wheel], -kCarTorqueLimit, kCarTorqueLimit);
    const double force = torque / kCarWheelRadius - kCarRollingDamping * rolling_speed;
    body->ApplyForce(static_cast<float>(force) * forward, contact, true);
  }
}

void Robot::AfterStep(const b2Body& body, double seconds, RobotSensorState* sensors) const {
  if (type_ != RobotType::kCar) return;
  // The ball rolls without slipping: its angular velocity relative to the chassis (chassis frame)
  // is z x v / r, v its centre's velocity in the chassis frame.
  const b2Vec2 velocity =
      body.GetLinearVelocityFromLocalPoint(b2Vec2(static_cast<float>(kCarBallX), 0.0f));
  const b2Vec2 local = b2MulT(body.GetTransform().q, velocity);
  const double parent[3] = {-local.y / kCarBallRadius, local.x / kCarBallRadius, 0.0};
  double* q = sensors->ball_quaternion;
  double r[9];
  QuaternionToMatrix(q, r);
  double* w = sensors->ball_angular_velocity;  // R^T parent: the ball's frame
  for (int i = 0; i < 3; ++i) w[i] = r[i] * parent[0] + r[3 + i] * parent[1] + r[6 + i] * parent[2];
  // q <- q * exp(w dt / 2): a body-frame angular velocity multiplies on the right.
  const double speed = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  if (speed == 0.0) return;
  const double half = 0.5 * speed * seconds;
  const double dq[4] = {std::cos(half), std::sin(half) * w[0] / speed,
                        std::sin(half) * w[1] / speed, std::sin(half) * w[2] / speed};
  const double next[4] = {q[0] * dq[0] - q[1] * dq[1] - q[2] * dq[2] - q[3] * dq[3],
                          q[0] * dq[1] + q[1] * dq[0] + q[2] * dq[3] - q[3] * dq[2],
                          q[0] * dq[2] - q[1] * dq[3] + q[2] * dq[0] + q[3] * dq[1],
                          q[0] * dq[3] + q[1] * dq[2] - q[2] * dq[1] + q[3] * dq[0]};
  const double norm =
      std::sqrt(next[0] * next[0] + next[1] * next[1] + next[2] * next[2] + next[3] * next[3]);
  for (int i = 0; i < 4; ++i) q[i] = next[i] / norm;
}

void Robot::WriteSensors(const b2Body& body, const RobotSensorState& sensors,
                         std::span<double> out) const {
  RLSF_CHECK(static_cast<int>(out.size()) == sensor_dim()) << out.size() << " sensor values";
  const double angle = body.GetAngle();
  const double c = std::cos(angle), s = std::sin(angle);
  const b2Vec2 v = body.GetLinearVelocity();
  double ax = 0.0, ay = 0.0;
  if (sensors.last_step_seconds > 0.0) {
    ax = (v.x - sensors.velocity_before_last_step.x) / sensors.last_step_seconds;
    ay = (v.y - sensors.velocity_before_last_step.y) / sensors.last_step_seconds;
  }
  const double values[12] = {c * ax + s * ay,
                             -s * ax + c * ay,
                             kGravity,
                             c * v.x + s * v.y,
                             -s * v.x + c * v.y,
                             0.0,
                             0.0,
                             0.0,
                             body.GetAngularVelocity(),
                             kMagneticField * s,
                             kMagneticField * c,
                             0.0};
  std::copy(values, values + 12, out.begin());
  if (type_ == RobotType::kCar) {
    QuaternionToMatrix(sensors.ball_quaternion, &out[12]);
    std::copy(sensors.ball_angular_velocity, sensors.ball_angular_velocity + 3, out.begin() + 21);
  }
}

}  // namespace rlsf::envs::box2d
