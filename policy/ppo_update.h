#pragma once
// The PPO-Lagrangian update of one rollout, in three forms chosen by the actor's solver name:
//
//   "adam"                         form kAdam: Adam steps on the clipped penalised surrogate
//                                  (policy/objectives.h), either full batch (the reference: up to
//                                  160 steps, stopping after the step whose approx-KL exceeded
//                                  target_kl = 0.05) or minibatch epochs (OmniSafe-like: shuffled
//                                  passes, stopping after the epoch whose mean minibatch approx-KL
//                                  exceeded target_kl).
//   "ceres-lbfgs", "nlopt-lbfgs"   form kPenalized: full-batch L-BFGS on the same objective with a
//                                  KL guard: the solve stops once an evaluated point's exact mean
//                                  KL exceeds kl_guard, and the result is the best evaluated point
//                                  within kl_guard, or the farthest point within it on the segment
//                                  from theta_old to the solver's last point (bisection), whichever
//                                  is lower.
//   "ipopt", "nlopt-mma",          form kTrustRegion: the NLP max L_r s.t. KL <= delta_KL and
//   "nlopt-slsqp"                  J_c + L_c <= limit, with two inequality constraints; if the
//                                  final point still exceeds delta_KL (solver tolerances, or
//                                  Ipopt's budget running out before convergence, which is common
//                                  with its limited-memory Hessian here) it is pulled back along
//                                  the segment from theta_old until it does not; if the cost
//                                  constraint is then still violated, a recovery solve (min L_c
//                                  s.t. KL <= delta_KL, CPO's). nlopt-slsqp only for policies of
//                                  at most max_slsqp_parameters parameters (dense matrices).
//                                  Known limit: with the solvers adapter's present Ipopt options,
//                                  MUMPS's default ordering asks for hundreds of GB on the dense
//                                  (2 x n) Jacobian of a 3 x 256 actor (n = 139,524) and Ipopt
//                                  stops with Restoration_Failed; Ipopt's mumps_pivot_order 6
//                                  (QAMD, which detects dense rows) fixes it. nlopt-mma has no such
//                                  limit.
//
// The critics are fitted first (the reference's order), on the returns, each by its own Adam
// schedule (the same two drivers; or any unconstrained backend through critic_solver).
//
// Adam drivers: kSolver runs solvers' "adam" backend (solvers::Minimize, Summary and all); kDirect
// runs the same Adam arithmetic (bit for bit: the same formula, the same minibatch shuffle from
// the same AdamState) in a loop here, on the same Problem objects, without the two full-batch
// evaluations (gradient included) Minimize makes at the start and the end for its Summary.
// kDirect is the default because it is never slower (bench/policy/policy_bench --only drivers,
// identical parameters either way: kSolver took 1.7x the time of a warm Pendulum-size update,
// 4096 rows, 2 x 64, 2 epochs of minibatch 256; 1.28x on the reference size with 8 full-batch
// steps; the two extra evaluations per solve are about 1% at 160 steps). Both drivers keep the
// update an explicit problem; kSolver also gives the backend's own Summary.
//
// State kept between updates (checkpointed): the three AdamStates (moments, step counts,
// minibatch streams). Workspaces are kept too, so that updates allocate only on the first call.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/mlp.h"
#include "policy/gaussian_policy.h"
#include "policy/objectives.h"
#include "policy/rollout_buffer.h"
#include "policy/value_function.h"
#include "solvers/minimizer.h"

namespace rlsf::policy {

enum class UpdateForm { kAdam, kPenalized, kTrustRegion };
std::string UpdateFormName(UpdateForm form);  // "adam", "penalized", "trust-region"
// The form of an actor solver name; InputError(field, name, the known names) otherwise.
UpdateForm FormForSolver(const std::string& solver, const std::string& field = "update.solver");

enum class AdamDriver { kDirect, kSolver };
std::string AdamDriverName(AdamDriver driver);  // "direct", "solver"
AdamDriver ParseAdamDriver(const std::string& name, const std::string& field = "update.driver");

struct AdamSchedule {
  double learning_rate = 1e-4;
  // Full batch (minibatch_size 0): Adam steps. Minibatch: passes over the rollout, each of
  // ceil(rows / minibatch_size) steps.
  int epochs = 160;
  std::int64_t minibatch_size = 0;
  double gradient_norm_clip = 1.0;  // of the whole parameter vector; 0: none
  double beta1 = 0.9;
  double beta2 = 0.999;
  double epsilon = 1e-8;
};

// Budget and tolerances for the full-batch actor solvers: 50 iterations, tolerances 1e-8 (float
// networks: tighter is noise), constraint tolerance 1e-7.
solvers::Options DefaultUpdateSolverOptions();

struct UpdateOptions {
  std::string solver = "adam";  // the actor's: selects the form (above)
  AdamDriver driver = AdamDriver::kDirect;

