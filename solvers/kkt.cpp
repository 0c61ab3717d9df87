#include "solvers/kkt.h"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <exception>
#include <vector>

namespace rlsf::solvers {
namespace {

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

// Coordinates pinned at a bound, with the sign of the bound's outward normal (-1 lower, +1 upper).
std::vector<std::pair<int, double>> ActiveBounds(const PointAnalysis& point,
                                                 const Eigen::VectorXd& x) {
  std::vector<std::pair<int, double>> active;
  for (int i = 0; i < x.size(); ++i) {
    const double scale = 1e-8 * (1.0 + std::abs(x[i]));
    if (std::isfinite(point.lower[i]) && x[i] - point.lower[i] <= scale) {
      active.emplace_back(i, -1.0);
    } else if (std::isfinite(point.upper[i]) && point.upper[i] - x[i] <= scale) {
      active.emplace_back(i, 1.0);
    }
  }
  return active;
}

double ResidualOffActiveBounds(Eigen::VectorXd residual, const PointAnalysis& point,
                               const Eigen::VectorXd& x) {
  // A bound multiplier of the right sign absorbs the residual along that coordinate.
  for (const auto& [index, sign] : ActiveBounds(point, x)) {
    if (residual[index] * sign <= 0.0) residual[index] = 0.0;
  }
  return residual.norm();
}

// How far x lies outside [lower, upper] at most (0 inside).
double OutOfBounds(const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                   const Eigen::VectorXd& x) {
  double violation = 0.0;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    violation = std::max({violation, lower[i] - x[i], x[i] - upper[i]});
  }
  return violation;
}

}  // namespace

PointAnalysis AnalyzePoint(const Problem& problem, const Eigen::VectorXd& x, bool with_gradient) {
  PointAnalysis point;
  const int n = problem.NumParameters();
  const int m_in = problem.NumInequalityConstraints();
  const int m_eq = problem.NumEqualityConstraints();
  point.gradient.setZero(n);
  point.inequalities.setZero(m_in);
  point.equalities.setZero(m_eq);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> jin(m_in, n), jeq(m_eq, n);
  point.lower.resize(n);
  point.upper.resize(n);
  problem.Bounds(point.lower.data(), point.upper.data());
  try {
    bool ok = problem.Evaluate(x.data(), &point.objective,
                               with_gradient ? point.gradient.data() : nullptr);
    if (ok && m_in > 0)
      ok = problem.EvaluateInequalities(x.data(), point.inequalities.data(), jin.data());
    if (ok && m_eq > 0)
      ok = problem.EvaluateEqualities(x.data(), point.equalities.data(), jeq.data());
    point.evaluated = ok && std::isfinite(point.objective) && AllFinite(point.gradient) &&
                      AllFinite(point.inequalities) && AllFinite(point.equalities) &&
                      AllFinite(jin) && AllFinite(jeq);
  } catch (const std::exception&) {
    point.evaluated = false;
  }
  point.inequality_jacobian = jin;
  point.equality_jacobian = jeq;
  double violation = 0.0;
  for (int i = 0; i < m_in; ++i) violation = std::max(violation, point.inequalities[i]);
  for (int j = 0; j < m_eq; ++j) violation = std::max(violation, std::abs(point.equalities[j]));
  violation = std::max(violation, OutOfBounds(point.lower, point.upper, x));
  point.max_constraint_violation = point.evaluated ? violation : std::nan("");
  return point;
}

double BoundViolation(const Problem& problem, const Eigen::VectorXd& x) {
  if (!problem.HasBounds()) return 0.0;
  const int n = problem.NumParameters();
  Eigen::VectorXd lower(n), upper(n);
  problem.Bounds(lower.data(), upper.data());
  return OutOfBounds(lower, upper, x);
}

KktEstimate EstimateMultipliers(const PointAnalysis& point, const Eigen::VectorXd& x,
                                double active_tolerance) {
  const int n = static_cast<int>(x.size());
  const int m_in = static_cast<int>(point.inequalities.size());
  const int m_eq = static_cast<int>(point.equalities.size());
  std::vector<int> active_rows;
  for (int i = 0; i < m_in; ++i) {
    if (point.inequalities[i] >= -active_tolerance) active_rows.push_back(i);
  }
  const auto bounds = ActiveBounds(point, x);
  const int columns = static_cast<int>(active_rows.size()) + m_eq + static_cast<int>(bounds.size());
  KktEstimate estimate;
  estimate.inequality_multipliers.setZero(m_in);
  estimate.equality_multipliers.setZero(m_eq);
  if (columns > 0) {
    Eigen::MatrixXd a(n, columns);  // (n x active)
    int c = 0;
    for (int row : active_rows) a.col(c++) = point.inequality_jacobian.row(row).transpose();
    for (int j = 0; j < m_eq; ++j) a.col(c++) = point.equality_jacobian.row(j).transpose();
    for (const auto& [index, sign] : bounds) {
      a.col(c).setZero();
      a(index, c++) = sign;
    }
    const Eigen::VectorXd multipliers = a.completeOrthogonalDecomposition().solve(-point.gradient);
    c = 0;
    for (int row : active_rows)
      estimate.inequality_multipliers[row] = std::max(0.0, multipliers[c++]);
    for (int j = 0; j < m_eq; ++j) estimate.equality_multipliers[j] = multipliers[c++];
  }
  estimate.stationarity_residual = StationarityResidual(point, x, estimate.inequality_multipliers,
                                                        estimate.equality_multipliers);
  return estimate;
}

double StationarityResidual(const PointAnalysis& point, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& inequality_multipliers,
                            const Eigen::VectorXd& equality_multipliers) {
  Eigen::VectorXd residual = point.gradient;
  if (inequality_multipliers.size() > 0) {
    residual += point.inequality_jacobian.transpose() * inequality_multipliers;
  }
  if (equality_multipliers.size() > 0) {
    residual += point.equality_jacobian.transpose() * equality_multipliers;
  }
  return ResidualOffActiveBounds(residual, point, x);
}

}  // namespace rlsf::solvers
