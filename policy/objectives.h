#pragma once
// The actor's side of the PPO-Lagrangian update as explicit problems over the policy's flat
// parameters theta (double for the solvers; the networks compute in float, converted once per
// evaluation). Row i of the rollout has a normalised observation s_i, a raw action u_i, its
// log-probability at collection l_i (theta_old) and advantages A_r,i, A_c,i; with
// rho_i(theta) = exp(log pi_theta(u_i|s_i) - l_i):
//
// ClippedSurrogateProblem (forms "adam" and "ceres-lbfgs"/"nlopt-lbfgs"): minimise
//   f(theta) = -mean_i min(rho_i A_i, clip(rho_i, 1 - eps, 1 + eps) A_i) - c_H H(theta),
//   A_i = (A_r,i - lambda A_c,i) / (1 + lambda)      (lambda = 0 or no cost advantages: A_r,i)
// with H the Gaussian entropy or the sample estimate -mean_i log pi_theta(u_i|s_i) (EntropyKind).
// The clipped branch has zero gradient, as in PyTorch's max(loss1, loss2). The log-ratio is
// capped at 30 (rho <= 1e13) in every objective, so that trial points far from theta_old (line
// searches) stay finite instead of ending the solve.
//
// TrustRegionProblem (forms "ipopt", "nlopt-mma", "nlopt-slsqp"): the constrained NLP
//   minimise   -L_r(theta) - c_H H(theta),     L_r = mean_i rho_i A_r,i
//   subject to g_0 = KL(theta_old || theta) - delta_KL <= 0
//              g_1 = J_c(theta_old) + L_c(theta) - limit <= 0,  L_c = S mean_i (rho_i - 1) A_c,i
// with KL the exact mean KL between the pre-squash Gaussians over the rollout's states (tanh is a
// bijection, so it is also the squashed policies' KL) and S the factor that turns a mean per-step
// advantage into an episode cost (default: the rollout's mean episode length). g_1 is left out
// without cost advantages (plain PPO: a trust-region step on the reward alone). Multipliers:
// the solver's mu_1 of g_1 compares with the PPO-Lagrangian lambda as lambda ~ mu_1 S (both
// weigh mean rho A_c against mean rho A_r); UpdateReport carries both.
// A recovery variant (CPO's, when the cost constraint cannot be met): minimise L_c s.t. g_0.
//
// Both record the statistics of their last evaluation (the KL early stop and guard read them) and
// can measure any point forward-only (Measure).

#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "policy/gaussian_policy.h"
#include "policy/rollout_buffer.h"
#include "solvers/problem.h"

namespace rlsf::policy {

enum class EntropyKind { kGaussian, kSampleEstimate };
// "gaussian", "sample-estimate"
std::string EntropyKindName(EntropyKind kind);
EntropyKind ParseEntropyKind(const std::string& name, const std::string& field = "entropy");

struct SurrogateOptions {
  double clip_ratio = 0.2;
  double entropy_coefficient = 1e-4;
  EntropyKind entropy = EntropyKind::kGaussian;
  double lambda = 0.0;  // the Lagrange multiplier (ignored without cost advantages)
};

// Statistics of the policy at one point on a set of rows.
struct ActorStatistics {
  double objective = std::numeric_limits<double>::quiet_NaN();  // the problem's f
  double reward_surrogate = 0.0;                                // mean rho A_r (unclipped)
  double clipped_surrogate = 0.0;  // mean min(rho A, clip(rho) A), A the combined advantage
  double cost_surrogate = 0.0;     // mean (rho - 1) A_c (0 without cost advantages)
  double approx_kl = 0.0;          // mean (l_i - log pi(u_i|s_i)), the reference's early-stop KL
  double kl = 0.0;                 // exact mean KL(theta_old || theta)
  double clip_fraction = 0.0;      // share of rows with |rho - 1| > eps
  double entropy = 0.0;            // per SurrogateOptions::entropy
  std::int64_t rows = 0;
};

// Shared machinery: the data, theta_old's means (for the exact KL) and scratch.
class ActorObjectiveBase : public solvers::Problem {
 public:
  // policy: evaluated and overwritten at each x (holds theta_old on entry). batch: the rollout
  // (reward_advantages required; cost_advantages may be null). workspace: the network's scratch
  // (its threads do the work). Computes theta_old's means (one forward pass over the batch).
  ActorObjectiveBase(GaussianPolicy* policy, const UpdateBatch& batch, PolicyWorkspace* workspace);
  int NumParameters() const override { return static_cast<int>(policy_->num_parameters()); }

  const ActorStatistics& last() const { return last_; }  // of the last evaluation
  const std::vector<double>& old_parameters() const { return old_parameters_; }
  std::span<const float> old_log_std() const { return old_log_std_; }

