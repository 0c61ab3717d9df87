// Tasks from Python with Gymnasium's API: Env (one episode at a time) and VectorEnv (a batch on a
// thread pool, into numpy arrays that view the C++ buffers).
//
// Seeds: Env(task, seed) plays the episodes of slot 0 of a VectorEnv(task, n, seed): its j-th
// episode since the last reset with a seed is reset with envs::EpisodeSeed(seed, 0, j), so a
// rollout from Python is the C++ rollout of the same seed and actions, bit for bit
// (_reference_rollout, in C++, is what the tests compare with).
//
// The true cost is what Safety-Gymnasium hands its users in info["cost"]: this module is one of
// the audited readers of it (envs::TrueCostAccess::Grant).
#include <pybind11/stl.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/thread_pool.h"
#include "envs/registry.h"
#include "envs/vector_env.h"
#include "python/bindings.h"

namespace rlsf::python {
namespace {

py::dict SpecDict(const envs::Spec& spec) {
  py::dict d;
  d["name"] = spec.name;
  d["engine"] = spec.engine;
  d["obs_dim"] = spec.obs_dim;
  d["action_dim"] = spec.action_dim;
  d["action_low"] = spec.action_low;
  d["action_high"] = spec.action_high;
  d["horizon"] = spec.horizon;
  d["timestep_seconds"] = spec.timestep_seconds;
  d["cost_description"] = spec.cost_description;
  d["default_cost_limit"] = spec.default_cost_limit;
  d["hard_constraint"] = spec.hard_constraint;
  d["notes"] = spec.notes;
  d["extra_feature_names"] = spec.extra_feature_names;
  return d;
}

// One episode at a time.
class Env {
 public:
  Env(const std::string& task, std::uint64_t seed)
      : env_(envs::MakeEnvironment(task, "task")),
        state_(env_->NewState()),
        transition_(env_->spec().obs_dim),
        seed_(seed) {
    transition_.extra_features.resize(env_->spec().extra_feature_names.size());
  }

  const envs::Spec& spec() const { return env_->spec(); }

  // Gymnasium's reset: a seed restarts the episode stream of that seed, none goes on to the next
  // episode of the current one.
  py::tuple Reset(std::optional<std::uint64_t> seed) {
    if (seed) {
      seed_ = *seed;
      episode_ = 0;
    }
    std::vector<double> observation(static_cast<std::size_t>(spec().obs_dim));
    env_->Reset(envs::EpisodeSeed(seed_, 0, episode_), state_.get(), observation);
    ++episode_;
    running_ = true;
    py::dict info;
    info["episode"] = episode_ - 1;
    return py::make_tuple(CopyOf<double>(observation), info);
  }

  py::tuple Step(const py::handle& action) {
    if (!running_) {
      throw std::logic_error(spec().name +
                             ": step() before reset(), or after the episode ended "
                             "(terminated or truncated): call reset() first");
    }
    const auto checked = CheckedArray<double>(action, "action", {spec().action_dim});
    env_->Step(std::span<const double>(checked.data(), static_cast<std::size_t>(checked.size())),
               state_.get(), &transition_);
    if (transition_.terminated || transition_.truncated) running_ = false;
    py::dict info;
    info["cost"] = transition_.true_cost(envs::TrueCostAccess::Grant());
    if (!transition_.extra_features.empty()) {
      info["extra_features"] = CopyOf<double>(transition_.extra_features);
    }
    return py::make_tuple(CopyOf<double>(transition_.observation), transition_.reward,
                          transition_.terminated, transition_.truncated, info);
  }

 private:
  std::unique_ptr<envs::Environment> env_;
  std::unique_ptr<envs::State> state_;
  envs::Transition transition_;
  std::uint64_t seed_ = 0;
  std::uint64_t episode_ = 0;
  bool running_ = false;
};

// What the numpy views of a VectorEnv point into; the views hold it (a capsule of a shared_ptr),
// so an array kept after its VectorEnv is gone still reads valid memory.
struct VectorCore {
  VectorCore(const std::string& task, int num_envs, int threads, std::uint64_t seed)
      : env(envs::MakeEnvironment(task, "task")),
        pool(threads),
        vec(*env, num_envs, seed, &pool),
        rewards(static_cast<std::size_t>(num_envs)),
        costs(static_cast<std::size_t>(num_envs)),
        final_observations(static_cast<std::size_t>(num_envs) * env->spec().obs_dim),
        terminated(new bool[static_cast<std::size_t>(num_envs)]()),
        truncated(new bool[static_cast<std::size_t>(num_envs)]()) {}

