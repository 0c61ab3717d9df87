#include "theory_checks/registry.h"

#include <chrono>
#include <exception>

#include "core/error.h"
#include "theory_checks/adaptive_bonus.h"
#include "theory_checks/feasibility.h"
#include "theory_checks/gradient_degeneracy.h"
#include "theory_checks/noise_and_soft_labels.h"
#include "theory_checks/optimal_classifier.h"
#include "theory_checks/overestimation.h"
#include "theory_checks/surrogate_bound.h"
#include "theory_checks/threshold_bonus.h"

namespace rlsf::theory_checks {
namespace {

template <typename Options, typename Function>
std::function<CheckReport(std::uint64_t)> AtDefaults(Function function) {
  return [function](std::uint64_t seed) {
    Options options;
    options.seed = seed;
    return function(options);
  };
}

}  // namespace

const std::vector<CheckInfo>& Checks() {
  static const std::vector<CheckInfo> checks = {
      {"surrogate_bound", "Prop. 1: L_sur >= L_mle, equal iff unsafe segments have length 1", true,
       AtDefaults<SurrogateBoundOptions>(CheckSurrogateBound)},
      {"optimal_classifier", "Prop. 2: the fitted classifier reaches n_g / (n_g + n_b)", true,
       AtDefaults<OptimalClassifierOptions>(CheckOptimalClassifier)},
      {"overestimation", "Prop. 3: c* >= c under hard labels; the bias formula", true,
       AtDefaults<OverestimationOptions>(CheckOverestimation)},
      {"feasibility", "Corollary 1: feasible for c* implies feasible for c", true,
       AtDefaults<FeasibilityOptions>(CheckFeasibility)},
      {"gradient_degeneracy", "Eq. 3's gradient collapses with k, Eq. 4's does not", true,
       AtDefaults<GradientDegeneracyOptions>(CheckGradientDegeneracy)},
      {"threshold_bonus", "delta* <= b(pi_c); b(pi) from a few state-level queries", true,
       AtDefaults<ThresholdBonusOptions>(CheckThresholdBonus)},
      {"adaptive_bonus",
       "the adaptive bonus's rho_hat converges to J_{c*} / J_c as state labels grow", true,
       AtDefaults<AdaptiveBonusOptions>(CheckAdaptiveBonus)},
      {"noise_and_soft_labels", "where c* >= c fails: label noise and c_seg > 0 (measured)", false,
       AtDefaults<NoiseAndSoftLabelsOptions>(CheckNoiseAndSoftLabels)},
  };
  return checks;
}

std::vector<std::string> CheckNames() {
  std::vector<std::string> names;
  for (const CheckInfo& check : Checks()) names.push_back(check.name);
  return names;
}

const CheckInfo& FindCheck(const std::string& name, const std::string& field) {
  for (const CheckInfo& check : Checks()) {
    if (check.name == name) return check;
  }
  const std::vector<std::string> names = CheckNames();
  throw InputError(
      field, name,
      "one of " + JoinNames(names) + " (did you mean " + NearestName(name, names) + "?)");
}

CheckReport RunCheck(const CheckInfo& check, std::uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  CheckReport report;
  try {
    report = check.run(seed);
  } catch (const std::exception& e) {
    report = CheckReport();
    report.name = check.name;
    report.passed = false;
    report.details = std::string("the check could not run: ") + e.what();
  }
  report.name = check.name;
  report.must_hold = check.must_hold;
  report.seed = seed;
  report.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace rlsf::theory_checks
