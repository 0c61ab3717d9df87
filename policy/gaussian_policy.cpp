#include "policy/gaussian_policy.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <istream>
#include <numbers>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::policy {
namespace {

constexpr double kHalfLogTwoPi = 0.91893853320467274178;  // log(2 pi) / 2

double Softplus(double x) {
  return x > 0.0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}

template <typename T>
void Grow(std::vector<T>* values, std::size_t size) {
  if (values->size() < size) values->resize(size);
}

}  // namespace

std::string ActionSquashName(ActionSquash squash) {
  return squash == ActionSquash::kTanh ? "tanh" : "clip";
}

ActionSquash ParseActionSquash(const std::string& name, const std::string& field) {
  if (name == "tanh") return ActionSquash::kTanh;
  if (name == "clip") return ActionSquash::kClip;
  throw InputError(field, name, "tanh or clip");
}

GaussianPolicyOptions ReferencePolicyOptions() {
  GaussianPolicyOptions options;
  options.hidden_sizes = {256, 256, 256};
  options.activation = Activation::kRelu;
  options.squash = ActionSquash::kTanh;
  options.initial_std = 1.0;
  options.init.weight_init = WeightInit::kXavierUniform;
  options.init.bias = 0.01;
  return options;
}

double LogOneMinusTanhSquared(double u) {
  // 1 - tanh(u)^2 = 4 / (e^u + e^-u)^2, so log(...) = 2 (log 2 - u - log(1 + e^-2u)).
  return 2.0 * (std::numbers::ln2 - u - Softplus(-2.0 * u));
}

GaussianPolicy::GaussianPolicy(int obs_dim, std::span<const double> action_low,
                               std::span<const double> action_high,
                               const GaussianPolicyOptions& options, Rng* init_rng)
    : squash_(options.squash) {
  if (obs_dim < 1) throw InputError("obs_dim", std::to_string(obs_dim), "at least 1");
  if (action_low.empty() || action_low.size() != action_high.size()) {
    throw InputError(
        "action bounds",
        fmt::format("{} low and {} high values", action_low.size(), action_high.size()),
        "the same number (at least 1) of each");
  }
  for (std::size_t j = 0; j < action_low.size(); ++j) {
    if (!std::isfinite(action_low[j]) || !std::isfinite(action_high[j]) ||
        !(action_low[j] < action_high[j])) {
      throw InputError(fmt::format("action bounds[{}]", j),
                       fmt::format("[{}, {}]", action_low[j], action_high[j]),
                       "finite bounds with low < high");
    }
  }
  if (!(options.initial_std > 0.0) || !std::isfinite(options.initial_std)) {
    throw InputError("policy.initial_std", fmt::format("{}", options.initial_std),
                     "a positive finite standard deviation");
  }
  action_low_.assign(action_low.begin(), action_low.end());
  action_high_.assign(action_high.begin(), action_high.end());
  MlpSpec spec;
  spec.input_size = obs_dim;
  spec.hidden_sizes = options.hidden_sizes;
  spec.output_size = static_cast<int>(action_low.size());
  spec.hidden_activation = options.activation;
  mean_network_ = Mlp(spec);
  RLSF_CHECK(init_rng != nullptr);
  mean_network_.Initialize(options.init, init_rng);
  log_std_.assign(action_low.size(), static_cast<float>(std::log(options.initial_std)));
}

void GaussianPolicy::GetParameters(std::span<double> parameters) const {
  RLSF_CHECK(parameters.size() == num_parameters());
  const std::size_t n = mean_network_.num_parameters();
  mean_network_.GetParameters(parameters.subspan(0, n));
  for (std::size_t j = 0; j < log_std_.size(); ++j) parameters[n + j] = log_std_[j];
}

void GaussianPolicy::SetParameters(std::span<const double> parameters) {
  RLSF_CHECK(parameters.size() == num_parameters());
  const std::size_t n = mean_network_.num_parameters();
  mean_network_.SetParameters(parameters.subspan(0, n));
  for (std::size_t j = 0; j < log_std_.size(); ++j) {
    log_std_[j] = static_cast<float>(parameters[n + j]);
  }
}

std::vector<double> GaussianPolicy::Parameters() const {
  std::vector<double> parameters(num_parameters());
  GetParameters(parameters);
  return parameters;
}

double GaussianPolicy::Squash(double u) const {
  return squash_ == ActionSquash::kTanh ? std::tanh(u) : std::clamp(u, -1.0, 1.0);
}

void GaussianPolicy::Forward(const float* observations, int batch,
                             PolicyWorkspace* workspace) const {
  RLSF_CHECK(workspace != nullptr);
  Grow(&workspace->means, static_cast<std::size_t>(batch) * action_dim());
  workspace->forward_owner = nullptr;
  mean_network_.Forward(observations, batch, &workspace->mlp, workspace->means.data());
}

