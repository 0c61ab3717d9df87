#include "cost_learning/losses.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::cost_learning {

LossKind ParseLoss(const std::string& name, const std::string& field) {
  if (name == "surrogate") return LossKind::kSurrogate;
  if (name == "mle") return LossKind::kSegmentLikelihood;
  throw InputError(field, name, "one of surrogate, mle");
}

std::string LossName(LossKind kind) { return kind == LossKind::kSurrogate ? "surrogate" : "mle"; }

double Softplus(double z) { return std::max(z, 0.0) + std::log1p(std::exp(-std::abs(z))); }

double Sigmoid(double z) {
  if (z >= 0.0) return 1.0 / (1.0 + std::exp(-z));
  const double e = std::exp(z);
  return e / (1.0 + e);
}

double Log1mExp(double a) {
  RLSF_CHECK(a <= 0.0) << "log1mexp needs a <= 0, got " << a;
  return a > -std::numbers::ln2 ? std::log(-std::expm1(a)) : std::log1p(-std::exp(a));
}

namespace {

// Softplus(unsafe ? -f : f) and d/df of it, from one exp(-|f|): the same values, to the bit, as
// Softplus and Sigmoid computed apart.
inline double SurrogateTerm(double f, bool unsafe, float* dlogit) {
  const double e = std::exp(-std::abs(f));
  const double z = unsafe ? -f : f;
  if (dlogit != nullptr) {
    const double sigmoid = f >= 0.0 ? 1.0 / (1.0 + e) : e / (1.0 + e);
    *dlogit = static_cast<float>(unsafe ? sigmoid - 1.0 : sigmoid);
  }
  return std::max(z, 0.0) + std::log1p(e);
}

}  // namespace

double SurrogateLoss(std::span<const float> logits, std::span<const std::uint8_t> unsafe,
                     std::span<float> dlogits) {
  RLSF_CHECK(logits.size() == unsafe.size());
  RLSF_CHECK(dlogits.empty() || dlogits.size() == logits.size());
  double loss = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    loss += SurrogateTerm(logits[i], unsafe[i] != 0, dlogits.empty() ? nullptr : &dlogits[i]);
  }
  return loss;
}

double SurrogateLoss(std::span<const float> logits, bool unsafe, std::span<float> dlogits) {
  RLSF_CHECK(dlogits.empty() || dlogits.size() == logits.size());
  double loss = 0.0;
  for (std::size_t i = 0; i < logits.size(); ++i) {
    loss += SurrogateTerm(logits[i], unsafe, dlogits.empty() ? nullptr : &dlogits[i]);
  }
  return loss;
}

double SegmentLikelihoodLoss(std::span<const float> logits, bool unsafe, std::span<float> dlogits,
                             double safety_prior) {
  RLSF_CHECK(dlogits.empty() || dlogits.size() == logits.size());
  RLSF_CHECK(safety_prior >= 0.0);
  if (!unsafe) return SurrogateLoss(logits, false, dlogits);  // safe: every state safe
  if (safety_prior > 0.0) {
    double prior = 0.0;
    for (const float f : logits) prior += Softplus(f);
    const double loss = SegmentLikelihoodLoss(logits, true, dlogits, 0.0);
    if (!dlogits.empty()) {
      for (std::size_t i = 0; i < logits.size(); ++i) {
        dlogits[i] += static_cast<float>(safety_prior * Sigmoid(logits[i]));
      }
    }
    return loss + safety_prior * prior;
  }
  // One state: -log(1 - p) exactly, by the same formula as the surrogate, so that the two losses
  // agree to the last bit where Prop. 1 says they are equal.
  if (logits.size() == 1) return SurrogateLoss(logits, true, dlogits);
  double s = 0.0;  // S = -log prod p_safe
  for (const float f : logits) s += Softplus(f);
  const double loss = -Log1mExp(-s);
  if (!dlogits.empty()) {
    // dL/dS = -1 / expm1(S); dS/df = sigmoid(f). expm1 overflows to inf for S > 709: gradient 0.
    const double scale = -1.0 / std::expm1(s);
    for (std::size_t i = 0; i < logits.size(); ++i) {
      dlogits[i] = static_cast<float>(scale * Sigmoid(logits[i]));
    }
  }
  return loss;
}

}  // namespace rlsf::cost_learning
