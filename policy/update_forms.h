#pragma once
// The three forms of the PPO-Lagrangian actor update over one shared objective
// (policy/objectives.h), each in a file of its own; PpoLagrangianUpdater (policy/ppo_update.h)
// fits the critics and calls the form its solver names. Internal to policy/.
//
//   adam_update.cpp          minibatch (or full-batch) Adam on the clipped surrogate, with the
//                            approx-KL early stop (the reference's form)
//   penalized_update.cpp     a full-batch quasi-Newton solve (L-BFGS) of the same penalised
//                            objective, held within a KL guard
//   trust_region_update.cpp  the constrained NLP: max L_r s.t. KL <= delta_KL and the cost
//                            surrogate <= the limit, by Ipopt or NLopt; the solver's multiplier
//                            is the Lagrange multiplier

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

#include "policy/objectives.h"
#include "policy/ppo_update.h"
#include "solvers/minimizer.h"

namespace rlsf::policy {

// Adam steps of `schedule` over `rows` rows (epochs x minibatches), and minibatches an epoch.
std::int64_t StepsOf(const AdamSchedule& schedule, std::int64_t rows);
std::int64_t StepsPerEpoch(const AdamSchedule& schedule, std::int64_t rows);

// The Summary of a direct Adam run (the solver driver makes its own).
solvers::Summary DirectSummary(const DirectAdamResult& result, double before, double after,
                               double seconds, const std::string& note);

// The largest alpha in [0, 1] (by bisection, `steps` halvings) with kl(theta_old + alpha (x -
// theta_old)) <= bound; the point is left in *point. kl(0) = 0 is assumed.
template <typename Measure>
double PullBack(const std::vector<double>& old_x, const Eigen::VectorXd& x, double bound, int steps,
                const Measure& measure_kl, Eigen::VectorXd* point) {
  const Eigen::Map<const Eigen::VectorXd> start(old_x.data(),
                                                static_cast<Eigen::Index>(old_x.size()));
  double low = 0.0, high = 1.0;
  Eigen::VectorXd probe(x.size());
  for (int k = 0; k < steps; ++k) {
    const double mid = 0.5 * (low + high);
    probe = start + mid * (x - start);
    if (measure_kl(probe) <= bound) {
      low = mid;
    } else {
      high = mid;
    }
  }
  *point = start + low * (x - start);
  return low;
}

// The Adam form: moves *x (the actor's parameters, at theta_old) on `problem` for the schedule's
// steps, stopping early on options.target_kl; fills the report's actor_steps, early_stopped,
// stop_reason and actor_summary.
void AdamActorUpdate(const UpdateOptions& options, const ClippedSurrogateProblem& problem,
                     std::int64_t rows, std::uint64_t seed, solvers::AdamState* state,
                     Eigen::VectorXd* x, UpdateReport* report);

// The penalised form: a solve by options.solver within options.kl_guard (the best guarded point
// it saw, or a pull-back towards theta_old); fills actor_steps, early_stopped, stop_reason,
// kl_backtracked and actor_summary.
void PenalizedActorUpdate(const UpdateOptions& options, const ClippedSurrogateProblem& problem,
                          Eigen::VectorXd* x, UpdateReport* report);

// The trust-region form on `batch` (its cost advantages dropped when no episode finished): the
// NLP solved from *x, pulled back into the KL ball, with CPO's recovery when the cost constraint
// is infeasible (options.recovery); sets the policy's parameters to the result and fills the
// report's actor and multiplier fields.
void TrustRegionActorUpdate(const UpdateOptions& options, const UpdateContext& context,
                            UpdateBatch batch, GaussianPolicy* policy, PolicyWorkspace* workspace,
                            Eigen::VectorXd* x, UpdateReport* report);

}  // namespace rlsf::policy