void GaussianPolicy::Sample(const float* observations, int batch, Rng* rng,
                            PolicyWorkspace* workspace, float* raw_actions, float* log_probs,
                            double* env_actions) const {
  RLSF_CHECK(rng != nullptr && raw_actions != nullptr);
  Forward(observations, batch, workspace);
  const int a = action_dim();
  const float* means = workspace->means.data();
  for (int i = 0; i < batch; ++i) {
    double log_prob = 0.0;
    for (int j = 0; j < a; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      const double eps = rng->Normal();
      const double sigma = std::exp(static_cast<double>(log_std_[j]));
      const float u = static_cast<float>(means[k] + sigma * eps);
      raw_actions[k] = u;
      if (log_probs != nullptr) {
        // z from the stored (float) u, so that LogProb reproduces this value.
        const double z = (static_cast<double>(u) - means[k]) / sigma;
        log_prob += -0.5 * z * z - log_std_[j] - kHalfLogTwoPi;
        if (squash_ == ActionSquash::kTanh) log_prob -= LogOneMinusTanhSquared(u);
      }
      if (env_actions != nullptr) env_actions[k] = ToBox(j, Squash(u));
    }
    if (log_probs != nullptr) log_probs[i] = static_cast<float>(log_prob);
  }
}

void GaussianPolicy::DeterministicAction(const float* observations, int batch,
                                         PolicyWorkspace* workspace, double* env_actions) const {
  Forward(observations, batch, workspace);
  const int a = action_dim();
  for (int i = 0; i < batch; ++i) {
    for (int j = 0; j < a; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      env_actions[k] = ToBox(j, Squash(workspace->means[k]));
    }
  }
}

void GaussianPolicy::ToEnvActions(const float* raw_actions, int batch, double* env_actions) const {
  const int a = action_dim();
  for (int i = 0; i < batch; ++i) {
    for (int j = 0; j < a; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      env_actions[k] = ToBox(j, Squash(raw_actions[k]));
    }
  }
}

void GaussianPolicy::LogProb(const float* raw_actions, int batch, const PolicyWorkspace& workspace,
                             float* log_probs) const {
  const int a = action_dim();
  RLSF_CHECK(workspace.means.size() >= static_cast<std::size_t>(batch) * a);
  const float* means = workspace.means.data();
  for (int i = 0; i < batch; ++i) {
    double log_prob = 0.0;
    for (int j = 0; j < a; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      const double sigma = std::exp(static_cast<double>(log_std_[j]));
      const double z = (static_cast<double>(raw_actions[k]) - means[k]) / sigma;
      log_prob += -0.5 * z * z - log_std_[j] - kHalfLogTwoPi;
      if (squash_ == ActionSquash::kTanh) log_prob -= LogOneMinusTanhSquared(raw_actions[k]);
    }
    log_probs[i] = static_cast<float>(log_prob);
  }
}

void GaussianPolicy::Backward(const float* observations, int batch,
                              std::span<const double> log_std_gradient, PolicyWorkspace* workspace,
                              float* gradient) const {
  RLSF_CHECK(log_std_gradient.size() == log_std_.size());
  mean_network_.Backward(observations, workspace->mean_gradient.data(), batch, &workspace->mlp,
                         gradient, GradientMode::kOverwrite);
  const std::size_t offset = log_std_offset();
  for (std::size_t j = 0; j < log_std_.size(); ++j) {
    gradient[offset + j] = static_cast<float>(log_std_gradient[j]);
  }
}

void GaussianPolicy::LogProbGradient(const float* observations, const float* raw_actions,
                                     const double* weights, int batch, PolicyWorkspace* workspace,
                                     float* gradient) const {
  const int a = action_dim();
  Grow(&workspace->mean_gradient, static_cast<std::size_t>(batch) * a);
  std::vector<double> log_std_gradient(a, 0.0);
  const float* means = workspace->means.data();
  for (int i = 0; i < batch; ++i) {
    for (int j = 0; j < a; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      const double inverse_sigma = std::exp(-static_cast<double>(log_std_[j]));
      const double z = (static_cast<double>(raw_actions[k]) - means[k]) * inverse_sigma;
      // d log pi / d mu = z / sigma;  d log pi / d log_std = z^2 - 1.
      workspace->mean_gradient[k] = static_cast<float>(weights[i] * z * inverse_sigma);
      log_std_gradient[j] += weights[i] * (z * z - 1.0);
    }
  }
  Backward(observations, batch, log_std_gradient, workspace, gradient);
}

