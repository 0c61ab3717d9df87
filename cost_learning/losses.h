#pragma once
// The two losses of RLSF_SPEC section 3, written on the classifier's logits f(x), with
// p_safe(x) = sigmoid(-f(x)), so that -log p_safe = softplus(f) and -log(1 - p_safe) =
// softplus(-f).
//
//   surrogate (Eq. 4):  L_sur = sum_{x in D_g} softplus(f(x)) + sum_{x in D_b} softplus(-f(x))
//   exact (Eq. 3):      L_mle = sum_{safe s} sum_{x in s} softplus(f(x))
//                             - sum_{unsafe s} log(1 - exp(-S_s)),  S_s = sum_{x in s}
//                             softplus(f(x))
//
// log(1 - e^a) for a <= 0 is computed by log1mexp, so L_mle stays finite for segments of 1,000
// states; its gradient -sigmoid(f(x)) / expm1(S_s) vanishes as S_s grows (the degeneracy the paper
// gives as its reason for the surrogate).

#include <cstdint>
#include <span>
#include <string>

namespace rlsf::cost_learning {

enum class LossKind { kSurrogate, kSegmentLikelihood };
// "surrogate" or "mle"; throws InputError naming `field` otherwise.
LossKind ParseLoss(const std::string& name, const std::string& field = "--loss");
std::string LossName(LossKind kind);

double Softplus(double z);
double Sigmoid(double z);
// log(1 - exp(a)) for a <= 0 (Maechler 2012): log(-expm1(a)) when a > -ln 2, else log1p(-exp(a)).
double Log1mExp(double a);

// Surrogate loss of rows with pseudo-labels (1 = unsafe); when `dlogits` is not empty it receives
// dL/df for each row. Returns the sum over the rows.
double SurrogateLoss(std::span<const float> logits, std::span<const std::uint8_t> unsafe,
                     std::span<float> dlogits = {});
// The same for rows that all carry one label.
double SurrogateLoss(std::span<const float> logits, bool unsafe, std::span<float> dlogits = {});

// -log P(label | segment) of one segment under the independent-states model; dL/df per row.
// `safety_prior` w >= 0 (per-step credit, docs/overestimation.md): an unsafe segment's states also
// pay w * softplus(f) = -w log p_safe, the MAP term of a prior p_safe^w on each state (w
// pseudo-observations of safety): the likelihood needs one unsafe state to explain the label, the
// prior keeps the others safe, so the blame goes to the states that look unsafe elsewhere too.
double SegmentLikelihoodLoss(std::span<const float> logits, bool unsafe,
                             std::span<float> dlogits = {}, double safety_prior = 0.0);

}  // namespace rlsf::cost_learning
