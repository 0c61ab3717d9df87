#include "policy/normalizer.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::policy {

RunningNormalizer::RunningNormalizer(int dim, const NormalizerOptions& options)
    : options_(options) {
  if (dim < 1) throw InputError("normalizer dimension", std::to_string(dim), "at least 1");
  if (!(options.clip >= 0.0)) {
    throw InputError("normalizer.clip", fmt::format("{}", options.clip), "a value >= 0");
  }
  if (!(options.epsilon >= 0.0)) {
    throw InputError("normalizer.epsilon", fmt::format("{}", options.epsilon), "a value >= 0");
  }
  mean_.assign(dim, 0.0);
  m2_.assign(dim, 0.0);
  batch_mean_.assign(dim, 0.0);
  batch_m2_.assign(dim, 0.0);
}

void RunningNormalizer::Update(const double* rows, int count) {
  if (frozen_ || !options_.enabled || count <= 0) return;
  const int d = dim();
  std::fill(batch_mean_.begin(), batch_mean_.end(), 0.0);
  std::fill(batch_m2_.begin(), batch_m2_.end(), 0.0);
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < d; ++j) {
      const double x = rows[static_cast<std::size_t>(i) * d + j];
      if (!std::isfinite(x)) {
        throw InputError(fmt::format("observation row {} column {}", i, j), fmt::format("{}", x),
                         "a finite value");
      }
      batch_mean_[j] += x;
    }
  }
  for (int j = 0; j < d; ++j) batch_mean_[j] /= count;
  for (int i = 0; i < count; ++i) {
    for (int j = 0; j < d; ++j) {
      const double diff = rows[static_cast<std::size_t>(i) * d + j] - batch_mean_[j];
      batch_m2_[j] += diff * diff;
    }
  }
  // Chan et al.: merge (count_, mean_, m2_) with (count, batch_mean_, batch_m2_).
  const double n_a = count_;
  const double n_b = count;
  const double n = n_a + n_b;
  for (int j = 0; j < d; ++j) {
    const double delta = batch_mean_[j] - mean_[j];
    mean_[j] += delta * n_b / n;
    m2_[j] += batch_m2_[j] + delta * delta * n_a * n_b / n;
  }
  count_ = n;
}

void RunningNormalizer::Normalize(const double* rows, int count, float* out) const {
  const int d = dim();
  const std::size_t total = static_cast<std::size_t>(count) * d;
  if (!options_.enabled) {
    for (std::size_t k = 0; k < total; ++k) out[k] = static_cast<float>(rows[k]);
    return;
  }
  const double clip = options_.clip > 0.0 ? options_.clip : HUGE_VAL;
  for (int j = 0; j < d; ++j) {
    const double inverse_std = 1.0 / std::sqrt(variance(j) + options_.epsilon);
    for (int i = 0; i < count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i) * d + j;
      out[k] = static_cast<float>(std::clamp((rows[k] - mean_[j]) * inverse_std, -clip, clip));
    }
  }
}

void RunningNormalizer::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("rlsf.running_normalizer.v1");
  writer.Pod<double>(count_);
  writer.Vector(mean_);
  writer.Vector(m2_);
  writer.Pod<std::uint8_t>(frozen_ ? 1 : 0);
}

void RunningNormalizer::Read(std::istream& in) {
  BinaryReader reader(in, "observation normalizer");
  reader.ExpectTag("rlsf.running_normalizer.v1");
  const auto count = reader.Pod<double>("count");
  auto mean = reader.Vector<double>("mean", 1 << 24);
  auto m2 = reader.Vector<double>("m2", 1 << 24);
  const auto frozen = reader.Pod<std::uint8_t>("frozen");
  if (mean.size() != mean_.size() || m2.size() != mean_.size()) {
    throw InputError("observation normalizer", fmt::format("{} dimensions", mean.size()),
                     fmt::format("{} dimensions", mean_.size()));
  }
  if (!(count >= 0.0)) reader.Corrupt("count", fmt::format("{}", count));
  count_ = count;
  mean_ = std::move(mean);
  m2_ = std::move(m2);
  frozen_ = frozen != 0;
}

}  // namespace rlsf::policy
