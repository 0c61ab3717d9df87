#pragma once
// Fitting a cost model is an explicit optimisation problem handed to any solver backend:
//
//   minimise_theta  L(theta) / N  (+ l2/2 |theta|^2)
//
// with L the surrogate (Eq. 4) or the exact segment likelihood (Eq. 3), N the number of rows
// (states), so that Adam's gradient clipping sees the per-state mean as in the reference. The
// minibatch form draws rows (surrogate) or segments (exact likelihood) uniformly, which draws from
// D_g and D_b in proportion to their sizes.

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "cost_learning/cost_model.h"
#include "cost_learning/feedback.h"
#include "cost_learning/losses.h"
#include "solvers/minimizer.h"
#include "solvers/problem.h"

namespace rlsf::cost_learning {

// Rows to fit on: features (rows x dim) with a label each, or all with one label. The RLSF loop
// passes D_g and D_b as two blocks; a FeedbackSet is one block with per-row labels.
struct RowBlock {
  std::span<const float> features;
  std::span<const std::uint8_t> unsafe;  // per row; empty: every row has label `all_unsafe`
  bool all_unsafe = false;
};

struct FitData {
  int dimension = 0;
  std::vector<RowBlock> blocks;                 // for the surrogate
  const FeedbackSet* segments = nullptr;        // for the exact likelihood (and the surrogate)
  std::int64_t BlockRows(std::size_t b) const;  // rows (states) in blocks[b]
  std::int64_t rows() const;                    // in all the blocks
};
FitData FromFeedback(const FeedbackSet& feedback);
FitData FromBlocks(int dimension, std::span<const float> safe_rows,
                   std::span<const float> unsafe_rows);

struct FitOptions {
  std::string solver_name = "adam";
  LossKind loss = LossKind::kSurrogate;
  solvers::Options solver_options;  // ReferenceFitOptions() sets the reference's Adam schedule
  double l2 = 0.0;
  double safety_prior = 0.0;  // mle only: SegmentLikelihoodLoss's prior (0: the exact Eq. 3)
  int chunk_rows = 8192;      // full-batch evaluations score this many rows at once
  // After the fit, FitResult's losses over all the data (a forward pass each): the surrogate,
  // and the segment likelihood where the data has segments. Off: NaN.
  bool evaluate_surrogate_loss = true;
  bool evaluate_mle_loss = true;
};
// The reference schedule: Adam, 500 steps, minibatch 8192, learning rate 1e-3, gradient-norm
// clip 1, no full-data objective at the ends of the solve (its summary reports minibatch
// estimates). With `solver` a full-batch backend: up to 500 iterations, tight tolerances.
FitOptions ReferenceFitOptions(const std::string& solver = "adam");

// The settings of an offline fit by name (`rlsf fit-cost`, the Python module's fit_cost): the
// reference schedule of `solver` with `loss` and `l2`, Adam's minibatches drawn from `seed`
// (stream "cost_fit_minibatches"); iterations, learning_rate and minibatch replace the
// schedule's where they are > 0.
struct FitSettings {
  std::string solver = "adam";
  LossKind loss = LossKind::kSurrogate;
  double l2 = 0.0;
  std::uint64_t seed = 0;
  int iterations = 0;
  double learning_rate = 0.0;
  std::int64_t minibatch = 0;
};
FitOptions MakeFitOptions(const FitSettings& settings);

// A fresh model of `kind` (logistic, tabular or mlp) for feedback.dimension() features: tabular
// registers the feedback's rows; mlp takes `mlp`'s layers and threads and draws its weights from
// `seed` (stream "cost_model_init"). Another kind throws InputError(field, kind, the kinds).
std::unique_ptr<CostModel> MakeCostModel(const std::string& kind, const FeedbackSet& feedback,
                                         const MlpModelOptions& mlp, std::uint64_t seed,
                                         const std::string& field = "--model");

// The fitting problem itself, for solvers and tests.
class FitProblem : public solvers::Problem {
 public:
  // `safety_prior`: the mle loss's prior term (SegmentLikelihoodLoss), in the objective; LossSum
  // leaves it out, as it leaves out l2.
  FitProblem(CostModel* model, const FitData& data, LossKind loss, double l2, int chunk_rows,
             double safety_prior = 0.0);
  // The problem keeps a reference to the data: a temporary would not outlive it.
  FitProblem(CostModel* model, FitData&& data, LossKind loss, double l2, int chunk_rows,
             double safety_prior = 0.0) = delete;
  std::string Name() const override { return "cost model fit (" + LossName(loss_) + ")"; }
  int NumParameters() const override { return model_->num_parameters(); }
  bool Evaluate(const double* x, double* objective, double* gradient) const override;
  std::int64_t NumSamples() const override;
  bool EvaluateSamples(const double* x, std::span<const std::int64_t> samples, double* objective,
                       double* gradient) const override;
  // L (the sum, unnormalised, without l2) at the model's current parameters.
  double LossSum(LossKind kind) const;