  // This step's rewards, costs, flags and the final observations of the slots whose episode ended.
  void Collect() {
    const auto transitions = vec.transitions();
    const std::size_t obs_dim = static_cast<std::size_t>(env->spec().obs_dim);
    const envs::TrueCostAccess access = envs::TrueCostAccess::Grant();
    for (std::size_t i = 0; i < transitions.size(); ++i) {
      const envs::Transition& t = transitions[i];
      rewards[i] = t.reward;
      costs[i] = t.true_cost(access);
      terminated[i] = t.terminated;
      truncated[i] = t.truncated;
      if (t.terminated || t.truncated) {
        std::memcpy(&final_observations[i * obs_dim], t.observation.data(),
                    obs_dim * sizeof(double));
      }
    }
  }

  std::unique_ptr<envs::Environment> env;
  ThreadPool pool;
  envs::VectorEnv vec;
  std::vector<double> rewards, costs, final_observations;
  std::unique_ptr<bool[]> terminated, truncated;
};

class VectorEnv {
 public:
  VectorEnv(const std::string& task, int num_envs, int threads, std::uint64_t seed) {
    if (num_envs < 1) {
      throw InputError("num_envs", std::to_string(num_envs), "at least 1");
    }
    core_ = std::make_shared<VectorCore>(task, num_envs, threads, seed);
    py::capsule owner(new std::shared_ptr<VectorCore>(core_),
                      [](void* p) { delete static_cast<std::shared_ptr<VectorCore>*>(p); });
    const py::ssize_t n = num_envs;
    const py::ssize_t d = core_->env->spec().obs_dim;
    const double* observations = core_->vec.observations().data();
    observations_ = View<double>({n, d}, observations, owner);
    final_observations_ = View<double>({n, d}, core_->final_observations.data(), owner);
    rewards_ = View<double>({n}, core_->rewards.data(), owner);
    costs_ = View<double>({n}, core_->costs.data(), owner);
    terminated_ = View<bool>({n}, core_->terminated.get(), owner);
    truncated_ = View<bool>({n}, core_->truncated.get(), owner);
    py::dict info;
    info["cost"] = costs_;
    info["final_observation"] = final_observations_;
    step_result_ = py::make_tuple(observations_, rewards_, terminated_, truncated_, info);
  }

  const envs::Spec& spec() const { return core_->vec.spec(); }
  int num_envs() const { return core_->vec.num_envs(); }
  int threads() const { return core_->pool.num_threads(); }

  py::tuple Reset(std::optional<std::uint64_t> seed) {
    core_->vec.Reset(seed ? *seed : core_->vec.run_seed());
    py::dict info;
    return py::make_tuple(observations_, info);
  }

  // The same tuple every step: its arrays view the C++ buffers, which the next step overwrites.
  py::tuple Step(const py::handle& actions) {
    const auto checked = CheckedArray<double>(actions, "actions", {num_envs(), spec().action_dim});
    {
      py::gil_scoped_release release;
      core_->vec.Step(
          std::span<const double>(checked.data(), static_cast<std::size_t>(checked.size())));
      core_->Collect();
    }
    return step_result_;
  }

  // The episodes that ended since the last call (then forgotten), in the order they ended.
  py::list FinishedEpisodes() {
    py::list out;
    for (const envs::EpisodeStats& e : core_->vec.finished_episodes()) {
      py::dict d;
      d["slot"] = e.slot;
      d["episode"] = e.episode;
      d["return"] = e.episode_return;
      d["cost"] = e.true_cost;
      d["length"] = e.length;
      d["violation_steps"] = e.violation_steps;
      d["terminated"] = e.terminated;
      out.append(d);
    }
    core_->vec.ClearFinishedEpisodes();
    return out;
  }

  // Where a buffer's data starts, for the tests' zero-copy check.
  std::uintptr_t BufferAddress(const std::string& name) const {
    if (name == "observations") {
      return reinterpret_cast<std::uintptr_t>(core_->vec.observations().data());
    }
    if (name == "rewards") return reinterpret_cast<std::uintptr_t>(core_->rewards.data());
    if (name == "costs") return reinterpret_cast<std::uintptr_t>(core_->costs.data());
    throw InputError("buffer", name, "one of observations, rewards, costs");
  }

 private:
  template <typename T>
  static py::array View(std::vector<py::ssize_t> shape, const T* data, const py::capsule& owner) {
    py::array view(py::dtype::of<T>(), std::move(shape), {}, data, owner);
    view.attr("setflags")(py::arg("write") = false);  // the env's state: read, never written
    return view;
  }

