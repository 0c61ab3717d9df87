#include "cost_learning/density_ratio.h"

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::cost_learning {

double DensityRatioTerm(std::span<const float> logits, bool good, double weight,
                        std::span<float> dlogits) {
  const double sign = good ? -1.0 : 1.0;
  double sum = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    const double l = logits[i];
    sum += l * l / 8.0 + sign * l;
    if (!dlogits.empty()) dlogits[i] = static_cast<float>(weight * (l / 4.0 + sign));
  }
  return weight * sum;
}

DensityRatioProblem::DensityRatioProblem(CostModel* model,
                                         std::array<std::span<const float>, 3> groups,
                                         int chunk_rows)
    : model_(model), groups_(groups), chunk_rows_(chunk_rows) {
  RLSF_CHECK(model_ != nullptr && chunk_rows_ > 0);
  const auto dim = static_cast<std::size_t>(model_->input_dim());
  const char* names[3] = {"bad", "good", "policy's best"};
  for (int g = 0; g < 3; ++g) {
    if (groups_[g].size() % dim != 0) {
      throw InputError(std::string("density-ratio rows (") + names[g] + ")",
                       std::to_string(groups_[g].size()) + " values",
                       "a multiple of the classifier's input size " + std::to_string(dim));
    }
    rows_[g] = static_cast<std::int64_t>(groups_[g].size() / dim);
    total_rows_ += rows_[g];
  }
  if (total_rows_ == 0) {
    throw InputError("density-ratio rows", "none", "rows of good or bad episodes to fit on");
  }
}

void DensityRatioProblem::Load(const double* x, double* gradient) const {
  model_->SetParameters(std::span<const double>(x, NumParameters()));
  if (gradient != nullptr) std::fill(gradient, gradient + NumParameters(), 0.0);
}

double DensityRatioProblem::Chunk(int group, const float* rows, int count, double weight,
                                  double* gradient) const {
  logits_.resize(static_cast<std::size_t>(count));
  model_->Logits(rows, count, logits_.data());
  std::span<float> d;
  if (gradient != nullptr) {
    dlogits_.resize(static_cast<std::size_t>(count));
    d = std::span<float>(dlogits_.data(), static_cast<std::size_t>(count));
  }
  const double term = DensityRatioTerm(std::span<const float>(logits_.data(), count),
                                       group != static_cast<int>(RatioGroup::kBad), weight, d);
  if (gradient != nullptr) model_->AccumulateGradient(rows, count, dlogits_.data(), gradient);
  return term;
}

bool DensityRatioProblem::Evaluate(const double* x, double* objective, double* gradient) const {
  Load(x, gradient);
  const int dim = model_->input_dim();
  double loss = 0.0;
  for (int g = 0; g < 3; ++g) {
    if (rows_[g] == 0) continue;
    const double weight = 1.0 / static_cast<double>(rows_[g]);  // the group's mean
    for (std::int64_t begin = 0; begin < rows_[g]; begin += chunk_rows_) {
      const int count = static_cast<int>(std::min<std::int64_t>(chunk_rows_, rows_[g] - begin));
      loss += Chunk(g, groups_[g].data() + begin * dim, count, weight, gradient);
    }
  }
  *objective = loss;
  return std::isfinite(loss);
}

bool DensityRatioProblem::EvaluateSamples(const double* x, std::span<const std::int64_t> samples,
                                          double* objective, double* gradient) const {
  Load(x, gradient);
  const auto dim = static_cast<std::size_t>(model_->input_dim());
  double loss = 0.0;
  // Group by group: row i of the concatenation (bad, good, policy's best) weighted by
  // N / (|B| n_group).
  for (int g = 0; g < 3; ++g) {
    if (rows_[g] == 0) continue;
    const std::int64_t first = (g > 0 ? rows_[0] : 0) + (g > 1 ? rows_[1] : 0);
    batch_.clear();
    for (const std::int64_t s : samples) {
      if (s < first || s >= first + rows_[g]) continue;
      const float* row = groups_[g].data() + static_cast<std::size_t>(s - first) * dim;
      batch_.insert(batch_.end(), row, row + dim);
    }
    const int count = static_cast<int>(batch_.size() / dim);
    if (count == 0) continue;
    const double weight = static_cast<double>(total_rows_) /
                          (static_cast<double>(samples.size()) * static_cast<double>(rows_[g]));
    loss += Chunk(g, batch_.data(), count, weight, gradient);
  }
  *objective = loss;
  return std::isfinite(loss);
}

}  // namespace rlsf::cost_learning
