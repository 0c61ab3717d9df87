#pragma once
// Feasibility and first-order (KKT) quantities at a point, shared by every backend.

#include <Eigen/Core>

#include "solvers/problem.h"

namespace rlsf::solvers {

struct PointAnalysis {
  bool evaluated = false;  // every function was finite at the point
  double objective = 0.0;
  Eigen::VectorXd gradient;               // (n)
  Eigen::VectorXd inequalities;           // g(x) (m_in)
  Eigen::VectorXd equalities;             // h(x) (m_eq)
  Eigen::MatrixXd inequality_jacobian;    // (m_in x n)
  Eigen::MatrixXd equality_jacobian;      // (m_eq x n)
  Eigen::VectorXd lower, upper;           // bounds (n)
  double max_constraint_violation = 0.0;  // over g+, |h| and the bounds
};

// Evaluates everything at x; exceptions from the problem count as a failed evaluation. Without
// `with_gradient` the objective's gradient is not asked for (it stays zero), which for a loss
// over many samples saves its backward pass.
PointAnalysis AnalyzePoint(const Problem& problem, const Eigen::VectorXd& x,
                           bool with_gradient = true);

// The largest amount by which x leaves the problem's bounds (0 inside them, or without bounds).
double BoundViolation(const Problem& problem, const Eigen::VectorXd& x);

struct KktEstimate {
  Eigen::VectorXd inequality_multipliers;  // >= 0; zero for inactive rows
  Eigen::VectorXd equality_multipliers;
  double stationarity_residual = 0.0;  // || grad f + J' mu || off the active bounds
};

// Least squares on grad f + sum_active mu_i grad g_i + sum nu_j grad h_j (+ active bounds) = 0;
// a constraint is active when g_i >= -active_tolerance.
KktEstimate EstimateMultipliers(const PointAnalysis& point, const Eigen::VectorXd& x,
                                double active_tolerance);

// The stationarity residual for given multipliers (for instance a backend's own).
double StationarityResidual(const PointAnalysis& point, const Eigen::VectorXd& x,
                            const Eigen::VectorXd& inequality_multipliers,
                            const Eigen::VectorXd& equality_multipliers);

}  // namespace rlsf::solvers