  // The surrogate (forms kAdam and kPenalized; the trust region uses the entropy terms).
  double clip_ratio = 0.2;
  double entropy_coefficient = 1e-4;
  EntropyKind entropy = EntropyKind::kGaussian;

  // Form kAdam.
  AdamSchedule actor;       // reference: lr 1e-4, 160 full-batch steps, clip 1
  double target_kl = 0.05;  // early stop on the approx-KL (mean l_old - log pi); 0: never

  // Critics (every form).
  AdamSchedule critic;                 // reference: lr 1e-4, 160 full-batch steps, clip 1
  std::string critic_solver = "adam";  // or an unconstrained full-batch backend
  int critic_max_iterations = 160;     // for a non-Adam critic_solver

  // Forms kPenalized and kTrustRegion: the solver's budget and tolerances.
  solvers::Options solver_options = DefaultUpdateSolverOptions();
  double kl_guard = 0.02;  // kPenalized: the largest mean KL accepted

  // Form kTrustRegion.
  double max_kl = 0.01;  // delta_KL
  // S of the cost surrogate; 0: UpdateContext::mean_episode_length.
  double cost_surrogate_scale = 0.0;
  bool recovery = true;  // run the recovery solve when the cost constraint is infeasible
  // > 0: bounds theta_old +- box on every parameter; 0: 1.0 for ipopt and nlopt-mma (a safety
  // net against trial points far outside the KL ball), none for nlopt-slsqp.
  double parameter_box = 0.0;
  std::int64_t max_slsqp_parameters = 5000;

  // Threads of the update's network passes (0: the machine's cores).
  int threads = 0;
};
// The RLSF reference schedule: actor and critics Adam lr 1e-4, 160 full-batch steps each, early
// stop at approx-KL 0.05, entropy coefficient 1e-4 (sample estimate, as the reference computes
// it), clip 0.2, gradient-norm clip 1.
UpdateOptions ReferenceUpdateOptions();
// OmniSafe-like minibatch epochs: 10 epochs of minibatch 64, Adam lr 3e-4, target KL 0.02,
// entropy coefficient 0, gradient-norm clip 40.
UpdateOptions OmniSafeUpdateOptions();

// What the loop knows about the rollout beyond the buffer.
struct UpdateContext {
  double lambda = 0.0;  // the multiplier the actor's penalised objective uses (kAdam, kPenalized)
  // For the trust region's cost constraint: J_c(theta_old) (mean undiscounted episode cost of
  // the rollout), the limit and the mean episode length (S by default).
  double episode_cost = std::numeric_limits<double>::quiet_NaN();
  double cost_limit = 0.0;
  double mean_episode_length = std::numeric_limits<double>::quiet_NaN();
};

struct UpdateReport {
  UpdateForm form = UpdateForm::kAdam;
  std::string solver;
  double lambda = 0.0;  // the multiplier used by the actor objective

  // The actor: the form's objective (kAdam/kPenalized: the clipped penalised surrogate with the
  // entropy term; kTrustRegion: -L_r - c_H H) before and after, and the statistics at the result.
  double actor_loss_before = std::numeric_limits<double>::quiet_NaN();
  double actor_loss_after = std::numeric_limits<double>::quiet_NaN();
  ActorStatistics before;  // at theta_old (whole batch)
  ActorStatistics after;   // at the result (whole batch)
  int actor_steps = 0;     // Adam steps, or the solver's iterations (summed over solves)
  bool early_stopped = false;
  std::string stop_reason;      // "" or why the actor stopped early ("approx-KL 0.061 > 0.05", ...)
  bool kl_backtracked = false;  // kPenalized / kTrustRegion: the point was pulled back
  bool recovery = false;        // kTrustRegion: the recovery solve ran

  // The critics (mean squared error on the returns).
  double value_loss_before = std::numeric_limits<double>::quiet_NaN();
  double value_loss_after = std::numeric_limits<double>::quiet_NaN();
  double cost_value_loss_before = std::numeric_limits<double>::quiet_NaN();
  double cost_value_loss_after = std::numeric_limits<double>::quiet_NaN();
  int critic_steps = 0;
  int cost_critic_steps = 0;

