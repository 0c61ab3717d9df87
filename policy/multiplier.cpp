#include "policy/multiplier.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::policy {
namespace {

double Softplus(double x) {
  return x > 0.0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}
double Sigmoid(double x) {
  if (x >= 0.0) return 1.0 / (1.0 + std::exp(-x));
  const double e = std::exp(x);
  return e / (1.0 + e);
}

void RequireFinite(const char* field, double value, bool positive) {
  if (!std::isfinite(value) || (positive ? !(value > 0.0) : !(value >= 0.0))) {
    throw InputError(field, fmt::format("{}", value),
                     positive ? "a positive finite value" : "a finite value >= 0");
  }
}

}  // namespace

std::string MultiplierRuleName(MultiplierRule rule) {
  switch (rule) {
    case MultiplierRule::kGradientAscent:
      return "gradient-ascent";
    case MultiplierRule::kSoftplusAdam:
      return "softplus-adam";
    case MultiplierRule::kPid:
      return "pid";
  }
  return "unknown";
}

MultiplierRule ParseMultiplierRule(const std::string& name, const std::string& field) {
  for (const MultiplierRule rule :
       {MultiplierRule::kGradientAscent, MultiplierRule::kSoftplusAdam, MultiplierRule::kPid}) {
    if (name == MultiplierRuleName(rule)) return rule;
  }
  throw InputError(field, name, "gradient-ascent, softplus-adam or pid");
}

double ReferenceCostValueTarget(double cost_limit, double cost_gamma, int horizon) {
  if (horizon < 1) throw InputError("horizon", std::to_string(horizon), "at least 1");
  if (cost_gamma == 1.0) return cost_limit;
  return cost_limit * (1.0 - std::pow(cost_gamma, horizon)) / (1.0 - cost_gamma) / horizon;
}

LagrangeMultiplier::LagrangeMultiplier(const MultiplierOptions& options) : options_(options) {
  RequireFinite("multiplier.cap", options.cap, false);
  RequireFinite("multiplier.gradient_ascent_learning_rate", options.gradient_ascent_learning_rate,
                false);
  RequireFinite("multiplier.initial_lambda", options.initial_lambda, false);
  if (!std::isfinite(options.initial_rho)) {
    throw InputError("multiplier.initial_rho", fmt::format("{}", options.initial_rho),
                     "a finite value");
  }
  RequireFinite("multiplier.rho_learning_rate", options.rho_learning_rate, false);
  RequireFinite("multiplier.kp", options.kp, false);
  RequireFinite("multiplier.ki", options.ki, false);
  RequireFinite("multiplier.kd", options.kd, false);
  RequireFinite("multiplier.initial_integral", options.initial_integral, false);
  if (options.d_delay < 1) {
    throw InputError("multiplier.d_delay", std::to_string(options.d_delay), "at least 1");
  }
  for (const auto& [field, alpha] : {std::pair{"multiplier.p_ema_alpha", options.p_ema_alpha},
                                     std::pair{"multiplier.d_ema_alpha", options.d_ema_alpha},
                                     std::pair{"multiplier.rho_beta1", options.rho_beta1},
                                     std::pair{"multiplier.rho_beta2", options.rho_beta2}}) {
    if (!(alpha >= 0.0 && alpha < 1.0)) {
      throw InputError(field, fmt::format("{}", alpha), "a value in [0, 1)");
    }
  }
  lambda_ = std::min(options.initial_lambda, options.cap);
  rho_ = options.initial_rho;
  integral_ = options.initial_integral;
  cost_history_.assign(1, 0.0);
  if (options.rule == MultiplierRule::kPid) lambda_ = 0.0;  // OmniSafe's _cost_penalty starts 0
}

double LagrangeMultiplier::uncapped_lambda() const {
  switch (options_.rule) {
    case MultiplierRule::kSoftplusAdam:
      return Softplus(rho_);
    case MultiplierRule::kPid:
      return std::max(0.0, pid_output_);
    case MultiplierRule::kGradientAscent:
      break;
  }
  return lambda_;
}

double LagrangeMultiplier::lambda() const {
  if (options_.rule == MultiplierRule::kSoftplusAdam) return std::min(Softplus(rho_), options_.cap);
  return lambda_;
}

