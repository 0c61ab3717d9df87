#include "envs/mujoco/mujoco_env.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "core/timer.h"

#ifndef RLSF_MUJOCO_MODEL_DIR
#error "RLSF_MUJOCO_MODEL_DIR (the absolute path of envs/mujoco/models) must be defined"
#endif

namespace rlsf::envs::mujoco {
namespace {

// MuJoCo 2.2's XML compiler keeps global state (the last loaded model); loading is rare, so
// serialise it.
std::mutex& LoadMutex() {
  static std::mutex mutex;
  return mutex;
}

// MuJoCo's messages span lines; the CLI prints ours on one.
std::string OneLine(const std::string& text) {
  std::string line;
  for (char c : text) {
    if (c == '\n' || c == '\r') {
      if (!line.empty() && line.back() != ' ') line += ' ';
    } else {
      line += c;
    }
  }
  while (!line.empty() && line.back() == ' ') line.pop_back();
  return line;
}

std::shared_ptr<const mjModel> LoadModelFile(const std::string& path) {
  char error[1024] = "";
  mjModel* model = nullptr;
  {
    std::lock_guard<std::mutex> lock(LoadMutex());
    model = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  }
  if (model == nullptr) {
    const std::string message = error[0] != '\0' ? OneLine(error) : "(no message)";
    throw InputError(
        "MuJoCo model file", path,
        "a readable MJCF model (models are read from $RLSF_MODEL_DIR, else " +
            std::string(RLSF_MUJOCO_MODEL_DIR) +
            ", else <prefix>/share/rlsf/models of an installed rlsf); MuJoCo: " + message);
  }
  return std::shared_ptr<const mjModel>(model, ModelDeleter());
}

}  // namespace

std::string ModelDirectory() {
  const char* overridden = std::getenv("RLSF_MODEL_DIR");
  if (overridden != nullptr && overridden[0] != '\0') return overridden;
  std::error_code error;
  if (std::filesystem::is_directory(RLSF_MUJOCO_MODEL_DIR, error)) return RLSF_MUJOCO_MODEL_DIR;
  // An installed tree without its source folder: <prefix>/bin/<program> reads
  // <prefix>/share/rlsf/models (cmake --install puts them there).
  const std::filesystem::path program = std::filesystem::read_symlink("/proc/self/exe", error);
  if (!error) {
    const std::filesystem::path installed =
        program.parent_path().parent_path() / "share" / "rlsf" / "models";
    if (std::filesystem::is_directory(installed, error)) return installed.string();
  }
  return RLSF_MUJOCO_MODEL_DIR;
}

std::string ModelPath(const std::string& file_name) {
  return (std::filesystem::path(ModelDirectory()) / file_name).string();
}

std::shared_ptr<const mjModel> LoadModel(const std::string& file_name) {
  return LoadModelFile(ModelPath(file_name));
}

MujocoEnvironment::MujocoEnvironment(Spec spec, const std::string& model_file, int frame_skip,
                                     int expected_nq, int expected_nv)
    : spec_(std::move(spec)), frame_skip_(frame_skip) {
  RLSF_CHECK(frame_skip_ >= 1) << spec_.name << ": frame_skip " << frame_skip_;
  model_path_ = ModelPath(model_file);
  model_ = LoadModelFile(model_path_);
  const mjModel* m = model_.get();
  const auto require = [&](bool ok, const std::string& what, int got, int expected) {
    if (!ok) {
      throw InputError("MuJoCo model file " + model_path_ + ": " + what, std::to_string(got),
                       std::to_string(expected) + " (the layout task " + spec_.name + " reads)");
    }
  };
  require(m->nq == expected_nq, "nq", m->nq, expected_nq);
  require(m->nv == expected_nv, "nv", m->nv, expected_nv);
  require(m->nu == spec_.action_dim, "actuators", m->nu, spec_.action_dim);
  spec_.engine = "mujoco";
  spec_.action_low.assign(static_cast<std::size_t>(m->nu), 0.0);
  spec_.action_high.assign(static_cast<std::size_t>(m->nu), 0.0);
  for (int i = 0; i < m->nu; ++i) {
    const double low = m->actuator_ctrlrange[2 * i];
    const double high = m->actuator_ctrlrange[2 * i + 1];
    if (!m->actuator_ctrllimited[i] || !(low < high)) {
      throw InputError("MuJoCo model file " + model_path_ + ": actuator " + std::to_string(i),
                       "ctrlrange " + FormatValue(low) + " " + FormatValue(high),
                       "a limited ctrlrange (low < high)");
    }
    spec_.action_low[static_cast<std::size_t>(i)] = low;
    spec_.action_high[static_cast<std::size_t>(i)] = high;
  }
  spec_.timestep_seconds = m->opt.timestep * frame_skip_;
}

void MujocoEnvironment::SetActionBounds(std::span<const double> low, std::span<const double> high) {
  const mjModel* m = model_.get();
  RLSF_CHECK(static_cast<int>(low.size()) == m->nu && static_cast<int>(high.size()) == m->nu)
      << spec_.name << ": " << low.size() << " and " << high.size() << " action bounds for "
      << m->nu << " actuators";
  for (int i = 0; i < m->nu; ++i) {
    const auto j = static_cast<std::size_t>(i);
    RLSF_CHECK(m->actuator_ctrlrange[2 * i] <= low[j] && low[j] < high[j] &&
               high[j] <= m->actuator_ctrlrange[2 * i + 1])
        << spec_.name << ": action bounds [" << low[j] << ", " << high[j]
        << "] outside ctrlrange of actuator " << i;
  }
  spec_.action_low.assign(low.begin(), low.end());
  spec_.action_high.assign(high.begin(), high.end());
}

std::unique_ptr<MujocoState> MujocoEnvironment::MakeState() const {
  return std::make_unique<MujocoState>(model_.get());
}

std::unique_ptr<State> MujocoEnvironment::NewState() const {
  std::unique_ptr<MujocoState> state = MakeState();
  RLSF_CHECK(state != nullptr && state->model == model_.get() && state->data != nullptr)
      << spec_.name << ": MakeState gave no state of this model (or mj_makeData failed)";
  return state;
}

void MujocoEnvironment::StartEpisode(std::uint64_t seed, MujocoState* state) const {
  Rng rng(seed);
  SampleInitialState(&rng, state->data.get());
}

StepOutcome MujocoEnvironment::EvaluateStep(MujocoState* state, const RootBefore& before) const {
  return Evaluate(*state->data, before);
}

void MujocoEnvironment::Observe(const MujocoState& state, std::span<double> observation) const {
  WriteObservation(*state.data, observation);
}

MujocoState* MujocoEnvironment::Checked(State* state) const {
  RLSF_CHECK(state != nullptr) << spec_.name << ": null state";
  auto* mujoco_state = dynamic_cast<MujocoState*>(state);
  RLSF_CHECK(mujoco_state != nullptr && mujoco_state->model == model_.get())
      << spec_.name << ": the state was not made by this environment's NewState()";
  return mujoco_state;
}

const MujocoState* MujocoEnvironment::Checked(const State* state) const {
  return Checked(const_cast<State*>(state));
}

void MujocoEnvironment::Reset(std::uint64_t seed, State* state,
                              std::span<double> observation) const {
  MujocoState* s = Checked(state);
  RLSF_CHECK(static_cast<int>(observation.size()) == spec_.obs_dim)
      << spec_.name << ": observation buffer of " << observation.size() << " values, expected "
      << spec_.obs_dim;
  mjData* d = s->data.get();
  mj_resetData(model_.get(), d);
  StartEpisode(seed, s);
  mj_forward(model_.get(), d);
  s->steps = 0;
  PhysicsStateChanged(s);
  Observe(*s, observation);
}

void MujocoEnvironment::Step(std::span<const double> action, State* state,
                             Transition* transition) const {
  MujocoState* s = Checked(state);
  RLSF_CHECK(transition != nullptr) << spec_.name << ": null transition";
  const int action_dim = spec_.action_dim;
  ValidateAction(spec_, action);
  const mjModel* m = model_.get();
  mjData* d = s->data.get();
  for (int i = 0; i < action_dim; ++i) {
    const auto j = static_cast<std::size_t>(i);
    d->ctrl[i] = std::clamp(action[j], spec_.action_low[j], spec_.action_high[j]);
  }
  const RootBefore before{d->qpos[0], m->nq > 1 ? d->qpos[1] : 0.0};
  int k = 0;
  if (forward_after_step_) {
    // Reset, SetPhysicsState or the previous Step ended with mj_forward, and only the controls
    // changed since: mj_step1's stages would compute the same again.
    mj_step2(m, d);
    k = 1;
  }
  for (; k < frame_skip_; ++k) mj_step(m, d);
  if (forward_after_step_) mj_forward(m, d);
  ++s->steps;

  StepOutcome outcome = EvaluateStep(s, before);
  // MuJoCo resets the data after a non-finite position, velocity or acceleration (and counts it);
  // the episode cannot continue from there. mj_resetData in Reset clears the counters.
  if (d->warning[mjWARN_BADQPOS].number > 0 || d->warning[mjWARN_BADQVEL].number > 0 ||
      d->warning[mjWARN_BADQACC].number > 0) {
    outcome.terminated = true;
  }
  if (static_cast<int>(transition->observation.size()) != spec_.obs_dim) {
    transition->observation.resize(static_cast<std::size_t>(spec_.obs_dim));
  }
  Observe(*s, transition->observation);
  if (!spec_.extra_feature_names.empty()) {
    transition->extra_features.resize(spec_.extra_feature_names.size());
    WriteExtraFeatures(*d, transition->extra_features);
  }
  transition->reward = outcome.reward;
  transition->set_true_cost(outcome.cost);
  transition->terminated = outcome.terminated;
  transition->truncated = !outcome.terminated && s->steps >= spec_.horizon;
}

void MujocoEnvironment::SetPhysicsState(State* state, std::span<const double> qpos,
                                        std::span<const double> qvel,
                                        std::span<double> observation) const {
  MujocoState* s = Checked(state);
  const mjModel* m = model_.get();
  if (static_cast<int>(qpos.size()) != m->nq) {
    throw InputError(spec_.name + " qpos", std::to_string(qpos.size()) + " values",
                     std::to_string(m->nq) + " values (nq)");
  }
  if (static_cast<int>(qvel.size()) != m->nv) {
    throw InputError(spec_.name + " qvel", std::to_string(qvel.size()) + " values",
                     std::to_string(m->nv) + " values (nv)");
  }
  RLSF_CHECK(static_cast<int>(observation.size()) == spec_.obs_dim)
      << spec_.name << ": observation buffer of " << observation.size() << " values, expected "
      << spec_.obs_dim;
  mjData* d = s->data.get();
  std::copy(qpos.begin(), qpos.end(), d->qpos);
  std::copy(qvel.begin(), qvel.end(), d->qvel);
  mj_forward(m, d);
  PhysicsStateChanged(s);
  Observe(*s, observation);
}

const mjData& MujocoEnvironment::PhysicsData(const State& state) const {
  return *Checked(&state)->data;
}

void MujocoEnvironment::DescribeBodies(const State& state, TopDownScene* scene) const {
  const mjData& d = PhysicsData(state);
  const mjModel* m = model_.get();
  const int v = BodyPlane() == Plane::kSide ? 2 : 1;  // the world axis drawn upwards
  scene->shapes.clear();
  double min_u = 1e300, max_u = -1e300, min_v = 1e300, max_v = -1e300;
  const auto extend = [&](double u, double w, double reach) {
    min_u = std::min(min_u, u - reach);
    max_u = std::max(max_u, u + reach);
    min_v = std::min(min_v, w - reach);
    max_v = std::max(max_v, w + reach);
  };
  bool has_ground = false;
  double ground = 0.0;
  for (int g = 0; g < m->ngeom; ++g) {
    const double* p = d.geom_xpos + 3 * g;
    const double* r = d.geom_xmat + 9 * g;  // row-major: column k is the geom's k-th axis
    const double* size = m->geom_size + 3 * g;
    SceneShape shape;
    shape.kind = SceneKind::kBody;
    shape.id = 1000 + g;
    shape.x = p[0];
    shape.y = p[v];
    switch (m->geom_type[g]) {
      case mjGEOM_PLANE:
        if (BodyPlane() == Plane::kSide) {
          has_ground = true;
          ground = p[2];
        }
        continue;
      case mjGEOM_SPHERE:
        shape.form = SceneForm::kCircle;
        shape.radius = size[0];
        break;
      case mjGEOM_CAPSULE:
      case mjGEOM_CYLINDER: {
        // Along the geom's z axis, projected: half its length plus the radius for a capsule.
        const double au = r[2], av = r[3 * v + 2];
        shape.form = SceneForm::kRectangle;
        shape.angle = std::atan2(av, au);
        shape.half_length =
            size[1] * std::hypot(au, av) + (m->geom_type[g] == mjGEOM_CAPSULE ? size[0] : 0.0);
        shape.half_width = size[0];
        break;
      }
      case mjGEOM_BOX:
        shape.form = SceneForm::kRectangle;
        shape.angle = std::atan2(r[3 * v], r[0]);
        shape.half_length = size[0];
        shape.half_width = BodyPlane() == Plane::kSide ? size[2] : size[1];
        break;
      default:  // ellipsoids, meshes: their bounding sphere
        shape.form = SceneForm::kCircle;
        shape.radius = m->geom_rbound[g];
        break;
    }
    extend(shape.x, shape.y, std::max({shape.radius, shape.half_length, shape.half_width}));
    scene->shapes.push_back(shape);
  }
  if (scene->shapes.empty()) extend(0.0, 0.0, 1.0);
  // A square region around the bodies (at least 1 m a side), the ground inside it.
  const double half = 0.5 * std::max({max_u - min_u, max_v - min_v, 1.0}) + 0.1;
  const double cu = 0.5 * (min_u + max_u), cv = 0.5 * (min_v + max_v);
  scene->min_x = cu - half;
  scene->max_x = cu + half;
  scene->min_y = cv - half;
  scene->max_y = cv + half;
  if (has_ground) {
    scene->min_y = std::min(scene->min_y, ground - 0.1);
    SceneShape line;
    line.kind = SceneKind::kGround;
    line.form = SceneForm::kSegment;
    line.id = 999;
    line.x = scene->min_x;
    line.x2 = scene->max_x;
    line.y = line.y2 = ground;
    scene->shapes.insert(scene->shapes.begin(), line);
  }
  // The root body (body 1, the first below the world).
  const int root = m->nbody > 1 ? 1 : 0;
  scene->robot_x = d.xpos[3 * root];
  scene->robot_y = d.xpos[3 * root + v];
  scene->robot_heading = 0.0;
  scene->robot_radius = 0.0;  // the bodies are the picture: no outline
  scene->robot_half_length = scene->robot_half_width = 0.0;
}

double MujocoEnvironment::RawPhysicsStepsPerSecond(double seconds) const {
  if (!(seconds > 0.0)) throw InputError("seconds", FormatValue(seconds), "a positive duration");
  const mjModel* m = model_.get();
  const int nu = m->nu;
  constexpr int kControlRows = 1024;
  std::vector<double> controls(static_cast<std::size_t>(kControlRows * nu));
  Rng control_rng(0, "raw_physics_controls");
  for (int row = 0; row < kControlRows; ++row) {
    for (int i = 0; i < nu; ++i) {
      const auto j = static_cast<std::size_t>(i);
      controls[static_cast<std::size_t>(row * nu + i)] =
          control_rng.Uniform(spec_.action_low[j], spec_.action_high[j]);
    }
  }
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(m));
  RLSF_CHECK(data != nullptr) << spec_.name << ": mj_makeData failed";
  mjData* d = data.get();
  std::uint64_t episode = 0;
  const auto restart = [&]() {
    mj_resetData(m, d);
    Rng rng(0, "raw_physics_start", episode++);
    SampleInitialState(&rng, d);
  };
  restart();

