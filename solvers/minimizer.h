#pragma once
// The solver interface, in the style of Ceres: Options in, Summary out.
//
//   auto minimizer = rlsf::solvers::CreateMinimizer("ipopt");
//   rlsf::solvers::Summary summary;
//   minimizer->Minimize(options, problem, &x, &summary);
//   std::cout << summary.BriefReport() << "\n";
//
// Numerical outcomes (no convergence, infeasible, non-finite values) are results reported in the
// Summary; only a misuse (an unavailable backend, a problem needing a capability the backend
// lacks, a wrong starting-point size) throws rlsf::InputError.

#include <Eigen/Core>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/serialize.h"
#include "solvers/problem.h"

namespace rlsf::solvers {

enum class TerminationType {
  kNotRun,            // Minimize was not called
  kConvergence,       // a tolerance was met at a (feasible) point
  kMaxIterations,     // the iteration or evaluation budget ran out (Adam's usual ending)
  kTimeLimit,         // time_limit_seconds ran out
  kUserStop,          // the iteration callback asked to stop
  kInfeasible,        // no point meeting the constraints within constraint_tolerance was found
  kNumericalFailure,  // a non-finite value, a failed evaluation, or the backend's numerical error
  kFailure,           // any other failure reported by the backend (e.g. a failed line search)
  kProblemError,      // the problem (or the callback) threw: its message is kept
};
const char* TerminationTypeName(TerminationType type);

// Where Summary's constraint multipliers come from.
enum class MultiplierSource {
  kNone,         // unconstrained problem, or the solve did not finish at a usable point
  kBackend,      // the backend's own multipliers (Ipopt)
  kKktEstimate,  // least squares on the KKT stationarity condition over the active constraints
};
const char* MultiplierSourceName(MultiplierSource source);

struct IterationInfo {
  int iteration = 0;
  double objective = 0.0;
  double max_constraint_violation = 0.0;
  double elapsed_seconds = 0.0;
};
enum class CallbackResult { kContinue, kStop };
using IterationCallback = std::function<CallbackResult(const IterationInfo&)>;

// Adam's moments and minibatch stream, kept between calls for a warm start (and saved in
// checkpoints). Empty moments mean a fresh start.
struct AdamState {
  Eigen::VectorXd first_moment;
  Eigen::VectorXd second_moment;
  std::int64_t step = 0;
  std::vector<std::uint64_t> rng_state;   // empty: seeded from Options::Adam::seed
  std::vector<std::int64_t> epoch_order;  // shuffle_epochs: the current permutation
  std::int64_t epoch_position = 0;
};

// An AdamState in a binary stream (checkpoints of the loops that keep one between solves).
void WriteAdamState(BinaryWriter* writer, const AdamState& state);
void ReadAdamState(BinaryReader* reader, AdamState* state);

struct Options {
  int max_iterations = 1000;
  int max_evaluations = 100000;        // objective evaluations (NLopt counts these)
  double function_tolerance = 1e-10;   // relative change of the objective
  double gradient_tolerance = 1e-8;    // gradient norm (Ceres, Adam: max norm, absolute)
  double parameter_tolerance = 1e-10;  // relative change of x
  double constraint_tolerance = 1e-6;  // max violation accepted as feasible (absolute)
  double time_limit_seconds = 0.0;     // 0: no limit
  int verbosity = 0;                   // 0 silent, 1 a line per iteration where the backend can
  IterationCallback callback;          // called once an iteration (NLopt: once an evaluation)
  // Problems without constraints: if the backend ends at a point worse than the best one it
  // evaluated (a quasi-Newton step gone astray on a nonconvex problem), return the best one and
  // say so in the message. Minibatch evaluations are estimates and are not tracked.
  bool return_best_point = true;
  // A stochastic solve (Adam on minibatches) still evaluates the full objective at the start and
  // at the end: two passes over every sample, for Summary::initial_objective and final_objective
  // and the check that the start is finite. false skips them: the summary then reports minibatch
  // estimates (the first minibatch at the start; the last minibatch again at the final point) and
  // says so in Summary::objectives_estimated. Deterministic solves always evaluate both ends.
  bool evaluate_stochastic_ends = true;

