#pragma once
// JSON helpers shared by the command groups.

#include <cmath>
#include <nlohmann/json.hpp>

#include "solvers/minimizer.h"

namespace rlsf::apps {

// NaN and infinities have no JSON form: they become null.
inline nlohmann::json Number(double value) {
  return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr);
}

inline nlohmann::json SummaryJson(const solvers::Summary& summary) {
  return {{"backend", summary.backend},
          {"termination", solvers::TerminationTypeName(summary.termination)},
          {"message", summary.message},
          {"iterations", summary.iterations},
          {"evaluations", summary.evaluations},
          {"initial_objective", Number(summary.initial_objective)},
          {"final_objective", Number(summary.final_objective)},
          {"objectives_estimated", summary.objectives_estimated},
          {"max_constraint_violation", Number(summary.max_constraint_violation)},
          {"native_status", summary.native_status_name},
          {"wall_seconds", summary.wall_seconds}};
}

}  // namespace rlsf::apps