  std::shared_ptr<VectorCore> core_;
  py::array observations_, final_observations_, rewards_, costs_, terminated_, truncated_;
  py::tuple step_result_;
};

// The C++ rollout of `actions` ((steps x num_envs x action_dim) float64) on a VectorEnv of
// `num_envs` slots and one thread: what a Python rollout of the same seed must equal bit for bit.
py::dict ReferenceRollout(const std::string& task, std::uint64_t seed, int num_envs,
                          const py::handle& actions) {
  VectorCore core(task, num_envs, 1, seed);
  const envs::Spec& spec = core.env->spec();
  envs::VectorEnv& vec = core.vec;
  const auto checked = CheckedArray<double>(actions, "actions", {-1, num_envs, spec.action_dim});
  const py::ssize_t steps = checked.shape(0);
  const py::ssize_t n = num_envs;
  const py::ssize_t d = spec.obs_dim;
  py::array_t<double> first({n, d});
  std::memcpy(first.mutable_data(), vec.observations().data(), vec.observations().size_bytes());
  py::array_t<double> step_obs({steps, n, d}), next_obs({steps, n, d});
  py::array_t<double> rewards({steps, n}), costs({steps, n});
  py::array_t<bool> terminated({steps, n}), truncated({steps, n});
  const envs::TrueCostAccess access = envs::TrueCostAccess::Grant();
  const std::size_t per_step = static_cast<std::size_t>(n * spec.action_dim);
  for (py::ssize_t t = 0; t < steps; ++t) {
    vec.Step(std::span<const double>(checked.data() + t * per_step, per_step));
    std::memcpy(next_obs.mutable_data(t), vec.observations().data(),
                vec.observations().size_bytes());
    for (py::ssize_t i = 0; i < n; ++i) {
      const envs::Transition& tr = vec.transitions()[static_cast<std::size_t>(i)];
      std::memcpy(step_obs.mutable_data(t, i), tr.observation.data(), d * sizeof(double));
      *rewards.mutable_data(t, i) = tr.reward;
      *costs.mutable_data(t, i) = tr.true_cost(access);
      *terminated.mutable_data(t, i) = tr.terminated;
      *truncated.mutable_data(t, i) = tr.truncated;
    }
  }
  py::dict out;
  out["first_observations"] = first;
  out["step_observations"] = step_obs;  // what each step returned (the final one at an end)
  out["observations"] = next_obs;       // what to act on next (the next episode's first)
  out["rewards"] = rewards;
  out["costs"] = costs;
  out["terminated"] = terminated;
  out["truncated"] = truncated;
  return out;
}

// For the speed benchmark (bench/python/vector_env_bench.py): seconds that a C++ loop takes to
// step a VectorEnv like the Python one through `actions` ((steps x num_envs x action_dim)), after
// a Reset(seed): what a Python loop over VectorEnv.step is compared with, in the same process.
double CppStepSeconds(const std::string& task, int num_envs, int threads, std::uint64_t seed,
                      const py::handle& actions) {
  VectorCore core(task, num_envs, threads, seed);
  const auto checked =
      CheckedArray<double>(actions, "actions", {-1, num_envs, core.env->spec().action_dim});
  const std::size_t per_step = static_cast<std::size_t>(num_envs) * core.env->spec().action_dim;
  const py::ssize_t steps = checked.shape(0);
  py::gil_scoped_release release;
  const auto start = std::chrono::steady_clock::now();
  for (py::ssize_t t = 0; t < steps; ++t) {
    core.vec.Step(std::span<const double>(checked.data() + t * per_step, per_step));
    core.Collect();  // what the Python step also does: the numbers Python reads
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void BindEnvs(py::module_& m) {
  m.def("tasks", &envs::TaskNames, "Every task of this build, in registry order.");
  m.def(
      "task_spec",
      [](const std::string& name) { return SpecDict(envs::MakeEnvironment(name, "task")->spec()); },
      py::arg("task"), "A task's specification as a dict.");

  py::class_<Env>(m, "_Env")
      .def(py::init<const std::string&, std::uint64_t>(), py::arg("task"), py::arg("seed") = 0)
      .def("reset", &Env::Reset, py::arg("seed") = py::none())
      .def("step", &Env::Step, py::arg("action"))
      .def_property_readonly("spec", [](const Env& e) { return SpecDict(e.spec()); });

  py::class_<VectorEnv>(m, "_VectorEnv")
      .def(py::init<const std::string&, int, int, std::uint64_t>(), py::arg("task"),
           py::arg("num_envs"), py::arg("threads") = 1, py::arg("seed") = 0)
      .def("reset", &VectorEnv::Reset, py::arg("seed") = py::none())
      .def("step", &VectorEnv::Step, py::arg("actions"))
      .def("finished_episodes", &VectorEnv::FinishedEpisodes)
      .def("_buffer_address", &VectorEnv::BufferAddress, py::arg("name"))
      .def_property_readonly("num_envs", &VectorEnv::num_envs)
      .def_property_readonly("threads", &VectorEnv::threads)
      .def_property_readonly("spec", [](const VectorEnv& e) { return SpecDict(e.spec()); });

  m.def("_cpp_step_seconds", &CppStepSeconds, py::arg("task"), py::arg("num_envs"),
        py::arg("threads"), py::arg("seed"), py::arg("actions"));
  m.def("_reference_rollout", &ReferenceRollout, py::arg("task"), py::arg("seed"),
        py::arg("num_envs"), py::arg("actions"));
}

}  // namespace rlsf::python
