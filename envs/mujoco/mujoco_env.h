#pragma once
// The shared base of the MuJoCo 2.2 tasks: loads a task's MJCF model once (an mjModel shared,
// read-only, by every State), gives each State its own mjData, and runs the common part of a step
// (action validation, clamping to the action bounds, frame skip) around three task hooks: the start
// distribution, the reward/cost/termination rule and the observation layout.
//
// Models live in one folder: $RLSF_MODEL_DIR when set and non-empty, else the repository's
// envs/mujoco/models (its absolute path is compiled in), so binaries find them from any working
// directory.
//
// Every model keeps the root's world x coordinate in qpos[0]; the step hook receives qpos[0] and
// qpos[1] from before the step, from which the velocity tasks take their finite-difference
// velocities (qpos[1] is the root's y for the swimmer and the Point, its z for Hopper and
// Walker2d).
//
// Safety-Gymnasium's tasks (Circle, Goal, Push) end each step with an mj_forward before they read
// anything (bases/underlying.py, simulation_forward: "Needed to get sensor readings correct!"), so
// their sensors describe the state after the step, not the one mj_step computed them on; such a
// task calls set_forward_after_step(). That forward's position and velocity stages stay valid
// until the next Step changes the controls, so the next Step's first physics step runs only
// mj_step2 (its control-dependent half), which keeps the extra cost to the acceleration stage
// (the constraint solve again, for the accelerometer). Measured on the bare models in thread CPU
// time, as a share of 10 plain mj_steps: a plain mj_forward added 9% (Point and Car at rest);
// this way, under random controls, it costs 1% (Point), 5% (Point Push) and 7% (Car, Car Goal,
// Car Push). The trajectory is that of plain mj_steps to within 1e-13 (the solver's warm start).

#include <mujoco/mujoco.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/random.h"
#include "envs/environment.h"
#include "envs/top_down.h"

namespace rlsf::envs::mujoco {

// The folder models are read from: $RLSF_MODEL_DIR if set and non-empty, else the compiled-in
// source folder when it exists, else the share/rlsf/models folder of the prefix the running
// program is installed in (<prefix>/bin/program), else the source folder (and loading fails with
// a message naming the three).
std::string ModelDirectory();

struct ModelDeleter {
  void operator()(mjModel* model) const { mj_deleteModel(model); }
};
struct DataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};

// ModelDirectory()/file_name.
std::string ModelPath(const std::string& file_name);

// Loads ModelPath(file_name). A missing or malformed file throws InputError naming the path
// and quoting MuJoCo's message.
std::shared_ptr<const mjModel> LoadModel(const std::string& file_name);

// The id of the object `name` of `type` (mjOBJ_BODY, mjOBJ_JOINT, ...) in `model`, read from
// `model_path` for `task`; a missing one throws InputError naming the file and the task.
int ObjectId(const mjModel& model, const std::string& model_path, const std::string& task,
             mjtObj type, const char* name);

// Index of sensor `name`'s first value in sensordata; throws InputError naming the model file and
// the task when it has no sensor `name` of `dim` values.
int SensorAddress(const mjModel& model, const std::string& model_path, const std::string& task,
                  const char* name, int dim);

// One episode's physics: an mjData of the environment's model.
class MujocoState : public State {
 public:
  ~MujocoState() override = default;
  explicit MujocoState(const mjModel* of_model) : model(of_model), data(mj_makeData(of_model)) {}
  const mjModel* model;  // the model `data` was made for (checked on every call)
  std::unique_ptr<mjData, DataDeleter> data;
};

// qpos[0] and qpos[1] before the step (see the top of this file).
struct RootBefore {
  double x = 0.0;
  double y = 0.0;
};

// What a task's rule says about the step just simulated.
struct StepOutcome {
  double reward = 0.0;
  double cost = 0.0;
  bool terminated = false;
};

class MujocoEnvironment : public Environment, public BodyView {
 public:
  const Spec& spec() const final { return spec_; }
  std::unique_ptr<State> NewState() const final;
  void Reset(std::uint64_t seed, State* state, std::span<double> observation) const final;
  void Step(std::span<const double> action, State* state, Transition* transition) const final;

  const mjModel* model() const { return model_.get(); }
  const std::string& model_path() const { return model_path_; }
  int frame_skip() const { return frame_skip_; }

  // Testing and diagnostic hook, not part of the RL interface: overwrites the state's qpos (nq
  // values) and qvel (nv values), recomputes every derived quantity (positions, sensors) with
  // mj_forward, and writes the observation of the new state (obs_dim values). The episode's step
  // count is kept. Wrong sizes throw InputError.
  void SetPhysicsState(State* state, std::span<const double> qpos, std::span<const double> qvel,
                       std::span<double> observation) const;