 private:
  void Load(const double* x, double* gradient) const;
  double Finish(double loss_sum, double scale, const double* x, double* objective,
                double* gradient) const;
  double BlockLoss(const RowBlock& block, std::int64_t begin, std::int64_t count,
                   double* gradient) const;
  double SegmentLoss(std::int64_t segment, double* gradient) const;
  std::int64_t FindRow(std::int64_t row, std::size_t* block) const;

  CostModel* model_;
  const FitData& data_;
  LossKind loss_;
  double l2_;
  int chunk_rows_;
  double safety_prior_;
  std::int64_t rows_;
  std::vector<std::int64_t> block_rows_;  // data_.BlockRows(b) for each block
  mutable std::vector<float> batch_features_, logits_, dlogits_;
  mutable std::vector<std::uint8_t> batch_labels_;
  mutable std::vector<const float*> batch_rows_;
  mutable std::vector<double> loss_parts_;  // a minibatch's surrogate, part by part
};

struct FitResult {
  std::vector<solvers::Summary> summaries;  // one per ensemble member (one for other models)
  // Sums over the data, at the fitted parameters (NaN where FitOptions turned them off).
  double surrogate_loss = std::numeric_limits<double>::quiet_NaN();
  double mle_loss = std::numeric_limits<double>::quiet_NaN();  // NaN without segments
  // Every member's solve ended at a usable point, or with the backend's own FAILURE (a line
  // search that could not go on, as float networks cause near an optimum) after lowering the
  // objective. A non-finite value or an error thrown by the problem is never usable.
  bool ok() const;
};

// Fits `model` (an ensemble member by member, seeds offset per member) from its current
// parameters (a warm start). `adam_states`, when given, holds one AdamState per member, kept
// between calls. Throws InputError for an unknown solver or one that cannot take the problem.
FitResult Fit(CostModel* model, const FitData& data, const FitOptions& options,
              std::vector<solvers::AdamState>* adam_states = nullptr);

// Which terms of L GradientNorm differentiates: all, or only those of the unsafe labels (D_b's
// rows for the surrogate, the unsafe segments for the likelihood), still divided by all the N
// states: the part of the gradient the unsafe labels contribute, the one Eq. 3 loses on long
// segments (safe segments' terms are the same in both losses).
enum class GradientPart { kAll, kUnsafe };

// |grad L(theta) / N| at the model's current parameters over all the data (one forward and
// backward pass; no l2, no prior; an ensemble: its first member), N the states `loss` reads: the
// blocks' rows for the surrogate, the segments' states for the exact likelihood (which needs
// data.segments). Eq. 3's unsafe part vanishes as an unsafe segment grows, Eq. 4's does not (the
// rebuttal's figure; theory check gradient_degeneracy). 0 for kUnsafe without unsafe labels; NaN
// where the gradient is not finite.
double GradientNorm(CostModel* model, const FitData& data, LossKind loss,
                    GradientPart part = GradientPart::kAll, int chunk_rows = 8192);

// Classification of states against their true costs (c_hat vs 1[c > 0]).
struct ClassificationMetrics {
  std::int64_t states = 0;
  double accuracy = std::numeric_limits<double>::quiet_NaN();
  double false_positive_rate = std::numeric_limits<double>::quiet_NaN();  // safe called unsafe
  double false_negative_rate = std::numeric_limits<double>::quiet_NaN();  // unsafe called safe
};
ClassificationMetrics Classify(std::span<const std::uint8_t> c_hat,
                               std::span<const double> true_costs);

}  // namespace rlsf::cost_learning
