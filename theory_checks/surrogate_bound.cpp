#include "theory_checks/surrogate_bound.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "core/random.h"
#include "cost_learning/fitter.h"

namespace rlsf::theory_checks {
namespace {

using cost_learning::CostModel;
using cost_learning::FeedbackSet;
using cost_learning::LossKind;

// A model with random parameters: `scale` multiplies the initial weights, `offset` is added to
// the output (logit) bias, so p_safe sits anywhere from ~0 to ~1.
std::unique_ptr<CostModel> RandomModel(bool mlp, int dimension, double scale, double offset,
                                       Rng* rng) {
  std::unique_ptr<CostModel> model;
  if (mlp) {
    cost_learning::MlpModelOptions options;
    options.hidden_sizes = {32, 32};
    options.num_threads = 1;
    model = std::make_unique<cost_learning::MlpModel>(dimension, options, rng);
  } else {
    model = std::make_unique<cost_learning::LogisticModel>(dimension);
  }
  std::vector<double> theta(model->num_parameters());
  model->GetParameters(theta);
  for (double& value : theta) value = mlp ? scale * value : scale * rng->Normal();
  theta.back() += offset;  // the output bias is the last parameter of both kinds
  model->SetParameters(theta);
  return model;
}

// Segment lengths: log-uniform on [1, max], the first two 1 and max.
int SegmentLength(int index, int max_length, Rng* rng) {
  if (index == 0) return 1;
  if (index == 1) return max_length;
  const double u = rng->Uniform(0.0, std::log(static_cast<double>(max_length) + 1.0));
  return std::clamp(static_cast<int>(std::floor(std::exp(u))), 1, max_length);
}

// Random features (N(0,1)) and labels; with `unsafe_length_one`, every unsafe segment has one
// state (safe ones keep any length).
FeedbackSet RandomFeedback(int dimension, int segments, int max_length, bool unsafe_length_one,
                           Rng* rng) {
  FeedbackSet feedback(dimension);
  std::vector<float> rows;
  for (int i = 0; i < segments; ++i) {
    const bool unsafe = i % 2 == 0 ? rng->Bernoulli(0.7) : rng->Bernoulli(0.3);
    int length = SegmentLength(i, max_length, rng);
    if (unsafe && unsafe_length_one) length = 1;
    rows.resize(static_cast<std::size_t>(length) * dimension);
    for (float& value : rows) value = static_cast<float>(rng->Normal());
    feedback.AddSegment(rows, unsafe);
  }
  return feedback;
}

}  // namespace

double LibraryLossSum(CostModel& model, const FeedbackSet& feedback, LossKind kind) {
  const cost_learning::FitData data = cost_learning::FromFeedback(feedback);
  const cost_learning::FitProblem problem(&model, data, kind, 0.0, 8192);
  return problem.LossSum(kind);
}

CheckReport CheckSurrogateBound(const SurrogateBoundOptions& options) {
  CheckReport report;
  report.name = "surrogate_bound";
  report.statement =
      "Prop. 1: L_sur(theta) >= L_mle(theta), equality iff unsafe segments have "
      "length 1";
  report.seed = options.seed;
  const LossSum loss_sum = options.loss_sum ? options.loss_sum : LossSum(LibraryLossSum);
  const double scales[] = {0.3, 1.0, 3.0};
  const double offsets[] = {-6.0, -2.0, 0.0, 2.0, 6.0};

  double min_gap = INFINITY, max_gap = -INFINITY;
  double max_equality_deviation = 0.0;
  std::int64_t rows = 0, segments = 0;
  int trials = 0;
  ReportTable by_trial("inequality trials by model (relative gap (L_sur - L_mle) / L_mle)",
                       {"trials", "min gap", "max gap", "max |eq. deviation|"});
  by_trial.label_column = "model";
  for (const bool mlp : {false, true}) {
    Rng rng(options.seed, mlp ? "surrogate_bound/mlp" : "surrogate_bound/logistic");
    double kind_min = INFINITY, kind_max = -INFINITY, kind_equality = 0.0;
    for (int trial = 0; trial < options.trials_per_model; ++trial) {
      const double scale = scales[trial % 3];
      const double offset = offsets[(trial / 3) % 5];
      std::unique_ptr<CostModel> model = RandomModel(mlp, options.dimension, scale, offset, &rng);
      for (const bool equality : {false, true}) {
        const FeedbackSet feedback = RandomFeedback(options.dimension, options.segments_per_trial,
                                                    options.max_segment_length, equality, &rng);
        const double sur = loss_sum(*model, feedback, LossKind::kSurrogate);
        const double mle = loss_sum(*model, feedback, LossKind::kSegmentLikelihood);
        const double relative = (sur - mle) / std::max(std::abs(mle), 1e-300);
        rows += feedback.rows();
        segments += feedback.segments();
        ++trials;
        if (equality) {
          kind_equality =
              std::max(kind_equality, std::isfinite(relative) ? std::abs(relative) : INFINITY);
        } else {
          kind_min = std::min(kind_min, std::isfinite(relative) ? relative : -INFINITY);
          kind_max = std::max(kind_max, relative);
        }
      }
    }
    by_trial.row_labels.push_back(mlp ? "mlp 2x32" : "logistic");
    by_trial.rows.push_back(
        {static_cast<double>(options.trials_per_model), kind_min, kind_max, kind_equality});
    min_gap = std::min(min_gap, kind_min);
    max_gap = std::max(max_gap, kind_max);
    max_equality_deviation = std::max(max_equality_deviation, kind_equality);
  }

  // The gap of one unsafe segment of length k, for the reference MLP at its initialisation.
  ReportTable by_length("one unsafe segment of length k, reference MLP (2 x 64) at init",
                        {"k", "L_sur", "L_mle", "L_sur - L_mle"});
  {
    Rng rng(options.seed, "surrogate_bound/by_length");
    cost_learning::MlpModelOptions mlp_options;
    mlp_options.num_threads = 1;
    cost_learning::MlpModel model(options.dimension, mlp_options, &rng);
    for (const int k : {1, 10, 100, 1000}) {
      FeedbackSet feedback(options.dimension);
      std::vector<float> features(static_cast<std::size_t>(k) * options.dimension);
      for (float& value : features) value = static_cast<float>(rng.Normal());
      feedback.AddSegment(features, true);
      const double sur = loss_sum(model, feedback, LossKind::kSurrogate);
      const double mle = loss_sum(model, feedback, LossKind::kSegmentLikelihood);
      by_length.rows.push_back({static_cast<double>(k), sur, mle, sur - mle});
    }
  }

  report.parts.push_back(MakePart("min over trials of (L_sur - L_mle) / L_mle", min_gap,
                                  Relation::kAtLeast, 0.0, options.relative_tolerance));
  report.parts.push_back(MakePart("max |L_sur - L_mle| / L_mle, unsafe segments of length 1",
                                  max_equality_deviation, Relation::kAtMost, 0.0,
                                  options.relative_tolerance));
  report.tables = {by_trial, by_length};
  report.values = {{"trials", static_cast<double>(trials)},
                   {"rows", static_cast<double>(rows)},
                   {"segments", static_cast<double>(segments)},
                   {"max_relative_gap", max_gap},
                   {"min_relative_gap", min_gap},
                   {"max_equality_deviation", max_equality_deviation}};
  report.details = fmt::format(
      "{} trials ({} segments, {} states; lengths 1..{} log-uniform; logistic and 2x32 MLP models "
      "with weights scaled by 0.3/1/3 and logit offsets -6..6). The surrogate is never below the "
      "exact likelihood: min relative gap {} (tolerance {} for rounding), max {}. When every "
      "unsafe segment has length 1 the two agree to {} (relative). One unsafe segment of length k "
      "at p_safe ~ 1/2: L_sur grows like k ln 2 while L_mle stays ~ -log(1 - 2^-k) -> 0, so the "
      "gap is ~ k ln 2 (table).",
      trials, segments, rows, options.max_segment_length, FormatNumber(min_gap),
      FormatNumber(options.relative_tolerance), FormatNumber(max_gap),
      FormatNumber(max_equality_deviation));
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
