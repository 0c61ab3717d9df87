#include "policy/objectives.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::policy {
namespace {

constexpr double kMaxLogRatio = 30.0;

template <typename T>
void Grow(std::vector<T>* values, std::size_t size) {
  if (values->size() < size) values->resize(size);
}

template <typename T>
void GatherRows(const T* from, int width, std::span<const std::int64_t> samples,
                std::vector<T>* to) {
  Grow(to, samples.size() * width);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    std::memcpy(to->data() + i * width, from + samples[i] * width, sizeof(T) * width);
  }
}

}  // namespace

std::string EntropyKindName(EntropyKind kind) {
  return kind == EntropyKind::kGaussian ? "gaussian" : "sample-estimate";
}

EntropyKind ParseEntropyKind(const std::string& name, const std::string& field) {
  if (name == "gaussian") return EntropyKind::kGaussian;
  if (name == "sample-estimate") return EntropyKind::kSampleEstimate;
  throw InputError(field, name, "gaussian or sample-estimate");
}

// ---------------------------------------------------------------------------------------------

ActorObjectiveBase::ActorObjectiveBase(GaussianPolicy* policy, const UpdateBatch& batch,
                                       PolicyWorkspace* workspace)
    : policy_(policy), batch_(batch), workspace_(workspace) {
  RLSF_CHECK(policy_ != nullptr && workspace_ != nullptr);
  if (batch_.rows < 1) throw InputError("rollout", "no rows", "at least one step to learn from");
  if (batch_.rows > std::numeric_limits<int>::max()) {
    throw InputError("rollout", std::to_string(batch_.rows) + " rows", "at most 2^31 - 1 rows");
  }
  if (batch_.obs_dim != policy_->obs_dim() || batch_.action_dim != policy_->action_dim()) {
    throw InputError(
        "rollout",
        fmt::format("observations of {} and actions of {} values", batch_.obs_dim,
                    batch_.action_dim),
        fmt::format("the policy's {} and {}", policy_->obs_dim(), policy_->action_dim()));
  }
  RLSF_CHECK(batch_.observations != nullptr && batch_.raw_actions != nullptr &&
             batch_.log_probs != nullptr && batch_.reward_advantages != nullptr);
  old_parameters_ = policy_->Parameters();
  old_log_std_.assign(policy_->log_std().begin(), policy_->log_std().end());
  const int rows = static_cast<int>(batch_.rows);
  policy_->Forward(batch_.observations, rows, workspace_);
  old_means_.assign(
      workspace_->means.begin(),
      workspace_->means.begin() + static_cast<std::ptrdiff_t>(rows) * batch_.action_dim);
  log_std_gradient_.assign(batch_.action_dim, 0.0);
  float_gradient_.resize(policy_->num_parameters());
}

ActorObjectiveBase::Rows ActorObjectiveBase::AllRows() const {
  return Rows{
      batch_.observations,    batch_.raw_actions,
      batch_.log_probs,       batch_.reward_advantages,
      batch_.cost_advantages, combined_advantages_.empty() ? nullptr : combined_advantages_.data(),
      old_means_.data(),      batch_.rows};
}

ActorObjectiveBase::Rows ActorObjectiveBase::Gather(std::span<const std::int64_t> samples) const {
  if (samples.empty()) return AllRows();
  GatherRows(batch_.observations, batch_.obs_dim, samples, &g_observations_);
  GatherRows(batch_.raw_actions, batch_.action_dim, samples, &g_raw_actions_);
  GatherRows(old_means_.data(), batch_.action_dim, samples, &g_old_means_);
  GatherRows(batch_.log_probs, 1, samples, &g_log_probs_);
  GatherRows(batch_.reward_advantages, 1, samples, &g_reward_advantages_);
  if (batch_.cost_advantages != nullptr) {
    GatherRows(batch_.cost_advantages, 1, samples, &g_cost_advantages_);
  }
  if (!combined_advantages_.empty()) {
    GatherRows(combined_advantages_.data(), 1, samples, &g_combined_advantages_);
  }
  cache_valid_ = false;  // the forward cache is for the whole batch only
  return Rows{g_observations_.data(),
              g_raw_actions_.data(),
              g_log_probs_.data(),
              g_reward_advantages_.data(),
              batch_.cost_advantages != nullptr ? g_cost_advantages_.data() : nullptr,
              combined_advantages_.empty() ? nullptr : g_combined_advantages_.data(),
              g_old_means_.data(),
              static_cast<std::int64_t>(samples.size())};
}