void LagrangeMultiplier::Update(const MultiplierInputs& inputs) {
  switch (options_.rule) {
    case MultiplierRule::kGradientAscent: {
      if (std::isnan(inputs.episode_cost)) return;
      const double step =
          options_.gradient_ascent_learning_rate * (inputs.episode_cost - inputs.cost_limit);
      lambda_ = std::clamp(lambda_ + step, 0.0, options_.cap);
      break;
    }
    case MultiplierRule::kSoftplusAdam: {
      if (inputs.cost_values.empty()) return;
      const double target =
          ReferenceCostValueTarget(inputs.cost_limit, inputs.cost_gamma, inputs.horizon);
      double sum = 0.0;
      for (const float v : inputs.cost_values) sum += target - static_cast<double>(v);
      const double mean_deviation = sum / static_cast<double>(inputs.cost_values.size());
      const double gradient = Sigmoid(rho_) * mean_deviation;
      // PyTorch's Adam: m, v with bias corrections; step lr * m_hat / (sqrt(v_hat) + eps).
      ++rho_step_;
      rho_m_ = options_.rho_beta1 * rho_m_ + (1.0 - options_.rho_beta1) * gradient;
      rho_v_ = options_.rho_beta2 * rho_v_ + (1.0 - options_.rho_beta2) * gradient * gradient;
      const double m_hat = rho_m_ / (1.0 - std::pow(options_.rho_beta1, rho_step_));
      const double v_hat = rho_v_ / (1.0 - std::pow(options_.rho_beta2, rho_step_));
      rho_ -= options_.rho_learning_rate * m_hat / (std::sqrt(v_hat) + options_.rho_epsilon);
      break;
    }
    case MultiplierRule::kPid: {
      if (std::isnan(inputs.episode_cost)) return;
      const double error = inputs.episode_cost - inputs.cost_limit;
      integral_ = std::max(0.0, integral_ + options_.ki * error);
      proportional_ = options_.p_ema_alpha * proportional_ + (1.0 - options_.p_ema_alpha) * error;
      smoothed_cost_ = options_.d_ema_alpha * smoothed_cost_ +
                       (1.0 - options_.d_ema_alpha) * inputs.episode_cost;
      derivative_ = std::max(0.0, smoothed_cost_ - cost_history_.front());
      pid_output_ = options_.kp * proportional_ + integral_ + options_.kd * derivative_;
      lambda_ = std::clamp(pid_output_, 0.0, options_.cap);
      cost_history_.push_back(smoothed_cost_);
      while (static_cast<int>(cost_history_.size()) > options_.d_delay) cost_history_.pop_front();
      break;
    }
  }
  ++updates_;
}

void LagrangeMultiplier::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("rlsf.lagrange_multiplier.v1");
  writer.Pod<std::int32_t>(static_cast<std::int32_t>(options_.rule));
  writer.Pod<std::int32_t>(updates_);
  writer.Pod(lambda_);
  writer.Pod(rho_);
  writer.Pod(rho_m_);
  writer.Pod(rho_v_);
  writer.Pod(rho_step_);
  writer.Pod(integral_);
  writer.Pod(proportional_);
  writer.Pod(smoothed_cost_);
  writer.Pod(derivative_);
  writer.Pod(pid_output_);
  writer.Vector(std::vector<double>(cost_history_.begin(), cost_history_.end()));
}

void LagrangeMultiplier::Read(std::istream& in) {
  BinaryReader reader(in, "lagrange multiplier");
  reader.ExpectTag("rlsf.lagrange_multiplier.v1");
  const auto rule = reader.Pod<std::int32_t>("rule");
  if (rule != static_cast<std::int32_t>(options_.rule)) {
    throw InputError("lagrange multiplier", "rule " + std::to_string(rule),
                     "the configured rule " + MultiplierRuleName(options_.rule));
  }
  updates_ = reader.Pod<std::int32_t>("updates");
  lambda_ = reader.Pod<double>("lambda");
  rho_ = reader.Pod<double>("rho");
  rho_m_ = reader.Pod<double>("rho_m");
  rho_v_ = reader.Pod<double>("rho_v");
  rho_step_ = reader.Pod<std::int64_t>("rho_step");
  integral_ = reader.Pod<double>("integral");
  proportional_ = reader.Pod<double>("proportional");
  smoothed_cost_ = reader.Pod<double>("smoothed_cost");
  derivative_ = reader.Pod<double>("derivative");
  pid_output_ = reader.Pod<double>("pid_output");
  const auto history = reader.Vector<double>("cost_history", 1 << 20);
  if (history.empty()) reader.Corrupt("cost_history", "empty");
  cost_history_.assign(history.begin(), history.end());
}

}  // namespace rlsf::policy
