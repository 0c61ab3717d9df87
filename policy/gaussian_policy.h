#pragma once
// A diagonal Gaussian policy with a state-independent log-std and its mean from an Mlp, acting in
// a normalised action space and mapped to the environment's box:
//
//   u ~ N(mu(s), diag(sigma^2)),  mu(s) = Mlp(s) (action_dim outputs),  sigma = exp(log_std)
//   y = tanh(u)             (ActionSquash::kTanh: the RLSF reference)
//   y = clip(u, -1, 1)      (ActionSquash::kClip: what PPO on Pendulum usually uses)
//   env action = low + (y + 1) / 2 * (high - low)      (per dimension; the box must be finite)
//
// The learner keeps u, the "raw action" (the sample before the squash), never the squashed one:
// log-probabilities are then evaluated exactly at u and do not lose precision where tanh(u) is
// close to +-1 (the reference stores tanh(u) and inverts it with atanh(y +- 1e-6)).
//
// Log-probability of a raw action (natural log, per row):
//   log pi(u|s) = sum_j [ -z_j^2 / 2 - log_std_j - log(2 pi) / 2 ],   z_j = (u_j - mu_j) / sigma_j
//                 - sum_j log(1 - tanh(u_j)^2)                       (kTanh only)
// so that with kTanh it is the density of y = tanh(u) in normalised units (no log of the box's
// half-widths: a constant that cancels in every ratio), and with kClip the density of u (the
// usual convention: clipping is ignored). The tanh term is computed stably as
//   log(1 - tanh(u)^2) = 2 (log 2 - u - softplus(-2u)).
// Entropy: two definitions, both available (EntropyKind in policy/objectives.h):
//   GaussianEntropy(): of the pre-squash Gaussian, sum_j log_std_j + action_dim (1 + log 2 pi) / 2,
//     the same for every state (OmniSafe and SB3 use this one);
//   the sample estimate -mean_i log pi(u_i|s_i) over a batch (what the reference computes).
//
// Parameters (flat, num_parameters()): the mean network's in the Mlp layout (core/mlp.h), then
// log_std (action_dim). Gradients use the same layout.
//
// Shapes: observations (batch x obs_dim) float, row-major, already normalised; raw actions and
// means (batch x action_dim) float; log-probabilities (batch) float; environment actions
// (batch x action_dim) double (what envs::VectorEnv::Step takes).
//
// Threads: a const GaussianPolicy may be used by many threads at once, each with its own
// PolicyWorkspace.

#include <cstdint>
#include <iosfwd>
#include <span>
#include <string>
#include <vector>

#include "core/mlp.h"
#include "core/random.h"

namespace rlsf::policy {

enum class ActionSquash { kTanh, kClip };
// "tanh", "clip"; ParseActionSquash throws InputError(field, name, "tanh or clip").
std::string ActionSquashName(ActionSquash squash);
ActionSquash ParseActionSquash(const std::string& name, const std::string& field = "squash");

struct GaussianPolicyOptions {
  std::vector<int> hidden_sizes = {64, 64};
  Activation activation = Activation::kRelu;
  // Default kClip: on Pendulum with RLtools' PPO setting (bench/policy/pendulum_squash.cpp, 10
  // seeds, 307,200 env steps) the mean final return was -179 with kClip and std 2, -185 with
  // kClip and std 1, -184 with kTanh and std 2, and -228 with kTanh and std 1 (one seed stuck at
  // -423). ReferencePolicyOptions() (the RLSF reference, for the MuJoCo tasks) uses kTanh.
  ActionSquash squash = ActionSquash::kClip;
  // sigma at the start, in normalised action units (the box mapped to [-1, 1]): log_std starts at
  // log(initial_std). 1.0 = the reference's log-std 0; RLtools' Pendulum setting uses 2.0.
  double initial_std = 1.0;
  MlpInitOptions init;  // the mean network's initialisation (default Xavier uniform, bias 0.01)
};
// The RLSF reference: 3 x 256 ReLU, tanh squash, log-std 0, Xavier-uniform weights, bias 0.01.
GaussianPolicyOptions ReferencePolicyOptions();

// Scratch for one thread's calls; grown to the largest batch seen, never shrunk.
struct PolicyWorkspace {
  PolicyWorkspace() = default;
  explicit PolicyWorkspace(const MlpWorkspace::Options& options) : mlp(options) {}
  MlpWorkspace mlp;
  std::vector<float> means;          // (batch x action_dim) of the last Forward
  std::vector<float> mean_gradient;  // (batch x action_dim), for Backward
  std::vector<float> noise;          // (batch x action_dim), for Sample
  // Who ran the last Forward: GaussianPolicy::Forward resets it, the objectives of
  // policy/objectives.h set it to themselves to cache a forward pass between evaluations.
  const void* forward_owner = nullptr;
};

// log(1 - tanh(u)^2), stable for every finite u.
double LogOneMinusTanhSquared(double u);

class GaussianPolicy {
 public:
  GaussianPolicy() = default;  // empty; assign or Read one before use
  // action_low/high: (action_dim) finite values with low < high (else InputError naming
  // "action bounds"); obs_dim >= 1. Initialises the mean network from `init_rng`.
  GaussianPolicy(int obs_dim, std::span<const double> action_low,
                 std::span<const double> action_high, const GaussianPolicyOptions& options,
                 Rng* init_rng);