void ActorObjectiveBase::ForwardAt(const double* x, const Rows& rows, double clip_ratio,
                                   ActorStatistics* statistics) const {
  const std::size_t n = policy_->num_parameters();
  const int count = static_cast<int>(rows.count);
  const bool whole = rows.observations == batch_.observations;
  const bool cached = whole && cache_valid_ && workspace_->forward_owner == this &&
                      cached_x_.size() == n &&
                      std::memcmp(cached_x_.data(), x, n * sizeof(double)) == 0;
  if (!cached) {
    policy_->SetParameters(std::span<const double>(x, n));
    policy_->Forward(rows.observations, count, workspace_);
    Grow(&log_prob_, static_cast<std::size_t>(count));
    policy_->LogProb(rows.raw_actions, count, *workspace_, log_prob_.data());
    workspace_->forward_owner = this;
    if (whole) {
      cached_x_.assign(x, x + n);
      cache_valid_ = true;
    } else {
      cache_valid_ = false;
    }
  }
  Grow(&ratio_, static_cast<std::size_t>(count));
  Grow(&weights_, static_cast<std::size_t>(count));
  ActorStatistics s;
  s.rows = rows.count;
  double reward = 0.0, cost = 0.0, approx_kl = 0.0;
  std::int64_t clipped = 0;
  for (int i = 0; i < count; ++i) {
    const double log_ratio = static_cast<double>(log_prob_[i]) - rows.log_probs[i];
    const double ratio = std::exp(std::min(log_ratio, kMaxLogRatio));
    ratio_[i] = ratio;
    reward += ratio * rows.reward_advantages[i];
    if (rows.cost_advantages != nullptr) cost += (ratio - 1.0) * rows.cost_advantages[i];
    approx_kl -= log_ratio;
    if (std::abs(ratio - 1.0) > clip_ratio) ++clipped;
  }
  const double inverse = 1.0 / std::max(count, 1);
  s.reward_surrogate = reward * inverse;
  s.cost_surrogate = cost * inverse;
  s.approx_kl = approx_kl * inverse;
  s.clip_fraction = static_cast<double>(clipped) * inverse;
  s.kl = policy_->MeanKl(rows.old_means, old_log_std_, workspace_->means.data(), count);
  *statistics = s;
}

void ActorObjectiveBase::GradientFrom(const Rows& rows, double kl_weight, double log_std_extra,
                                      double* gradient) const {
  const int count = static_cast<int>(rows.count);
  const int a = batch_.action_dim;
  Grow(&workspace_->mean_gradient, static_cast<std::size_t>(count) * a);
  std::fill(log_std_gradient_.begin(), log_std_gradient_.end(), log_std_extra);
  const std::span<const float> log_std = policy_->log_std();
  const float* means = workspace_->means.data();
  const double kl_scale = kl_weight / std::max(count, 1);
  for (int j = 0; j < a; ++j) {
    const double inverse_sigma = std::exp(-static_cast<double>(log_std[j]));
    const double inverse_variance = inverse_sigma * inverse_sigma;
    const double old_variance = std::exp(2.0 * static_cast<double>(old_log_std_[j]));
    double log_std_sum = 0.0;
    for (int i = 0; i < count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) * a + j;
      const double mean = means[k];
      const double z = (static_cast<double>(rows.raw_actions[k]) - mean) * inverse_sigma;
      double d_mean = weights_[i] * z * inverse_sigma;
      log_std_sum += weights_[i] * (z * z - 1.0);
      if (kl_scale != 0.0) {
        // KL_i = sum_j log_std_j - old_log_std_j + (old_var_j + (mu_old - mu)^2) / (2 var_j) - 1/2
        const double diff = mean - rows.old_means[k];
        d_mean += kl_scale * diff * inverse_variance;
        log_std_sum += kl_scale * (1.0 - (old_variance + diff * diff) * inverse_variance);
      }
      workspace_->mean_gradient[k] = static_cast<float>(d_mean);
    }
    log_std_gradient_[j] += log_std_sum;
  }
  policy_->Backward(rows.observations, count, log_std_gradient_, workspace_,
                    float_gradient_.data());
  const std::size_t n = policy_->num_parameters();
  for (std::size_t k = 0; k < n; ++k) gradient[k] = float_gradient_[k];
}

