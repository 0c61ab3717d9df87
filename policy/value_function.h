#pragma once
// Critics: V(s) for the reward and V_c(s) for the cost, each an Mlp with one output, fitted to
// returns by regression written as a solvers::Problem:
//
//   minimise_w  mean_i (V_w(s_i) - target_i)^2        (the reference's loss: no 1/2)
//
// Shapes: observations (rows x obs_dim) float, row-major, normalised; values and targets (rows).

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "core/mlp.h"
#include "core/random.h"
#include "solvers/problem.h"

namespace rlsf::policy {

struct ValueFunctionOptions {
  std::vector<int> hidden_sizes = {64, 64};
  Activation activation = Activation::kRelu;
  MlpInitOptions init;  // default Xavier uniform, bias 0.01 (the reference)
};
// The RLSF reference: 3 x 256 ReLU, Xavier uniform, bias 0.01.
ValueFunctionOptions ReferenceValueFunctionOptions();

class ValueFunction {
 public:
  ValueFunction() = default;
  ValueFunction(int obs_dim, const ValueFunctionOptions& options, Rng* init_rng);
  explicit ValueFunction(Mlp network);  // network with one output (else InputError)

  int obs_dim() const { return network_.input_size(); }
  const Mlp& network() const { return network_; }
  Mlp& mutable_network() { return network_; }
  std::size_t num_parameters() const { return network_.num_parameters(); }

  // values (batch) = V(observations (batch x obs_dim)).
  void Predict(const float* observations, int batch, MlpWorkspace* workspace, float* values) const {
    network_.Forward(observations, batch, workspace, values);
  }

  void Write(std::ostream& out) const { network_.Write(out); }
  void ReadParameters(std::istream& in) { network_.ReadParameters(in); }

 private:
  Mlp network_;
};

// The regression as an explicit problem; x = the network's flat parameters (double). The data
// views and the workspace must outlive the problem; the critic's parameters are overwritten by
// each evaluation (call critic->mutable_network().SetParameters(x) after a solve to be sure they
// hold the solution).
class ValueLossProblem : public solvers::Problem {
 public:
  ValueLossProblem(ValueFunction* critic, const float* observations, const float* targets,
                   std::int64_t rows, MlpWorkspace* workspace, std::string name = "value loss");
  std::string Name() const override { return name_; }
  int NumParameters() const override { return static_cast<int>(critic_->num_parameters()); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override;
  std::int64_t NumSamples() const override { return rows_; }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override;

  // The loss at the critic's current parameters, forward only. Its predictions (rows) stay
  // readable through last_values() until the next evaluation.
  double CurrentLoss() const;
  std::span<const float> last_values() const;

 private:
  double Loss(const float* observations, const float* targets, std::int64_t rows,
              double* gradient) const;

  ValueFunction* critic_;
  const float* observations_;
  const float* targets_;
  std::int64_t rows_;
  MlpWorkspace* workspace_;
  std::string name_;
  mutable std::vector<float> values_, value_gradient_, parameter_gradient_;
  mutable std::vector<float> gathered_observations_, gathered_targets_;
};

}  // namespace rlsf::policy