  struct Adam {
    double learning_rate = 1e-3;
    double beta1 = 0.9;
    double beta2 = 0.999;
    double epsilon = 1e-8;
    double gradient_norm_clip = 0.0;  // 0: no clipping
    std::int64_t minibatch_size = 0;  // 0: full batch (deterministic gradient)
    bool shuffle_epochs = false;      // minibatches from shuffled passes, not independent draws
    std::uint64_t seed = 0;           // minibatch draws
    AdamState* state = nullptr;       // not null: read and written back (warm start)
  } adam;

  struct Lbfgs {
    int memory = 10;  // stored correction pairs (Ceres, NLopt)
  } lbfgs;

  struct Ipopt {
    int print_level = 0;  // 0 silent; 5 is Ipopt's own default
    std::string hessian_approximation = "limited-memory";
    std::string linear_solver = "mumps";
    std::string mu_strategy = "adaptive";
    // MUMPS's pivot order: 6 (QAMD). Ipopt's automatic choice asked for 214 GB on a 139,524-
    // parameter policy and failed; QAMD solves it, and small problems alike.
    int mumps_pivot_order = 6;
  } ipopt;
};

struct Summary {
  std::string backend;
  TerminationType termination = TerminationType::kNotRun;
  std::string message = "Minimize was not called";
  int iterations = -1;
  int evaluations = -1;  // objective evaluations
  double initial_objective = std::numeric_limits<double>::quiet_NaN();
  double final_objective = std::numeric_limits<double>::quiet_NaN();
  // initial_objective and final_objective are minibatch estimates (evaluate_stochastic_ends off).
  bool objectives_estimated = false;
  double max_constraint_violation = std::numeric_limits<double>::quiet_NaN();
  Eigen::VectorXd inequality_multipliers;  // >= 0, one per g row (Lagrangian f + mu'g + nu'h)
  Eigen::VectorXd equality_multipliers;    // one per h row
  MultiplierSource multiplier_source = MultiplierSource::kNone;
  // || grad f + J' multipliers || at the final point (off the active bounds); NaN if unconstrained.
  double stationarity_residual = std::numeric_limits<double>::quiet_NaN();
  int native_status = 0;
  std::string native_status_name;
  double wall_seconds = 0.0;

  // Convergence, or a budget that ran out at a finite, feasible point.
  bool IsSolutionUsable() const;
  std::string BriefReport() const;
};

struct Capabilities {
  bool bounds = false;
  bool inequality_constraints = false;
  bool equality_constraints = false;
  bool stochastic = false;  // uses the minibatch form when the problem offers it
  bool deterministic = true;
};

class Minimizer {
 public:
  virtual ~Minimizer() = default;
  virtual std::string name() const = 0;
  virtual bool available() const = 0;
  // Why the backend is not available ("" when it is).
  virtual std::string unavailable_reason() const { return ""; }
  virtual Capabilities capabilities() const = 0;
  virtual std::string notes() const { return ""; }

  // Checks that the backend is available and takes the problem (else throws InputError naming
  // both), then solves from *x, leaving the best point found in *x. Fills every Summary field.
  void Minimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                Summary* summary) const;

 protected:
  // Called with the checks done; summary->backend, wall time, initial objective and the final
  // feasibility and multiplier bookkeeping are filled around it.
  virtual void DoMinimize(const Options& options, const Problem& problem, Eigen::VectorXd* x,
                          Summary* summary) const = 0;
};

struct BackendInfo {
  std::string name;
  bool available = false;
  std::string unavailable_reason;
  Capabilities capabilities;
  std::string notes;
};

// Every backend, available or not, in a fixed order.
std::vector<BackendInfo> ListBackends();
std::vector<std::string> BackendNames();
// Throws InputError listing the known names when `name` is unknown.
std::unique_ptr<Minimizer> CreateMinimizer(const std::string& name);

}  // namespace rlsf::solvers
