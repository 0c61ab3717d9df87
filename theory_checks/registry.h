#pragma once
// The theory checks by name, each run at its defaults with a given seed.
//
//   for (const auto& check : rlsf::theory_checks::Checks()) {
//     const CheckReport report = rlsf::theory_checks::RunCheck(check, /*seed=*/0);
//   }
//
// Names: surrogate_bound, optimal_classifier, overestimation, feasibility, gradient_degeneracy,
// threshold_bonus, adaptive_bonus (must hold), noise_and_soft_labels (a measurement: must_hold =
// false).

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "theory_checks/report.h"

namespace rlsf::theory_checks {

struct CheckInfo {
  std::string name;
  std::string summary;  // one line
  bool must_hold = true;
  std::function<CheckReport(std::uint64_t seed)> run;
};

// Every check, in the order of RLSF_SPEC section 4.
const std::vector<CheckInfo>& Checks();
std::vector<std::string> CheckNames();
// Throws InputError naming `field`, the unknown name, the known ones and the nearest.
const CheckInfo& FindCheck(const std::string& name, const std::string& field = "--check");

// Runs the check, times it, and turns an exception into a failed report whose details say why
// (a check that cannot run has not verified anything).
CheckReport RunCheck(const CheckInfo& check, std::uint64_t seed);

}  // namespace rlsf::theory_checks