double ActorObjectiveBase::Entropy(EntropyKind kind, const Rows& rows) const {
  if (kind == EntropyKind::kGaussian) return policy_->GaussianEntropy();
  double sum = 0.0;
  for (std::int64_t i = 0; i < rows.count; ++i) sum += log_prob_[i];
  return -sum / static_cast<double>(std::max<std::int64_t>(rows.count, 1));
}

// ---------------------------------------------------------------------------------------------

ClippedSurrogateProblem::ClippedSurrogateProblem(GaussianPolicy* policy, const UpdateBatch& batch,
                                                 const SurrogateOptions& options,
                                                 PolicyWorkspace* workspace)
    : ActorObjectiveBase(policy, batch, workspace), options_(options) {
  if (!(options_.clip_ratio > 0.0)) {
    throw InputError("update.clip_ratio", fmt::format("{}", options_.clip_ratio),
                     "a positive value");
  }
  if (!(options_.lambda >= 0.0) || !std::isfinite(options_.lambda)) {
    throw InputError("lambda", fmt::format("{}", options_.lambda), "a finite value >= 0");
  }
  combined_advantages_.resize(batch_.rows);
  const bool cost = batch_.cost_advantages != nullptr;
  const double lambda = cost ? options_.lambda : 0.0;
  for (std::int64_t i = 0; i < batch_.rows; ++i) {
    const double a_c = cost ? batch_.cost_advantages[i] : 0.0;
    combined_advantages_[i] =
        static_cast<float>((batch_.reward_advantages[i] - lambda * a_c) / (1.0 + lambda));
  }
}

bool ClippedSurrogateProblem::Compute(const double* x, const Rows& rows, double* objective,
                                      double* gradient) const {
  ActorStatistics s;
  ForwardAt(x, rows, options_.clip_ratio, &s);
  const int count = static_cast<int>(rows.count);
  const double inverse = 1.0 / std::max(count, 1);
  const double low = 1.0 - options_.clip_ratio;
  const double high = 1.0 + options_.clip_ratio;
  const bool sample_entropy = options_.entropy == EntropyKind::kSampleEstimate;
  const double c = options_.entropy_coefficient;
  double surrogate = 0.0;
  for (int i = 0; i < count; ++i) {
    const double ratio = ratio_[i];
    const double advantage = rows.combined_advantages[i];
    const double unclipped = ratio * advantage;
    const double clipped = std::clamp(ratio, low, high) * advantage;
    const bool active = unclipped <= clipped;
    surrogate += active ? unclipped : clipped;
    // d f / d log pi_i: the surrogate's (rho A where the unclipped branch is the minimum), and
    // the sample-estimate entropy's (f carries -c H = +c mean log pi).
    const bool capped = static_cast<double>(log_prob_[i]) - rows.log_probs[i] > kMaxLogRatio;
    weights_[i] =
        (active && !capped ? -unclipped * inverse : 0.0) + (sample_entropy ? c * inverse : 0.0);
  }
  s.clipped_surrogate = surrogate * inverse;
  s.entropy = Entropy(options_.entropy, rows);
  s.objective = -s.clipped_surrogate - c * s.entropy;
  last_ = s;
  *objective = s.objective;
  if (gradient != nullptr) GradientFrom(rows, 0.0, sample_entropy ? 0.0 : -c, gradient);
  return std::isfinite(*objective);
}

bool ClippedSurrogateProblem::Evaluate(const double* x, double* objective, double* gradient) const {
  return Compute(x, AllRows(), objective, gradient);
}

bool ClippedSurrogateProblem::EvaluateSamples(const double* x,
                                              std::span<const std::int64_t> samples,
                                              double* objective, double* gradient) const {
  if (samples.empty()) {
    *objective = 0.0;
    if (gradient != nullptr) std::fill_n(gradient, NumParameters(), 0.0);
    return true;
  }
  return Compute(x, Gather(samples), objective, gradient);
}

ActorStatistics ClippedSurrogateProblem::Measure(const double* x) const {
  double objective = 0.0;
  Compute(x, AllRows(), &objective, nullptr);
  return last_;
}

// ---------------------------------------------------------------------------------------------