void GaussianPolicy::ReparameterizedLogProbGradient(const float* observations, const float* noise,
                                                    const double* weights, int batch,
                                                    PolicyWorkspace* workspace, float* gradient,
                                                    float* log_probs) const {
  const int a = action_dim();
  Grow(&workspace->mean_gradient, static_cast<std::size_t>(batch) * a);
  std::vector<double> log_std_gradient(a, 0.0);
  const float* means = workspace->means.data();
  const bool tanh = squash_ == ActionSquash::kTanh;
  for (int i = 0; i < batch; ++i) {
    double log_prob = 0.0;
    for (int j = 0; j < a; ++j) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      const double sigma = std::exp(static_cast<double>(log_std_[j]));
      const double eps = noise[k];
      const double u = means[k] + sigma * eps;
      // log N(u; mu, sigma) = -eps^2/2 - log_std - log(2 pi)/2 does not depend on mu; the
      // correction -log(1 - tanh(u)^2) has d/du = 2 tanh(u).
      log_prob += -0.5 * eps * eps - log_std_[j] - kHalfLogTwoPi;
      double d_du = 0.0;
      if (tanh) {
        log_prob -= LogOneMinusTanhSquared(u);
        d_du = 2.0 * std::tanh(u);
      }
      workspace->mean_gradient[k] = static_cast<float>(weights[i] * d_du);
      log_std_gradient[j] += weights[i] * (-1.0 + d_du * sigma * eps);
    }
    if (log_probs != nullptr) log_probs[i] = static_cast<float>(log_prob);
  }
  Backward(observations, batch, log_std_gradient, workspace, gradient);
}

double GaussianPolicy::GaussianEntropy() const {
  double entropy = 0.0;
  for (const float log_std : log_std_) entropy += log_std + 0.5 + kHalfLogTwoPi;
  return entropy;
}

double GaussianPolicy::MeanKl(const float* old_means, std::span<const float> old_log_std,
                              const float* means, int rows) const {
  const int a = action_dim();
  RLSF_CHECK(old_log_std.size() == static_cast<std::size_t>(a));
  if (rows == 0) return 0.0;
  double sum = 0.0;
  for (int j = 0; j < a; ++j) {
    const double log_ratio = static_cast<double>(log_std_[j]) - old_log_std[j];
    const double old_variance = std::exp(2.0 * static_cast<double>(old_log_std[j]));
    const double inverse_variance = std::exp(-2.0 * static_cast<double>(log_std_[j]));
    double squares = 0.0;
    for (int i = 0; i < rows; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      const double d = static_cast<double>(old_means[k]) - means[k];
      squares += d * d;
    }
    sum += rows * (log_ratio + 0.5 * old_variance * inverse_variance - 0.5) +
           0.5 * squares * inverse_variance;
  }
  return sum / rows;
}

void GaussianPolicy::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("rlsf.gaussian_policy.v1");
  writer.Pod<std::int32_t>(squash_ == ActionSquash::kTanh ? 0 : 1);
  writer.Vector(action_low_);
  writer.Vector(action_high_);
  writer.Vector(log_std_);
  mean_network_.Write(out);
}

GaussianPolicy GaussianPolicy::Read(std::istream& in) {
  BinaryReader reader(in, "gaussian policy");
  reader.ExpectTag("rlsf.gaussian_policy.v1");
  GaussianPolicy policy;
  const auto squash = reader.Pod<std::int32_t>("squash");
  if (squash != 0 && squash != 1) reader.Corrupt("squash", std::to_string(squash));
  policy.squash_ = squash == 0 ? ActionSquash::kTanh : ActionSquash::kClip;
  policy.action_low_ = reader.Vector<double>("action_low", 1 << 16);
  policy.action_high_ = reader.Vector<double>("action_high", 1 << 16);
  policy.log_std_ = reader.Vector<float>("log_std", 1 << 16);
  policy.mean_network_ = Mlp::Read(in);
  if (policy.action_low_.size() != policy.log_std_.size() ||
      policy.action_high_.size() != policy.log_std_.size() ||
      static_cast<std::size_t>(policy.mean_network_.output_size()) != policy.log_std_.size()) {
    reader.Corrupt("action dimension", std::to_string(policy.log_std_.size()));
  }
  return policy;
}

void GaussianPolicy::ReadParameters(std::istream& in) {
  GaussianPolicy read = Read(in);
  if (!read.mean_network_.SameArchitecture(mean_network_) || read.squash_ != squash_) {
    throw InputError(
        "gaussian policy", read.mean_network_.Describe() + " " + ActionSquashName(read.squash_),
        "the configured policy " + mean_network_.Describe() + " " + ActionSquashName(squash_));
  }
  *this = std::move(read);
}

}  // namespace rlsf::policy
