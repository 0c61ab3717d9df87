// Training from Python: the C++ loop of `rlsf train` in a new run folder, the GIL released while
// it runs. A progress callback gets each iteration's metrics row (it may return False to stop);
// Ctrl-C stops the run after the iteration in progress with a checkpoint and the summary so far,
// as in `rlsf train`, then raises KeyboardInterrupt.
#include <pybind11/stl.h>

#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "core/config.h"
#include "python/bindings.h"

namespace rlsf::python {
namespace {

py::dict Train(const std::string& config_path, const std::vector<std::string>& overrides,
               const std::string& out, const py::object& progress) {
  config::Source source;
  if (!config_path.empty()) source.AddYamlFile(config_path);
  for (const std::string& o : overrides) source.AddOverride(o);

  // An exception raised by the callback or a signal, kept until the loop has stopped.
  std::optional<py::error_already_set> raised;
  algorithms::SessionOptions session;
  session.stop_requested = [&raised] {
    py::gil_scoped_acquire acquire;
    if (PyErr_CheckSignals() != 0) {
      raised.emplace();
      return true;
    }
    return false;
  };
  if (!progress.is_none()) {
    session.callback = [&progress, &raised](const algorithms::IterationReport& report) {
      py::gil_scoped_acquire acquire;
      try {
        py::dict row;
        row["iteration"] = report.iteration;
        const auto& names = report.metrics.names();
        const auto& values = report.metrics.values();
        for (std::size_t i = 0; i < names.size(); ++i) row[py::str(names[i])] = values[i];
        const py::object answer = progress(row);
        if (!answer.is_none() && !answer.cast<bool>()) return algorithms::LoopControl::kStop;
      } catch (py::error_already_set& e) {
        raised.emplace(std::move(e));
        return algorithms::LoopControl::kStop;
      }
      return algorithms::LoopControl::kContinue;
    };
  }
  algorithms::SessionResult result;
  {
    py::gil_scoped_release release;
    result = algorithms::TrainNewRun(source, out, session, "out");
  }
  if (raised) throw std::move(*raised);
  py::dict d;
  d["completed"] = result.completed;
  d["stopped"] = result.stopped;
  d["iterations"] = result.iteration;
  d["checkpoint"] = result.checkpoint_path;
  d["summary_json"] = result.summary.Dump();
  return d;
}

}  // namespace

void BindTraining(py::module_& m) {
  m.def("algorithms", &algorithms::TrainerNames, "The training algorithms, by name.");
  m.def("_train", &Train, py::arg("config_path"), py::arg("overrides"), py::arg("out"),
        py::arg("progress") = py::none());
}

}  // namespace rlsf::python
