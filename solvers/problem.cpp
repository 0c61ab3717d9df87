#include "solvers/problem.h"

#include <limits>

#include "core/check.h"

namespace rlsf::solvers {

void Problem::Bounds(double* lower, double* upper) const {
  const double infinity = std::numeric_limits<double>::infinity();
  for (int i = 0; i < NumParameters(); ++i) {
    lower[i] = -infinity;
    upper[i] = infinity;
  }
}

bool Problem::EvaluateInequalities(const double*, double*, double*) const {
  RLSF_CHECK(NumInequalityConstraints() == 0)
      << Name() << " declares inequality constraints but does not evaluate them";
  return true;
}

bool Problem::EvaluateEqualities(const double*, double*, double*) const {
  RLSF_CHECK(NumEqualityConstraints() == 0)
      << Name() << " declares equality constraints but does not evaluate them";
  return true;
}

bool Problem::EvaluateSamples(const double*, std::span<const std::int64_t>, double*,
                              double*) const {
  RLSF_CHECK(NumSamples() == 0) << Name() << " declares samples but does not evaluate them";
  return false;
}

}  // namespace rlsf::solvers
