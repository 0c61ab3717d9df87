// Cost learning from Python: a feedback set from numpy arrays, a fit with any solver backend by
// name (the GIL released while it runs), predictions on numpy arrays, models on disk in the same
// file format as `rlsf fit-cost` writes.
#include <pybind11/stl.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/error.h"
#include "cost_learning/feedback.h"
#include "cost_learning/fitter.h"
#include "cost_learning/losses.h"
#include "cost_learning/model_file.h"
#include "cost_learning/selectors.h"
#include "python/bindings.h"
#include "solvers/minimizer.h"

namespace rlsf::python {
namespace {

using cost_learning::CostModel;
using cost_learning::FeedbackSet;

py::object Number(double value) {
  return std::isfinite(value) ? py::object(py::float_(value)) : py::object(py::none());
}

py::dict SummaryDict(const solvers::Summary& summary) {
  py::dict d;
  d["backend"] = summary.backend;
  d["termination"] = solvers::TerminationTypeName(summary.termination);
  d["message"] = summary.message;
  d["iterations"] = summary.iterations;
  d["evaluations"] = summary.evaluations;
  d["initial_objective"] = Number(summary.initial_objective);
  d["final_objective"] = Number(summary.final_objective);
  d["wall_seconds"] = summary.wall_seconds;
  d["report"] = summary.BriefReport();
  return d;
}

void AddSegment(FeedbackSet& feedback, const py::handle& features, bool unsafe,
                const py::handle& true_costs) {
  const auto rows = CheckedArray<float>(features, "features", {-1, feedback.dimension()});
  if (rows.shape(0) == 0) throw InputError("features", "0 rows", "a segment of at least 1 state");
  std::span<const double> costs;
  py::array_t<double, py::array::c_style> cost_array;
  if (!true_costs.is_none()) {
    cost_array = CheckedArray<double>(true_costs, "true_costs", {rows.shape(0)});
    costs = std::span<const double>(cost_array.data(), static_cast<std::size_t>(rows.shape(0)));
  }
  feedback.AddSegment(std::span<const float>(rows.data(), static_cast<std::size_t>(rows.size())),
                      unsafe, costs);
}

// A fitted (or loaded) model with its threshold and the report of its fit.
class PyCostModel {
 public:
  explicit PyCostModel(cost_learning::SavedCostModel saved, py::dict report = {})
      : saved_(std::move(saved)), report_(std::move(report)) {}

  // (p_safe float32 (n), c_hat bool (n)) of features (n x input_dim) float32.
  py::tuple Predict(const py::handle& features) {
    const auto rows = CheckedArray<float>(features, "features", {-1, saved_.model->input_dim()});
    cost_learning::CostPrediction prediction;
    {
      py::gil_scoped_release release;
      prediction = cost_learning::Predict(
          *saved_.model, std::span<const float>(rows.data(), static_cast<std::size_t>(rows.size())),
          saved_.threshold);
    }
    const py::ssize_t n = rows.shape(0);
    py::array_t<bool> c_hat(n);
    for (py::ssize_t i = 0; i < n; ++i) *c_hat.mutable_data(i) = prediction.c_hat[i] != 0;
    return py::make_tuple(CopyOf<float>(prediction.p_safe), c_hat);
  }

  void Save(const std::string& path) const { cost_learning::SaveCostModel(saved_, path); }
  const cost_learning::SavedCostModel& saved() const { return saved_; }
  const py::dict& report() const { return report_; }

