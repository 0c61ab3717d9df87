#pragma once
// An optimisation problem over a flat parameter vector x in R^n:
//
//   minimise f(x)  subject to  lower <= x <= upper,  g(x) <= 0 (m_in rows),  h(x) = 0 (m_eq rows)
//
// with analytic gradients and Jacobians. A problem whose objective is a sum over samples may also
// offer a stochastic minibatch form (used by Adam). Every evaluation may report failure (return
// false), for instance outside the objective's domain; a non-finite value is treated the same way.

#include <cstdint>
#include <span>
#include <string>

namespace rlsf::solvers {

class Problem {
 public:
  virtual ~Problem() = default;

  // A name for messages ("rosenbrock_2", "classifier fit", ...).
  virtual std::string Name() const { return "problem"; }
  virtual int NumParameters() const = 0;

  // f(x) and, when `gradient` is not null, its gradient (n values).
  virtual bool Evaluate(const double* x, double* objective, double* gradient) const = 0;

  // Box bounds; +-infinity for an unbounded side.
  virtual bool HasBounds() const { return false; }
  virtual void Bounds(double* lower, double* upper) const;

  // Inequality constraints g(x) <= 0: values (m_in) and, when not null, the Jacobian, row-major
  // (m_in x n).
  virtual int NumInequalityConstraints() const { return 0; }
  virtual bool EvaluateInequalities(const double* x, double* values, double* jacobian) const;

  // Equality constraints h(x) = 0: values (m_eq) and, when not null, the Jacobian, row-major
  // (m_eq x n).
  virtual int NumEqualityConstraints() const { return 0; }
  virtual bool EvaluateEqualities(const double* x, double* values, double* jacobian) const;

  // Stochastic form. NumSamples() > 0 means the objective can be estimated from a minibatch of
  // sample indices in [0, NumSamples()): EvaluateSamples returns an unbiased estimate of f(x) and
  // its gradient (the problem scales the minibatch sum itself).
  virtual std::int64_t NumSamples() const { return 0; }
  virtual bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples,
                               double* objective, double* gradient) const;

  bool IsConstrained() const {
    return NumInequalityConstraints() > 0 || NumEqualityConstraints() > 0;
  }
};

}  // namespace rlsf::solvers
