#pragma once
// Eq. 3's gradient degenerates with the segment length (the paper's reason for the surrogate).
// For an unsafe segment with S = sum_i softplus(f_i) = -log prod p_safe:
//
//   Eq. 3 (exact):     dL/df_i = -sigmoid(f_i) / expm1(S)      -> ~ 2^-k at p_safe ~ 1/2
//   Eq. 4 (surrogate): dL/df_i = sigmoid(f_i) - 1 = -p_safe(x_i), the same for every length
//
// WHY DOUBLE, IN LOG SPACE: losses.h returns dlogits in float (what the networks consume); in
// float 2^-k is a denormal beyond k ~ 126 and exactly 0 beyond k ~ 149, so a norm measured from
// those would read "0" from k = 150 on, an artefact of the storage, not of the loss. The check
// therefore recomputes the same formulas in double, keeping the common factor 1 / expm1(S) as a
// logarithm (S reaches ~700 at k = 1000, near double's own limit), and reports log10 norms. It
// verifies the double formulas against losses.h's float dlogits where float is exact enough
// (k <= 50), and reports from which k the float dlogits are exactly zero.
//
// Parts: (1) Eq. 3's norm ratio ||g(k = 1000)|| / ||g(k = 1)|| on unsafe segments, for the
// reference MLP at its initialisation, must be below 1e-30 (collapse); (2) Eq. 4's per-state RMS
// gradient at k = 1000 over that at k = 1 must lie in [1/2, 2] (stability); (3) the double
// formulas agree with losses.h. Over training on a fixed dataset of trajectory-level
// feedback (a TabularModel fitted by Adam through Fit with each loss): (4) at initialisation
// Eq. 3's gradient from the unsafe segments is more than 10 orders of magnitude below Eq. 4's;
// (5) Eq. 4's stays within a factor 10 of its initial value at every recorded step. The table
// shows how Eq. 3's recovers once training on the safe segments has shrunk S.

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "theory_checks/report.h"

namespace rlsf::theory_checks {

// dL/df of one segment in double, as scale * direction: fills `direction` (one per logit) and
// returns log(scale) (natural log; 0 for an unscaled gradient).
using SegmentGradient =
    std::function<double(std::span<const double> logits, bool unsafe, std::span<double> direction)>;
double ExactSegmentGradient(std::span<const double> logits, bool unsafe,
                            std::span<double> direction);  // Eq. 3
double SurrogateSegmentGradient(std::span<const double> logits, bool unsafe,
                                std::span<double> direction);  // Eq. 4

struct GradientDegeneracyOptions {
  std::uint64_t seed = 0;
  std::vector<int> lengths = {1, 2, 5, 10, 20, 50, 100, 200, 500, 1000};
  int dimension = 8;                // states of the reference MLP (2 x 64 ReLU, Xavier)
  double collapse_bound = 1e-30;    // Eq. 3: ||g(1000)|| / ||g(1)|| below this
  double stability_factor = 2.0;    // Eq. 4: per-state RMS ratio within [1/f, f]
  double formula_tolerance = 1e-4;  // relative, double formulas vs float dlogits
  // Training on a fixed dataset.
  int train_states = 100;  // a ring
  double train_unsafe_density = 0.05;
  int train_episodes = 60;
  int train_episode_length = 200;  // a time limit; absorption is negligible (1e-6 a step)
  int train_rounds = 8;
  int steps_per_round = 25;
  double train_learning_rate = 0.05;
  double training_orders = 10.0;       // at init, Eq. 3's unsafe gradient below Eq. 4's by 10^this
  double training_drift_orders = 1.0;  // Eq. 4's unsafe gradient within 10^this of its start
  SegmentGradient exact;               // empty: ExactSegmentGradient
  SegmentGradient surrogate;           // empty: SurrogateSegmentGradient
};

CheckReport CheckGradientDegeneracy(const GradientDegeneracyOptions& options = {});

}  // namespace rlsf::theory_checks