TrustRegionProblem::TrustRegionProblem(GaussianPolicy* policy, const UpdateBatch& batch,
                                       const TrustRegionOptions& options,
                                       PolicyWorkspace* workspace)
    : ActorObjectiveBase(policy, batch, workspace), options_(options) {
  if (!(options_.max_kl > 0.0) || !std::isfinite(options_.max_kl)) {
    throw InputError("update.max_kl", fmt::format("{}", options_.max_kl),
                     "a positive finite KL bound");
  }
  if (!std::isfinite(options_.cost_surrogate_scale) || !(options_.cost_surrogate_scale > 0.0)) {
    throw InputError("update.cost_surrogate_scale",
                     fmt::format("{}", options_.cost_surrogate_scale), "a positive finite scale");
  }
  if (has_cost_constraint() &&
      (!std::isfinite(options_.episode_cost) || !std::isfinite(options_.cost_limit))) {
    throw InputError("episode cost and limit",
                     fmt::format("{} and {}", options_.episode_cost, options_.cost_limit),
                     "finite values (the trust region's cost constraint needs a rollout in "
                     "which an episode finished)");
  }
  if (options_.recovery && batch_.cost_advantages == nullptr) {
    throw InputError("trust region recovery", "no cost advantages", "a rollout with costs");
  }
}

void TrustRegionProblem::Bounds(double* lower, double* upper) const {
  const std::size_t n = old_parameters_.size();
  for (std::size_t k = 0; k < n; ++k) {
    if (options_.parameter_box > 0.0) {
      lower[k] = old_parameters_[k] - options_.parameter_box;
      upper[k] = old_parameters_[k] + options_.parameter_box;
    } else {
      lower[k] = -std::numeric_limits<double>::infinity();
      upper[k] = std::numeric_limits<double>::infinity();
    }
  }
}

bool TrustRegionProblem::Evaluate(const double* x, double* objective, double* gradient) const {
  const Rows rows = AllRows();
  ActorStatistics s;
  ForwardAt(x, rows, 0.2, &s);
  const int count = static_cast<int>(rows.count);
  const double inverse = 1.0 / count;
  const double c = options_.entropy_coefficient;
  const bool sample_entropy = options_.entropy == EntropyKind::kSampleEstimate;
  const double scale = options_.cost_surrogate_scale;
  s.entropy = Entropy(options_.entropy, rows);
  if (options_.recovery) {
    s.objective = scale * s.cost_surrogate;
    for (int i = 0; i < count; ++i) {
      const bool capped = static_cast<double>(log_prob_[i]) - rows.log_probs[i] > kMaxLogRatio;
      weights_[i] = capped ? 0.0 : scale * ratio_[i] * rows.cost_advantages[i] * inverse;
    }
  } else {
    s.objective = -s.reward_surrogate - c * s.entropy;
    for (int i = 0; i < count; ++i) {
      const bool capped = static_cast<double>(log_prob_[i]) - rows.log_probs[i] > kMaxLogRatio;
      weights_[i] = (capped ? 0.0 : -ratio_[i] * rows.reward_advantages[i] * inverse) +
                    (sample_entropy ? c * inverse : 0.0);
    }
  }
  last_ = s;
  *objective = s.objective;
  if (gradient != nullptr) {
    const double extra = options_.recovery || sample_entropy ? 0.0 : -c;
    GradientFrom(rows, 0.0, extra, gradient);
  }
  return std::isfinite(*objective);
}

bool TrustRegionProblem::EvaluateInequalities(const double* x, double* values,
                                              double* jacobian) const {
  const Rows rows = AllRows();
  ActorStatistics s;
  ForwardAt(x, rows, 0.2, &s);
  const int count = static_cast<int>(rows.count);
  const std::size_t n = policy_->num_parameters();
  values[0] = s.kl - options_.max_kl;
  if (jacobian != nullptr) {
    std::fill(weights_.begin(), weights_.begin() + count, 0.0);
    GradientFrom(rows, 1.0, 0.0, jacobian);
  }
  if (has_cost_constraint()) {
    const double scale = options_.cost_surrogate_scale;
    values[1] = options_.episode_cost + scale * s.cost_surrogate - options_.cost_limit;
    if (jacobian != nullptr) {
      const double inverse = 1.0 / count;
      for (int i = 0; i < count; ++i) {
        const bool capped = static_cast<double>(log_prob_[i]) - rows.log_probs[i] > kMaxLogRatio;
        weights_[i] = capped ? 0.0 : scale * ratio_[i] * rows.cost_advantages[i] * inverse;
      }
      GradientFrom(rows, 0.0, 0.0, jacobian + n);
    }
  }
  return std::isfinite(values[0]) && (!has_cost_constraint() || std::isfinite(values[1]));
}

ActorStatistics TrustRegionProblem::Measure(const double* x) const {
  double objective = 0.0;
  Evaluate(x, &objective, nullptr);
  return last_;
}

}  // namespace rlsf::policy