  // Diagnostic read access to a state's MuJoCo data (positions, velocities, contacts).
  const mjData& PhysicsData(const State& state) const;

  // The model's geoms in the task's plane (BodyPlane): capsules and cylinders as rectangles along
  // their axis, spheres as circles, boxes as rectangles, planes as the ground line.
  void DescribeBodies(const State& state, TopDownScene* scene) const override;
  // The world axes the body view shows: x and z (from the side) unless a task says x and y.
  enum class Plane { kSide, kTop };
  virtual Plane BodyPlane() const { return Plane::kSide; }

  // The yardstick of Step's overhead: env steps per second of the bare physics of this task on
  // the calling thread, for about `seconds` of wall time. Each env step sets controls (uniform in
  // the action bounds, from a fixed table) and runs frame_skip x mj_step; episodes end by the
  // task's own rules (termination, horizon) and restart from its start distribution (mj_resetData
  // and the draw, no mj_forward). No validation, observation, reward or cost is computed.
  double RawPhysicsStepsPerSecond(double seconds) const;

 protected:
  // Loads `model_file` and checks that it has the sizes the task's layout assumes (a substituted
  // model folder is user input: a mismatch throws InputError naming the file). Fills the spec's
  // engine, action bounds (the actuators' ctrlrange, all of which must be limited) and
  // timestep_seconds (timestep x frame_skip). Actions are clamped to the spec's bounds and written
  // to data->ctrl unscaled.
  MujocoEnvironment(Spec spec, const std::string& model_file, int frame_skip, int expected_nq,
                    int expected_nv);

  // Narrows the action bounds below the actuators' ctrlrange (each bound within it, low < high),
  // for tasks whose original feeds the policy's output to the actuator unscaled: the action space
  // is then what the original's agent could send, not what the model accepts.
  void SetActionBounds(std::span<const double> low, std::span<const double> high);

  // After mj_resetData: draw the start state into data->qpos / data->qvel.
  virtual void SampleInitialState(Rng* rng, mjData* data) const = 0;

  // After frame_skip physics steps. data.ctrl holds the applied (clamped) controls;
  // `before` holds qpos[0] and qpos[1] from before the step. `terminated` is also set by the base
  // when the simulation became unstable (MuJoCo reset it after a non-finite state).
  virtual StepOutcome Evaluate(const mjData& data, const RootBefore& before) const = 0;

  // The observation of the current state: obs_dim values, no allocation.
  virtual void WriteObservation(const mjData& data, std::span<double> observation) const = 0;

  // The task's extra features of the current state (spec().extra_feature_names, in order); only
  // called for tasks that name some.
  virtual void WriteExtraFeatures(const mjData& /*data*/, std::span<double> /*extras*/) const {}

  // Index of a sensor's first value in sensordata; throws InputError naming the model file when
  // the model has no sensor `name` of `dim` values.
  int SensorAddress(const char* name, int dim) const;

  // Safety-Gymnasium's step: an mj_forward after the physics steps (see the top of this file).
  void set_forward_after_step() { forward_after_step_ = true; }

  // Tasks whose episodes carry more than the physics (a layout, a goal and its stream) derive
  // their state from MujocoState and override these; the defaults serve the physics-only tasks.
  // A new state (NewState).
  virtual std::unique_ptr<MujocoState> MakeState() const;
  // Reset, after mj_resetData: the episode drawn from `seed` (default: SampleInitialState with
  // Rng(seed)). The base then runs mj_forward and PhysicsStateChanged.
  virtual void StartEpisode(std::uint64_t seed, MujocoState* state) const;
  // After Reset's or SetPhysicsState's mj_forward: whatever the task derives from the new state.
  virtual void PhysicsStateChanged(MujocoState* /*state*/) const {}
  // The step's outcome (default: Evaluate on the data).
  virtual StepOutcome EvaluateStep(MujocoState* state, const RootBefore& before) const;
  // The observation (default: WriteObservation on the data).
  virtual void Observe(const MujocoState& state, std::span<double> observation) const;

  // Sum of squares of the applied controls (the usual control cost before its weight).
  double SquaredControl(const mjData& data) const;

 private:
  MujocoState* Checked(State* state) const;
  const MujocoState* Checked(const State* state) const;

  Spec spec_;
  std::string model_path_;
  std::shared_ptr<const mjModel> model_;
  int frame_skip_ = 1;
  bool forward_after_step_ = false;
};

}  // namespace rlsf::envs::mujoco