  int obs_dim() const { return mean_network_.input_size(); }
  int action_dim() const { return mean_network_.output_size(); }
  ActionSquash squash() const { return squash_; }
  const std::vector<double>& action_low() const { return action_low_; }
  const std::vector<double>& action_high() const { return action_high_; }
  const Mlp& mean_network() const { return mean_network_; }
  Mlp& mutable_mean_network() { return mean_network_; }
  std::span<const float> log_std() const { return log_std_; }
  std::span<float> mutable_log_std() { return log_std_; }

  // Flat parameters (layout above): the solver layer works on double, one conversion each way.
  std::size_t num_parameters() const { return mean_network_.num_parameters() + log_std_.size(); }
  std::size_t log_std_offset() const { return mean_network_.num_parameters(); }
  void GetParameters(std::span<double> parameters) const;
  void SetParameters(std::span<const double> parameters);
  std::vector<double> Parameters() const;

  // --- Acting (no gradients) ---
  // Samples u = mu + sigma * eps (eps ~ N(0, I) from `rng`, row by row, dimension by dimension):
  // raw_actions (batch x action_dim), log_probs (batch), env_actions (batch x action_dim).
  // log_probs and env_actions may be null.
  void Sample(const float* observations, int batch, Rng* rng, PolicyWorkspace* workspace,
              float* raw_actions, float* log_probs, double* env_actions) const;
  // The deterministic action: the box image of tanh(mu) (kTanh) or clip(mu) (kClip).
  void DeterministicAction(const float* observations, int batch, PolicyWorkspace* workspace,
                           double* env_actions) const;
  // Raw actions (batch x action_dim) -> environment actions (batch x action_dim).
  void ToEnvActions(const float* raw_actions, int batch, double* env_actions) const;

  // --- Evaluation with gradients (the PPO objectives) ---
  // Means into workspace->means (batch x action_dim), keeping what Backward needs.
  void Forward(const float* observations, int batch, PolicyWorkspace* workspace) const;
  // log pi(u_i|s_i) for the raw actions, from the means of the last Forward on these observations.
  void LogProb(const float* raw_actions, int batch, const PolicyWorkspace& workspace,
               float* log_probs) const;
  // After Forward(observations, batch, workspace): given d(loss)/d(means) in
  // workspace->mean_gradient (batch x action_dim) and d(loss)/d(log_std) (action_dim, double),
  // writes d(loss)/d(parameters) (num_parameters() floats, the flat layout) to `gradient`.
  void Backward(const float* observations, int batch, std::span<const double> log_std_gradient,
                PolicyWorkspace* workspace, float* gradient) const;
  // Gradient of sum_i weights_i log pi(u_i|s_i) (u fixed: the likelihood-ratio form PPO uses)
  // after Forward on these observations: one Backward.
  void LogProbGradient(const float* observations, const float* raw_actions, const double* weights,
                       int batch, PolicyWorkspace* workspace, float* gradient) const;
  // Gradient of sum_i weights_i log pi(a_i|s_i) along the reparameterised sample
  // u_i = mu(s_i) + sigma * eps_i (eps fixed): here the tanh term depends on the parameters,
  // d/dmu_j = 2 tanh(u_j), d/dlog_std_j = -1 + 2 tanh(u_j) sigma_j eps_j (kTanh). For
  // SAC-style objectives and for testing the tanh correction's gradient. Also writes the
  // log-probabilities (batch) when log_probs is not null. After Forward on these observations.
  void ReparameterizedLogProbGradient(const float* observations, const float* noise,
                                      const double* weights, int batch, PolicyWorkspace* workspace,
                                      float* gradient, float* log_probs) const;

  // Entropy of the pre-squash Gaussian (the same for every state) and its gradient: zero for the
  // network, one for each log_std entry.
  double GaussianEntropy() const;

  // Mean KL(old || this) over rows between the pre-squash Gaussians (also the KL of the squashed
  // policies: tanh is a bijection), given the old means (rows x action_dim) and log-std, and this
  // policy's means (rows x action_dim).
  double MeanKl(const float* old_means, std::span<const float> old_log_std, const float* means,
                int rows) const;

  // Binary serialisation: the box, the squash, the mean network and log_std. Read throws
  // InputError on a corrupt stream; ReadParameters also when the architecture differs.
  void Write(std::ostream& out) const;
  static GaussianPolicy Read(std::istream& in);
  void ReadParameters(std::istream& in);

  // Floating-point operations of one Sample call (the network's forward; the sampling itself is
  // not counted).
  double SampleFlops(int batch) const { return mean_network_.ForwardFlops(batch); }

 private:
  double ToBox(int j, double y) const {
    return action_low_[j] + 0.5 * (y + 1.0) * (action_high_[j] - action_low_[j]);
  }
  double Squash(double u) const;

  Mlp mean_network_;
  std::vector<float> log_std_;
  std::vector<double> action_low_, action_high_;
  ActionSquash squash_ = ActionSquash::kClip;
};

}  // namespace rlsf::policy
