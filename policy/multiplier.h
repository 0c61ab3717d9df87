#pragma once
// The Lagrange multiplier lambda of PPO-Lagrangian, by one of three rules, always capped:
// lambda() is in [0, cap] (reference cap 5). The actor uses (A_r - lambda A_c) / (1 + lambda).
// J below is the rollout's mean undiscounted episode cost and d the limit (c_max, or c_max + delta
// for RLSF with a threshold bonus).
//
// (a) kGradientAscent: projected gradient ascent on the dual,
//       lambda <- min(cap, max(0, lambda + eta (J - d)))
//     (eta = gradient_ascent_learning_rate; lambda starts at initial_lambda).
//
// (b) kSoftplusAdam, the reference (a fork of SIM-RL's PPO_lag): lambda = min(cap, softplus(rho)),
//     rho starts at initial_rho (0: lambda = ln 2) and takes one Adam step (lr 0.01,
//     beta 0.9 / 0.999, eps 1e-8, PyTorch's form) per update on
//       loss(rho) = softplus(rho) * mean_i (target - V_c(s_i)),
//       d loss / d rho = sigmoid(rho) * mean_i (target - V_c(s_i)),
//     over every state of the rollout, with V_c the cost critic after this update's critic fit,
//     and the per-state target
//       target = d * (1 - gamma_c^T) / ((1 - gamma_c) * T),
//     T the episode horizon (max episode length), gamma_c the cost discount: the discounted cost
//     value of a state in an episode that spends the budget d evenly over its T steps. This is the
//     reference code's formula (cost_limit * (1 - gamma^T) / (1 - gamma) / T); RLSF_SPEC.md
//     section 6 writes it without the factor d, which would make the hard-constraint target
//     (d = 0) positive. V_c above target (violation) makes the mean negative and rho rises.
//     As in the reference the cap applies to lambda, not to rho.
//
// (c) kPid, PID Lagrangian (Stooke, Achiam and Abbeel 2020) in OmniSafe's discrete form
//     (PIDLagrangian.pid_update), once per update with e = J - d:
//       I     <- max(0, I + Ki e)                          (I starts at initial_integral, 0.001)
//       P     <- a_p P + (1 - a_p) e                       (an EMA of the error; a_p = 0.95)
//       C     <- a_d C + (1 - a_d) J                       (an EMA of the cost itself; a_d = 0.95)
//       D      = max(0, C - C_hist[0])                     (C_hist: the last d_delay = 10 values of
//                                                           C, oldest first, starting as {0})
//       lambda = min(cap, max(0, Kp P + I + Kd D)),        then C is appended to C_hist
//     with Kp 0.1, Ki 0.01, Kd 0.01. OmniSafe's conventions kept: the derivative acts on the
//     (smoothed) cost only and only when it rises; the integral is kept non-negative; the
//     proportional term uses the smoothed error. OmniSafe's sum_norm (the (1 + lambda)
//     normalisation of the actor advantage) is what every rule here uses; its diff_norm is not
//     offered; its penalty_max (100) is replaced by our cap.
//
// A rollout in which no episode finished has no J (NaN): rules (a) and (c) then leave their state
// as it is. Everything is checkpointable (Write/Read).

#include <cstdint>
#include <deque>
#include <iosfwd>
#include <limits>
#include <span>
#include <string>

namespace rlsf::policy {

enum class MultiplierRule { kGradientAscent, kSoftplusAdam, kPid };
// "gradient-ascent", "softplus-adam", "pid"
std::string MultiplierRuleName(MultiplierRule rule);
MultiplierRule ParseMultiplierRule(const std::string& name,
                                   const std::string& field = "multiplier.rule");

struct MultiplierOptions {
  MultiplierRule rule = MultiplierRule::kSoftplusAdam;
  double cap = 5.0;
  // (a)
  double gradient_ascent_learning_rate = 0.035;  // OmniSafe's lambda_lr, here a plain step size
  double initial_lambda = 0.0;
  // (b)
  double initial_rho = 0.0;
  double rho_learning_rate = 0.01;
  double rho_beta1 = 0.9;
  double rho_beta2 = 0.999;
  double rho_epsilon = 1e-8;
  // (c)
  double kp = 0.1;
  double ki = 0.01;
  double kd = 0.01;
  int d_delay = 10;
  double p_ema_alpha = 0.95;
  double d_ema_alpha = 0.95;
  double initial_integral = 0.001;  // OmniSafe's lagrangian_multiplier_init
};

struct MultiplierInputs {
  double episode_cost = std::numeric_limits<double>::quiet_NaN();  // J (rules a, c)
  double cost_limit = 0.0;                                         // d
  // Rule b: V_c(s) over the rollout's states after the critic fit, the cost discount and the
  // episode horizon T of its target.
  std::span<const float> cost_values;
  double cost_gamma = 0.99;
  int horizon = 1000;
};

// d (1 - gamma^T) / ((1 - gamma) T); d when gamma = 1.
double ReferenceCostValueTarget(double cost_limit, double cost_gamma, int horizon);

class LagrangeMultiplier {
 public:
  LagrangeMultiplier() : LagrangeMultiplier(MultiplierOptions()) {}
  explicit LagrangeMultiplier(const MultiplierOptions& options);  // InputError on bad values

  const MultiplierOptions& options() const { return options_; }
  MultiplierRule rule() const { return options_.rule; }
  // Rule b reads V_c after the critic fit (policy::Agent updates it after the policy); rules a
  // and c read only J (policy::Agent updates them before the policy, as OmniSafe does).
  bool UsesCostValues() const { return options_.rule == MultiplierRule::kSoftplusAdam; }

  double lambda() const;  // in [0, cap]: what the actor uses
  void Update(const MultiplierInputs& inputs);
  int updates() const { return updates_; }

  // State, for reports and tests.
  double rho() const { return rho_; }                          // (b)
  double uncapped_lambda() const;                              // before the cap
  double pid_integral() const { return integral_; }            // (c) I
  double pid_proportional() const { return proportional_; }    // (c) P (the smoothed error)
  double pid_derivative() const { return derivative_; }        // (c) D of the last update
  double pid_smoothed_cost() const { return smoothed_cost_; }  // (c) C

  void Write(std::ostream& out) const;
  void Read(std::istream& in);  // InputError on a corrupt stream or another rule

 private:
  MultiplierOptions options_;
  int updates_ = 0;
  double lambda_ = 0.0;  // (a) and (c): the current (capped) value
  // (b)
  double rho_ = 0.0, rho_m_ = 0.0, rho_v_ = 0.0;
  std::int64_t rho_step_ = 0;
  // (c)
  double integral_ = 0.0, proportional_ = 0.0, smoothed_cost_ = 0.0, derivative_ = 0.0;
  double pid_output_ = 0.0;
  std::deque<double> cost_history_;
};

}  // namespace rlsf::policy