 private:
  cost_learning::SavedCostModel saved_;
  py::dict report_;
};

PyCostModel FitCost(const FeedbackSet& feedback, const std::string& model,
                    const std::string& solver, const std::string& loss,
                    const std::vector<int>& hidden, double threshold, std::uint64_t seed,
                    int iterations, double learning_rate, std::int64_t minibatch, double l2,
                    int threads) {
  if (feedback.rows() == 0) throw InputError("feedback", "no segments", "at least one segment");
  if (!(threshold > 0.0 && threshold < 1.0)) {
    throw InputError("threshold", std::to_string(threshold), "a value in (0, 1)");
  }
  for (const int width : hidden) {
    if (width < 1) throw InputError("hidden", std::to_string(width), "positive layer widths");
  }
  cost_learning::FitSettings settings;
  settings.solver = solver;
  settings.loss = cost_learning::ParseLoss(loss, "loss");
  settings.l2 = l2;
  settings.seed = seed;
  settings.iterations = iterations;
  settings.learning_rate = learning_rate;
  settings.minibatch = minibatch;
  solvers::CreateMinimizer(solver);  // an unknown name fails before any work
  cost_learning::MlpModelOptions mlp;
  if (!hidden.empty()) mlp.hidden_sizes = hidden;
  mlp.num_threads = threads;
  cost_learning::SavedCostModel saved;
  saved.threshold = threshold;
  saved.model = cost_learning::MakeCostModel(model, feedback, mlp, seed, "model");
  cost_learning::FitResult result;
  {
    py::gil_scoped_release release;
    result = cost_learning::Fit(saved.model.get(), cost_learning::FromFeedback(feedback),
                                cost_learning::MakeFitOptions(settings));
  }
  if (!result.ok()) {
    throw std::runtime_error("the fit did not finish at a usable point: " +
                             result.summaries.back().BriefReport());
  }
  py::dict report;
  report["solver"] = solver;
  report["loss"] = cost_learning::LossName(settings.loss);
  report["surrogate_loss"] = Number(result.surrogate_loss);
  report["mle_loss"] = Number(result.mle_loss);
  py::list summaries;
  for (const solvers::Summary& s : result.summaries) summaries.append(SummaryDict(s));
  report["solver_summaries"] = summaries;
  return PyCostModel(std::move(saved), report);
}

}  // namespace

void BindCostLearning(py::module_& m) {
  m.def("solvers", &solvers::BackendNames, "The solver backends of this build.");
  m.def("selectors", &cost_learning::SelectorKinds, "The trajectory selectors, by name.");

  py::class_<FeedbackSet>(m, "FeedbackSet",
                          "Labelled segments: each state carries its segment's label.")
      .def(py::init<int>(), py::arg("dimension"))
      .def("add_segment", &AddSegment, py::arg("features"), py::arg("unsafe"),
           py::arg("true_costs") = py::none(),
           "Appends a segment: features (length x dimension) float32, its label, and optionally "
           "its states' true costs (length) float64.")
      .def_property_readonly("dimension", &FeedbackSet::dimension)
      .def_property_readonly("rows", &FeedbackSet::rows)
      .def_property_readonly("segments", &FeedbackSet::segments)
      .def_property_readonly(
          "features",
          [](const FeedbackSet& f) {
            return CopyOf<float>(f.features(), {static_cast<py::ssize_t>(f.rows()), f.dimension()});
          })
      .def_property_readonly("unsafe_rows",
                             [](const FeedbackSet& f) {
                               py::array_t<bool> out(static_cast<py::ssize_t>(f.rows()));
                               for (std::int64_t i = 0; i < f.rows(); ++i) {
                                 *out.mutable_data(i) = f.unsafe_rows()[i] != 0;
                               }
                               return out;
                             })
      .def_property_readonly("true_costs",
                             [](const FeedbackSet& f) {
                               return CopyOf<double>(f.true_costs(),
                                                     {static_cast<py::ssize_t>(f.rows())});
                             })
      .def("write_csv", &cost_learning::WriteFeedbackCsv, py::arg("path"))
      .def_static("read_csv", &cost_learning::ReadFeedbackCsv, py::arg("path"))
      .def("__len__", &FeedbackSet::segments);

  py::class_<PyCostModel>(m, "CostModel", "A fitted classifier of state safety.")
      .def("predict", &PyCostModel::Predict, py::arg("features"),
           "(p_safe, c_hat) of features (n x input_dim) float32: float32 and bool arrays.")
      .def("save", &PyCostModel::Save, py::arg("path"))
      .def_property_readonly("kind", [](const PyCostModel& c) { return c.saved().model->kind(); })
      .def_property_readonly("description",
                             [](const PyCostModel& c) { return c.saved().model->Describe(); })
      .def_property_readonly("input_dim",
                             [](const PyCostModel& c) { return c.saved().model->input_dim(); })
      .def_property_readonly("num_parameters",
                             [](const PyCostModel& c) { return c.saved().model->num_parameters(); })
      .def_property_readonly("threshold", [](const PyCostModel& c) { return c.saved().threshold; })
      .def_property_readonly("fit_report", &PyCostModel::report);

  m.def("fit_cost", &FitCost, py::arg("feedback"), py::arg("model") = "mlp",
        py::arg("solver") = "adam", py::arg("loss") = "surrogate",
        py::arg("hidden") = std::vector<int>{64, 64}, py::arg("threshold") = 0.5,
        py::arg("seed") = 0, py::arg("iterations") = 0, py::arg("learning_rate") = 0.0,
        py::arg("minibatch") = 0, py::arg("l2") = 0.0, py::arg("threads") = 0,
        "Fits a cost model (logistic, tabular or mlp) to a feedback set with a solver backend "
        "by name; iterations, learning_rate and minibatch 0 keep the reference schedule's.");
  m.def(
      "load_cost_model",
      [](const std::string& path) { return PyCostModel(cost_learning::LoadCostModel(path)); },
      py::arg("path"), "A model written by CostModel.save or `rlsf fit-cost`.");
}

}  // namespace rlsf::python
