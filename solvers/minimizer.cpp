#include "solvers/minimizer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/timer.h"
#include "solvers/kkt.h"

namespace rlsf::solvers {

const char* TerminationTypeName(TerminationType type) {
  switch (type) {
    case TerminationType::kNotRun:
      return "NOT_RUN";
    case TerminationType::kConvergence:
      return "CONVERGENCE";
    case TerminationType::kMaxIterations:
      return "MAX_ITERATIONS";
    case TerminationType::kTimeLimit:
      return "TIME_LIMIT";
    case TerminationType::kUserStop:
      return "USER_STOP";
    case TerminationType::kInfeasible:
      return "INFEASIBLE";
    case TerminationType::kNumericalFailure:
      return "NUMERICAL_FAILURE";
    case TerminationType::kFailure:
      return "FAILURE";
    case TerminationType::kProblemError:
      return "PROBLEM_ERROR";
  }
  return "UNKNOWN";
}

const char* MultiplierSourceName(MultiplierSource source) {
  switch (source) {
    case MultiplierSource::kNone:
      return "none";
    case MultiplierSource::kBackend:
      return "backend";
    case MultiplierSource::kKktEstimate:
      return "kkt-estimate";
  }
  return "unknown";
}

bool Summary::IsSolutionUsable() const {
  switch (termination) {
    case TerminationType::kConvergence:
    case TerminationType::kMaxIterations:
    case TerminationType::kTimeLimit:
    case TerminationType::kUserStop:
      return std::isfinite(final_objective);
    default:
      return false;
  }
}

std::string Summary::BriefReport() const {
  std::string report = fmt::format(
      "{}: {} ({}), f {:.10g} -> {:.10g}{}, {} iterations, {} evaluations, {:.3g} s", backend,
      TerminationTypeName(termination), message, initial_objective, final_objective,
      objectives_estimated ? " (minibatch estimates)" : "", iterations, evaluations, wall_seconds);
  if (!std::isnan(max_constraint_violation) && max_constraint_violation != 0.0) {
    report += fmt::format(", max violation {:.3g}", max_constraint_violation);
  }
  if (multiplier_source != MultiplierSource::kNone) {
    report += fmt::format(", multipliers from {} (residual {:.3g})",
                          MultiplierSourceName(multiplier_source), stationarity_residual);
  }
  return report;
}

namespace {

// Forwards every call to the problem and remembers the best finite full objective evaluated.
class BestPointTracker : public Problem {
 public:
  explicit BestPointTracker(const Problem& inner) : inner_(inner) {}
  std::string Name() const override { return inner_.Name(); }
  int NumParameters() const override { return inner_.NumParameters(); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override {
    const bool ok = inner_.Evaluate(x, objective, gradient);
    if (ok && std::isfinite(*objective) && (best_x_.size() == 0 || *objective < best_)) {
      best_ = *objective;
      best_x_ = Eigen::Map<const Eigen::VectorXd>(x, inner_.NumParameters());
    }
    return ok;
  }
  bool HasBounds() const override { return inner_.HasBounds(); }
  void Bounds(double* lower, double* upper) const override { inner_.Bounds(lower, upper); }
  std::int64_t NumSamples() const override { return inner_.NumSamples(); }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override {
    return inner_.EvaluateSamples(x, samples, objective, gradient);
  }
  double best() const { return best_; }
  const Eigen::VectorXd& best_x() const { return best_x_; }

 private:
  const Problem& inner_;
  mutable double best_ = 0.0;
  mutable Eigen::VectorXd best_x_;
};

std::string Missing(const Capabilities& has, const Problem& problem) {
  if (problem.NumEqualityConstraints() > 0 && !has.equality_constraints) {
    return fmt::format("equality constraints ({} of them)", problem.NumEqualityConstraints());
  }
  if (problem.NumInequalityConstraints() > 0 && !has.inequality_constraints) {
    return fmt::format("inequality constraints ({} of them)", problem.NumInequalityConstraints());
  }
  if (problem.HasBounds() && !has.bounds) return "bounds";
  return "";
}

std::vector<std::string> BackendsWith(const Problem& problem) {
  std::vector<std::string> names;
  for (const BackendInfo& info : ListBackends()) {
    if (Missing(info.capabilities, problem).empty()) names.push_back(info.name);
  }
  return names;
}

}  // namespace

void Minimizer::Minimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                         Summary* summary) const {
  if (!available()) {
    throw InputError("solver", name(), "an available backend: " + unavailable_reason());
  }
  const std::string missing = Missing(capabilities(), problem);
  if (!missing.empty()) {
    throw InputError("solver", name(),
                     fmt::format("a backend that takes {}, which problem '{}' has (backends that "
                                 "do: {})",
                                 missing, problem.Name(), JoinNames(BackendsWith(problem))));
  }
  if (x->size() != problem.NumParameters()) {
    throw InputError("starting point of " + problem.Name(), std::to_string(x->size()) + " values",
                     std::to_string(problem.NumParameters()) + " values");
  }

  const Stopwatch stopwatch;
  *summary = Summary();
  summary->backend = name();
  summary->iterations = 0;
  summary->evaluations = 0;
  const bool stochastic =
      capabilities().stochastic && options.adam.minibatch_size > 0 && problem.NumSamples() > 0;
  if (stochastic && !options.evaluate_stochastic_ends) {
    // No full pass: the backend reports its minibatch estimates (a stochastic backend takes no
    // constraints, only bounds, and keeps x within them).
    summary->objectives_estimated = true;
    DoMinimize(options, problem, x, summary);
    summary->max_constraint_violation = BoundViolation(problem, *x);
    summary->wall_seconds = stopwatch.ElapsedSeconds();
    return;
  }
  // The gradient at the ends serves only the multipliers of a constrained problem.
  const bool with_gradient = problem.IsConstrained();
  const PointAnalysis start = AnalyzePoint(problem, *x, with_gradient);
  summary->initial_objective = start.evaluated ? start.objective : std::nan("");
  if (!start.evaluated) {
    summary->termination = TerminationType::kNumericalFailure;
    summary->message = "the problem was not finite (or not evaluable) at the starting point";
    summary->final_objective = summary->initial_objective;
    summary->wall_seconds = stopwatch.ElapsedSeconds();
    return;
  }

  PointAnalysis end;
  if (options.return_best_point && !problem.IsConstrained()) {
    const BestPointTracker tracker(problem);
    DoMinimize(options, tracker, x, summary);
    end = AnalyzePoint(problem, *x, with_gradient);
    if (tracker.best_x().size() == x->size() &&
        (!end.evaluated || tracker.best() < end.objective)) {
      summary->message += fmt::format(
          "; returned the best point evaluated (f = {:.10g}; the backend ended at f = {:.10g})",
          tracker.best(), end.evaluated ? end.objective : std::nan(""));
      *x = tracker.best_x();
      end = AnalyzePoint(problem, *x, with_gradient);
    }
  } else {
    DoMinimize(options, problem, x, summary);
    end = AnalyzePoint(problem, *x, with_gradient);
  }

  summary->final_objective = end.evaluated ? end.objective : std::nan("");
  summary->max_constraint_violation = end.max_constraint_violation;
  if (!end.evaluated && summary->termination != TerminationType::kNumericalFailure &&
      summary->termination != TerminationType::kProblemError) {
    summary->termination = TerminationType::kNumericalFailure;
    summary->message = "the problem was not finite at the final point; " + summary->message;
  }
  if (problem.IsConstrained() && end.evaluated) {
    const bool reached_end = summary->termination == TerminationType::kConvergence ||
                             summary->termination == TerminationType::kMaxIterations ||
                             summary->termination == TerminationType::kFailure;
    if (reached_end && end.max_constraint_violation > options.constraint_tolerance) {
      summary->message = fmt::format(
          "no feasible point found: the final point violates the constraints by {:.3g} "
          "(tolerance {:.3g}); backend: {}",
          end.max_constraint_violation, options.constraint_tolerance, summary->message);
      summary->termination = TerminationType::kInfeasible;
    }
    if (summary->IsSolutionUsable()) {
      if (summary->multiplier_source == MultiplierSource::kBackend) {
        summary->stationarity_residual = StationarityResidual(
            end, *x, summary->inequality_multipliers, summary->equality_multipliers);
      } else {
        const KktEstimate kkt =
            EstimateMultipliers(end, *x, std::max(1e-6, 100.0 * options.constraint_tolerance));
        summary->inequality_multipliers = kkt.inequality_multipliers;
        summary->equality_multipliers = kkt.equality_multipliers;
        summary->stationarity_residual = kkt.stationarity_residual;
        summary->multiplier_source = MultiplierSource::kKktEstimate;
      }
    } else {
      summary->multiplier_source = MultiplierSource::kNone;
      summary->inequality_multipliers.resize(0);
      summary->equality_multipliers.resize(0);
    }
  }
  summary->wall_seconds = stopwatch.ElapsedSeconds();
}

void WriteAdamState(BinaryWriter* writer, const AdamState& state) {
  writer->Tag("adam_state");
  writer->Vector(std::vector<double>(state.first_moment.data(),
                                     state.first_moment.data() + state.first_moment.size()));
  writer->Vector(std::vector<double>(state.second_moment.data(),
                                     state.second_moment.data() + state.second_moment.size()));
  writer->Pod<std::int64_t>(state.step);
  writer->Vector(state.rng_state);
  writer->Vector(state.epoch_order);
  writer->Pod<std::int64_t>(state.epoch_position);
}

void ReadAdamState(BinaryReader* reader, AdamState* state) {
  reader->ExpectTag("adam_state");
  const auto first = reader->Vector<double>("first_moment");
  const auto second = reader->Vector<double>("second_moment");
  if (first.size() != second.size()) reader->Corrupt("second_moment", "a different size");
  state->first_moment = Eigen::Map<const Eigen::VectorXd>(first.data(), first.size());
  state->second_moment = Eigen::Map<const Eigen::VectorXd>(second.data(), second.size());
  state->step = reader->Pod<std::int64_t>("step");
  state->rng_state = reader->Vector<std::uint64_t>("rng_state", 4);
  if (!state->rng_state.empty() && state->rng_state.size() != 4) {
    reader->Corrupt("rng_state", std::to_string(state->rng_state.size()) + " words");
  }
  state->epoch_order = reader->Vector<std::int64_t>("epoch_order");
  state->epoch_position = reader->Pod<std::int64_t>("epoch_position");
}

}  // namespace rlsf::solvers