  constexpr int kStepsBetweenClockReads = 64;
  long long env_steps = 0;
  int episode_steps = 0;
  const Stopwatch stopwatch;
  double elapsed = 0.0;
  do {
    for (int i = 0; i < kStepsBetweenClockReads; ++i) {
      const double* row = &controls[static_cast<std::size_t>((env_steps + i) % kControlRows * nu)];
      std::copy(row, row + nu, d->ctrl);
      const RootBefore before{d->qpos[0], m->nq > 1 ? d->qpos[1] : 0.0};
      for (int k = 0; k < frame_skip_; ++k) mj_step(m, d);
      if (++episode_steps >= spec_.horizon || Evaluate(*d, before).terminated) {
        restart();
        episode_steps = 0;
      }
    }
    env_steps += kStepsBetweenClockReads;
    elapsed = stopwatch.ElapsedSeconds();
  } while (elapsed < seconds);
  return static_cast<double>(env_steps) / elapsed;
}

int ObjectId(const mjModel& model, const std::string& model_path, const std::string& task,
             mjtObj type, const char* name) {
  const int id = mj_name2id(&model, type, name);
  if (id < 0) {
    const char* kind = mju_type2Str(type);
    throw InputError("MuJoCo model file " + model_path + ": " + (kind ? kind : "object") + " '" +
                         std::string(name) + "'",
                     "missing", "present (task " + task + " reads it)");
  }
  return id;
}

int SensorAddress(const mjModel& model, const std::string& model_path, const std::string& task,
                  const char* name, int dim) {
  const int id = mj_name2id(&model, mjOBJ_SENSOR, name);
  if (id < 0 || model.sensor_dim[id] != dim) {
    throw InputError("MuJoCo model file " + model_path + ": sensor '" + std::string(name) + "'",
                     id < 0 ? "missing" : std::to_string(model.sensor_dim[id]) + " values",
                     std::to_string(dim) + " values (the observation of " + task + ")");
  }
  return model.sensor_adr[id];
}

int MujocoEnvironment::SensorAddress(const char* name, int dim) const {
  return mujoco::SensorAddress(*model_, model_path_, spec_.name, name, dim);
}

double MujocoEnvironment::SquaredControl(const mjData& data) const {
  double sum = 0.0;
  for (int i = 0; i < spec_.action_dim; ++i) sum += data.ctrl[i] * data.ctrl[i];
  return sum;
}

}  // namespace rlsf::envs::mujoco
