#pragma once
// Central finite differences for gradient tests, shared by every module's tests.

#include <Eigen/Core>
#include <functional>

namespace rlsf::testing {

// Central differences of a scalar function of x, step h scaled by (1 + |x_i|).
inline Eigen::VectorXd NumericalGradient(const std::function<double(const Eigen::VectorXd&)>& f,
                                         const Eigen::VectorXd& x, double h = 1e-6) {
  Eigen::VectorXd gradient(x.size());
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double step = h * (1.0 + std::abs(x[i]));
    probe[i] = x[i] + step;
    const double up = f(probe);
    probe[i] = x[i] - step;
    const double down = f(probe);
    probe[i] = x[i];
    gradient[i] = (up - down) / (2.0 * step);
  }
  return gradient;
}

// Relative error |a - b| / max(1, |a|, |b|) in the max norm.
inline double RelativeMaxError(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  const double scale = std::max({1.0, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}

}  // namespace rlsf::testing
