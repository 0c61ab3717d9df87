#pragma once
// Prop. 1 (surrogate bound): L_sur(theta) >= L_mle(theta) for every theta, with equality iff
// every unsafe segment has length 1 (RLSF_SPEC section 4).
//
// Random models (logistic and MLP, parameters drawn at several scales and offsets so that
// p_safe ranges from near 0 to near 1), random feedback sets with segment lengths from 1 to 1000
// (log-uniform, the extremes always present) and random labels. Both losses are the fitting
// code's own sums (FitProblem::LossSum, which calls losses.h), unless a test injects others.
//
// measured: min over trials of (L_sur - L_mle) / L_mle, which must be >= 0 (tolerance: rounding
// of sums in double over float logits). Also: max |L_sur - L_mle| / L_mle over the trials in which
// every unsafe segment has length 1 (must be ~0), and the per-segment gap at k = 1, 10, 100, 1000.

#include <cstdint>
#include <functional>

#include "cost_learning/cost_model.h"
#include "cost_learning/feedback.h"
#include "cost_learning/losses.h"
#include "theory_checks/report.h"

namespace rlsf::theory_checks {

// The loss summed over a feedback set at the model's current parameters.
using LossSum =
    std::function<double(cost_learning::CostModel& model,
                         const cost_learning::FeedbackSet& feedback, cost_learning::LossKind kind)>;
// FitProblem(model, FromFeedback(feedback), kind, 0, 8192).LossSum(kind).
double LibraryLossSum(cost_learning::CostModel& model, const cost_learning::FeedbackSet& feedback,
                      cost_learning::LossKind kind);

struct SurrogateBoundOptions {
  std::uint64_t seed = 0;
  int trials_per_model = 20;  // of each kind (logistic, MLP), and as many equality trials
  int segments_per_trial = 16;
  int max_segment_length = 1000;
  int dimension = 4;
  double relative_tolerance = 1e-12;  // rounding: float logits, double sums of ~10^4 terms
  LossSum loss_sum;                   // empty: LibraryLossSum
};

CheckReport CheckSurrogateBound(const SurrogateBoundOptions& options = {});

}  // namespace rlsf::theory_checks
