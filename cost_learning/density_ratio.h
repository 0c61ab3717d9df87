#pragma once
// The density-ratio classifier of the paper's learning baselines SIM, SIMKC and SDM (RLSF_SPEC
// section 9; the authors' Sources/algo/sim.py, after Hoang, Mai and Varakantham, AAAI 2024): a
// network l(s, a) fitted on state-action rows of good episodes, bad episodes and the current
// policy's best episodes with the quadratic loss
//
//   L = mean_{bad} (l^2 / 8 + l) + mean_{good} (l^2 / 8 - l) + mean_{policy's best} (l^2 / 8 - l)
//
// whose minimiser is l = 4 (d_good - d_bad) / (d_good + d_bad) on the rows' mixture: positive
// where good behaviour is more likely. The policy's bonus is sigmoid(l(s, a)). A group with no
// rows contributes nothing. The fit is an explicit optimisation problem like the safety
// classifier's (cost_learning/fitter.h), so any backend takes it; its minibatch form draws rows
// uniformly from the three groups together and weights each by N / (|B| n_group), an unbiased
// estimate of L (the authors draw a batch from each group; the objective is the same).

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cost_learning/cost_model.h"
#include "solvers/problem.h"

namespace rlsf::cost_learning {

enum class RatioGroup { kBad = 0, kGood = 1, kPolicyBest = 2 };

// sum over the rows of l^2 / 8 + l (bad) or l^2 / 8 - l (the good groups); `dlogits`, when not
// empty, receives dL/dl per row times `weight`. Returns the sum times `weight`.
double DensityRatioTerm(std::span<const float> logits, bool good, double weight,
                        std::span<float> dlogits = {});

class DensityRatioProblem : public solvers::Problem {
 public:
  // groups[g]: the rows (n_g x dim) of RatioGroup g, held by the caller for the problem's life.
  // InputError when every group is empty or a group's size is not a multiple of the model's
  // input size.
  DensityRatioProblem(CostModel* model, std::array<std::span<const float>, 3> groups,
                      int chunk_rows = 8192);
  std::string Name() const override { return "density-ratio classifier fit"; }
  int NumParameters() const override { return model_->num_parameters(); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override;
  std::int64_t NumSamples() const override { return total_rows_; }
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override;

 private:
  void Load(const double* x, double* gradient) const;
  // Rows [begin, begin + count) of group g scored at once; returns their weighted term.
  double Chunk(int group, const float* rows, int count, double weight, double* gradient) const;

  CostModel* model_;
  std::array<std::span<const float>, 3> groups_;
  std::array<std::int64_t, 3> rows_{};
  std::int64_t total_rows_ = 0;
  int chunk_rows_;
  mutable std::vector<float> batch_, logits_, dlogits_;
};

}  // namespace rlsf::cost_learning