 protected:
  // A set of rows: the whole batch, or a minibatch gathered into contiguous copies.
  struct Rows {
    const float* observations;
    const float* raw_actions;
    const float* log_probs;
    const float* reward_advantages;
    const float* cost_advantages;      // may be null
    const float* combined_advantages;  // may be null (only ClippedSurrogateProblem has them)
    const float* old_means;
    std::int64_t count;
  };
  Rows AllRows() const;
  Rows Gather(std::span<const std::int64_t> samples) const;
  // Loads x into the policy and runs the forward on the rows; leaves log pi (count) in
  // log_prob_, rho in ratio_ and the statistics but objective/entropy in *statistics. A second
  // call with the same x on the whole batch reuses the forward.
  void ForwardAt(const double* x, const Rows& rows, double clip_ratio,
                 ActorStatistics* statistics) const;
  // Writes to `gradient` (n doubles) d/d(theta) of
  //   sum_i weights_[i] log pi(u_i|s_i) + kl_weight KL(theta_old || theta) + log_std_extra .
  //   log_std
  // after ForwardAt on these rows (one backward pass).
  void GradientFrom(const Rows& rows, double kl_weight, double log_std_extra,
                    double* gradient) const;
  double Entropy(EntropyKind kind, const Rows& rows) const;

  GaussianPolicy* policy_;
  UpdateBatch batch_;
  PolicyWorkspace* workspace_;
  std::vector<double> old_parameters_;
  std::vector<float> old_log_std_;
  std::vector<float> old_means_;            // (rows x action_dim)
  std::vector<float> combined_advantages_;  // (rows) or empty
  mutable ActorStatistics last_;
  mutable std::vector<float> log_prob_;  // (count)
  mutable std::vector<double> ratio_;    // (count)
  mutable std::vector<double> weights_;  // (count) d(function)/d(log pi_i)
  mutable std::vector<double> log_std_gradient_;
  mutable std::vector<float> float_gradient_;  // (n)
  mutable std::vector<double> cached_x_;
  mutable bool cache_valid_ = false;
  // Minibatch copies.
  mutable std::vector<float> g_observations_, g_raw_actions_, g_log_probs_, g_reward_advantages_,
      g_cost_advantages_, g_combined_advantages_, g_old_means_;
};

class ClippedSurrogateProblem : public ActorObjectiveBase {
 public:
  ClippedSurrogateProblem(GaussianPolicy* policy, const UpdateBatch& batch,
                          const SurrogateOptions& options, PolicyWorkspace* workspace);
  std::string Name() const override { return "PPO clipped surrogate"; }
  bool Evaluate(const double* x, double* objective, double* gradient) const override;
  std::int64_t NumSamples() const override { return batch_.rows; }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override;
  // Every statistic at x on the whole batch, forward only (the policy is left at x).
  ActorStatistics Measure(const double* x) const;
  const SurrogateOptions& options() const { return options_; }

 private:
  bool Compute(const double* x, const Rows& rows, double* objective, double* gradient) const;
  SurrogateOptions options_;
};

struct TrustRegionOptions {
  double max_kl = 0.01;              // delta_KL
  double entropy_coefficient = 0.0;  // c_H
  EntropyKind entropy = EntropyKind::kGaussian;
  // J_c(theta_old): the measured mean episode cost of the rollout; limit: c_max (+ delta).
  double episode_cost = 0.0;
  double cost_limit = 0.0;
  double cost_surrogate_scale = 1.0;  // S
  bool recovery = false;              // minimise L_c s.t. KL <= delta_KL instead
  // > 0: box bounds theta_old +- parameter_box (MMA's moving asymptotes want bounds on
  // nonconvex problems); 0: unbounded.
  double parameter_box = 0.0;
};

class TrustRegionProblem : public ActorObjectiveBase {
 public:
  TrustRegionProblem(GaussianPolicy* policy, const UpdateBatch& batch,
                     const TrustRegionOptions& options, PolicyWorkspace* workspace);
  std::string Name() const override {
    return options_.recovery ? "PPO trust-region recovery" : "PPO trust region";
  }
  bool Evaluate(const double* x, double* objective, double* gradient) const override;
  bool HasBounds() const override { return options_.parameter_box > 0.0; }
  void Bounds(double* lower, double* upper) const override;
  // g_0 (KL) and, with cost advantages and not in recovery, g_1 (cost).
  int NumInequalityConstraints() const override { return has_cost_constraint() ? 2 : 1; }
  bool EvaluateInequalities(const double* x, double* values, double* jacobian) const override;
  ActorStatistics Measure(const double* x) const;
  const TrustRegionOptions& options() const { return options_; }
  bool has_cost_constraint() const {
    return batch_.cost_advantages != nullptr && !options_.recovery;
  }

 private:
  TrustRegionOptions options_;
};

}  // namespace rlsf::policy
