#include "policy/value_function.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::policy {

ValueFunctionOptions ReferenceValueFunctionOptions() {
  ValueFunctionOptions options;
  options.hidden_sizes = {256, 256, 256};
  options.activation = Activation::kRelu;
  options.init.weight_init = WeightInit::kXavierUniform;
  options.init.bias = 0.01;
  return options;
}

ValueFunction::ValueFunction(int obs_dim, const ValueFunctionOptions& options, Rng* init_rng) {
  if (obs_dim < 1) throw InputError("obs_dim", std::to_string(obs_dim), "at least 1");
  MlpSpec spec;
  spec.input_size = obs_dim;
  spec.hidden_sizes = options.hidden_sizes;
  spec.output_size = 1;
  spec.hidden_activation = options.activation;
  network_ = Mlp(spec);
  RLSF_CHECK(init_rng != nullptr);
  network_.Initialize(options.init, init_rng);
}

ValueFunction::ValueFunction(Mlp network) : network_(std::move(network)) {
  if (network_.output_size() != 1) {
    throw InputError("value network", network_.Describe(), "a network with one output");
  }
}

ValueLossProblem::ValueLossProblem(ValueFunction* critic, const float* observations,
                                   const float* targets, std::int64_t rows, MlpWorkspace* workspace,
                                   std::string name)
    : critic_(critic),
      observations_(observations),
      targets_(targets),
      rows_(rows),
      workspace_(workspace),
      name_(std::move(name)) {
  RLSF_CHECK(critic_ != nullptr && workspace_ != nullptr);
  if (rows_ < 1) throw InputError(name_, "no rows", "at least one state to fit");
  RLSF_CHECK(rows_ <= std::numeric_limits<int>::max());
}

double ValueLossProblem::Loss(const float* observations, const float* targets, std::int64_t rows,
                              double* gradient) const {
  const int batch = static_cast<int>(rows);
  if (values_.size() < static_cast<std::size_t>(rows)) values_.resize(rows);
  critic_->network().Forward(observations, batch, workspace_, values_.data());
  double sum = 0.0;
  const double scale = 1.0 / static_cast<double>(rows);
  if (gradient != nullptr && value_gradient_.size() < static_cast<std::size_t>(rows)) {
    value_gradient_.resize(rows);
  }
  for (std::int64_t i = 0; i < rows; ++i) {
    const double error = static_cast<double>(values_[i]) - targets[i];
    sum += error * error;
    if (gradient != nullptr) value_gradient_[i] = static_cast<float>(2.0 * error * scale);
  }
  if (gradient != nullptr) {
    const std::size_t n = critic_->num_parameters();
    parameter_gradient_.resize(n);
    critic_->network().Backward(observations, value_gradient_.data(), batch, workspace_,
                                parameter_gradient_.data(), GradientMode::kOverwrite);
    for (std::size_t k = 0; k < n; ++k) gradient[k] = parameter_gradient_[k];
  }
  return sum * scale;
}

bool ValueLossProblem::Evaluate(const double* x, double* objective, double* gradient) const {
  critic_->mutable_network().SetParameters(std::span<const double>(x, critic_->num_parameters()));
  *objective = Loss(observations_, targets_, rows_, gradient);
  return std::isfinite(*objective);
}

bool ValueLossProblem::EvaluateSamples(const double* x, std::span<const std::int64_t> samples,
                                       double* objective, double* gradient) const {
  critic_->mutable_network().SetParameters(std::span<const double>(x, critic_->num_parameters()));
  const int dim = critic_->obs_dim();
  const std::size_t count = samples.size();
  gathered_observations_.resize(count * dim);
  gathered_targets_.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::int64_t row = samples[i];
    std::memcpy(gathered_observations_.data() + i * dim, observations_ + row * dim,
                sizeof(float) * dim);
    gathered_targets_[i] = targets_[row];
  }
  *objective = Loss(gathered_observations_.data(), gathered_targets_.data(),
                    static_cast<std::int64_t>(count), gradient);
  return std::isfinite(*objective);
}

double ValueLossProblem::CurrentLoss() const {
  return Loss(observations_, targets_, rows_, nullptr);
}

std::span<const float> ValueLossProblem::last_values() const {
  return std::span<const float>(values_).first(
      std::min(values_.size(), static_cast<std::size_t>(rows_)));
}

}  // namespace rlsf::policy