  // Solver summaries: with driver kSolver or a non-Adam solver; with kDirect, Summary-shaped
  // records of the direct loops (backend "adam (direct)").
  solvers::Summary actor_summary;
  solvers::Summary recovery_summary;
  solvers::Summary critic_summary;
  solvers::Summary cost_critic_summary;

  // kTrustRegion: the solver's multipliers of KL and of the cost constraint, and the cost one in
  // the units of lambda (mu_cost * S). NaN when the solver gave none.
  double solver_kl_multiplier = std::numeric_limits<double>::quiet_NaN();
  double solver_cost_multiplier = std::numeric_limits<double>::quiet_NaN();
  double solver_lambda_equivalent = std::numeric_limits<double>::quiet_NaN();
  // Where they come from: the backend's own (Ipopt at convergence), or a least-squares KKT
  // estimate at the final point (NLopt; Ipopt without convergence).
  solvers::MultiplierSource multiplier_source = solvers::MultiplierSource::kNone;
  double cost_surrogate_scale = std::numeric_limits<double>::quiet_NaN();

  double critic_seconds = 0.0;
  double actor_seconds = 0.0;
};

class PpoLagrangianUpdater {
 public:
  // `seed` seeds the minibatch streams (actor, critic and cost critic, each its own).
  // InputError for an unknown solver, a bad schedule or a form that cannot take the policy.
  PpoLagrangianUpdater(const UpdateOptions& options, std::uint64_t seed);
  ~PpoLagrangianUpdater();
  PpoLagrangianUpdater(PpoLagrangianUpdater&&) noexcept;
  PpoLagrangianUpdater& operator=(PpoLagrangianUpdater&&) noexcept;

  const UpdateOptions& options() const { return options_; }
  UpdateForm form() const { return form_; }

  // Fits the critic (and the cost critic, when not null) to the batch's returns, then updates the
  // policy. cost_critic == nullptr (or null cost advantages) is plain PPO: A = A_r and no cost
  // constraint. Leaves the networks at the result.
  UpdateReport Update(const UpdateBatch& batch, const UpdateContext& context,
                      GaussianPolicy* policy, ValueFunction* critic, ValueFunction* cost_critic);

  // V_c over the batch's states after the last Update's cost-critic fit (rows; empty without a
  // cost critic): what the reference multiplier rule reads.
  std::span<const float> last_cost_values() const;

  solvers::AdamState& actor_adam_state() { return actor_state_; }
  solvers::AdamState& critic_adam_state() { return critic_state_; }
  solvers::AdamState& cost_critic_adam_state() { return cost_critic_state_; }

  void Write(std::ostream& out) const;
  void Read(std::istream& in);

 private:
  struct Scratch;
  UpdateOptions options_;
  UpdateForm form_;
  std::uint64_t seed_;
  solvers::AdamState actor_state_, critic_state_, cost_critic_state_;
  std::unique_ptr<Scratch> scratch_;
};

// The direct Adam loop used by AdamDriver::kDirect, over any problem (minibatches from
// NumSamples/EvaluateSamples when schedule.minibatch_size > 0): the arithmetic of solvers' "adam"
// backend, on the same AdamState. After each step `after_step(step)` may return false to stop
// (the KL early stop). Fills a Summary-shaped record (backend "adam (direct)"; initial_objective
// is the first step's objective; final_objective is left NaN for the caller).
struct DirectAdamResult {
  int steps = 0;
  bool stopped = false;  // after_step returned false
  bool failed = false;   // a non-finite objective or gradient (x is left at the last finite point)
  double first_objective = std::numeric_limits<double>::quiet_NaN();
  double last_objective = std::numeric_limits<double>::quiet_NaN();
};
DirectAdamResult RunDirectAdam(const solvers::Problem& problem, const AdamSchedule& schedule,
                               int max_steps, std::uint64_t seed, solvers::AdamState* state,
                               Eigen::VectorXd* x, const std::function<bool(int)>& after_step);
// solvers::Options for the "adam" backend equivalent to a schedule.
solvers::Options SolverOptionsFor(const AdamSchedule& schedule, int max_steps, std::uint64_t seed,
                                  solvers::AdamState* state);

}  // namespace rlsf::policy
