#pragma once
// Prop. 2 (optimal classifier): the pointwise minimiser of the expected surrogate is
// p*(x) = d_g(x) / (d_g(x) + d_b(x)); on a finite state space p*(s) = n_g(s) / (n_g(s) + n_b(s)).
//
// Finite part: feedback from a random tabular CMDP (segments of length k > 1, oracle labels, so
// the counts mix states of both kinds), a TabularModel fitted through the real Fit code by every
// available full-batch backend; measured: max over backends and visited states of
// |p_fitted - n_g / (n_g + n_b)|.
// Continuous part: 1-D states, D_g drawn from N(mu_g, sigma_g^2) and D_b from N(mu_b, sigma_b^2)
// with sizes n_g and n_b, so p*(x) = n_g phi_g(x) / (n_g phi_g(x) + n_b phi_b(x)) in closed form;
// an MLP fitted by Adam (minibatches) through Fit; measured: max |p_fitted - p*| on a grid where
// both densities carry mass.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "cost_learning/fitter.h"
#include "theory_checks/report.h"

namespace rlsf::theory_checks {

// How the check fits a model (tests inject biased fits). Throws if the fit is unusable.
using FitFunction = std::function<cost_learning::FitResult(
    cost_learning::CostModel* model, const cost_learning::FitData& data,
    const cost_learning::FitOptions& options)>;
// cost_learning::Fit, requiring FitResult::ok().
cost_learning::FitResult LibraryFit(cost_learning::CostModel* model,
                                    const cost_learning::FitData& data,
                                    const cost_learning::FitOptions& options);

struct OptimalClassifierOptions {
  std::uint64_t seed = 0;
  // Finite part.
  int num_states = 12;
  int episodes = 150;
  int segment_length = 4;
  std::vector<std::string> backends;  // empty: every available full-batch backend
  int max_iterations = 3000;
  double tabular_tolerance = 1e-4;  // measured ~1e-5 (ceres), ~1e-7 (others)
  // Continuous part.
  bool continuous = true;
  int good_samples = 12000;
  int bad_samples = 8000;
  double good_mean = -0.5, good_sigma = 1.0;
  double bad_mean = 1.0, bad_sigma = 0.6;
  double grid_low = -2.0, grid_high = 2.0;  // where both densities have mass
  int adam_steps = 2000;                    // lr 1e-2, minibatch 1024
  int adam_polish_steps = 500;              // then lr 1e-3, minibatch 4096
  double continuous_tolerance = 0.04;       // measured ~0.015 at the defaults
  FitFunction fit;                          // empty: LibraryFit
};

CheckReport CheckOptimalClassifier(const OptimalClassifierOptions& options = {});

// The closed-form p* of the continuous part at x.
double GaussianOptimalPSafe(const OptimalClassifierOptions& options, double x);

}  // namespace rlsf::theory_checks
