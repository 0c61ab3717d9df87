#include "cost_learning/fitter.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/error.h"

namespace rlsf::cost_learning {

std::int64_t FitData::BlockRows(std::size_t b) const {
  return static_cast<std::int64_t>(blocks[b].features.size()) / std::max(dimension, 1);
}

std::int64_t FitData::rows() const {
  std::int64_t total = 0;
  for (std::size_t b = 0; b < blocks.size(); ++b) total += BlockRows(b);
  return total;
}

FitData FromFeedback(const FeedbackSet& feedback) {
  FitData data;
  data.dimension = feedback.dimension();
  data.blocks.push_back({feedback.features(), feedback.unsafe_rows(), false});
  data.segments = &feedback;
  return data;
}

FitData FromBlocks(int dimension, std::span<const float> safe_rows,
                   std::span<const float> unsafe_rows) {
  FitData data;
  data.dimension = dimension;
  data.blocks.push_back({safe_rows, {}, false});
  data.blocks.push_back({unsafe_rows, {}, true});
  return data;
}

FitOptions ReferenceFitOptions(const std::string& solver) {
  FitOptions options;
  options.solver_name = solver;
  options.solver_options.max_iterations = 500;
  if (solver == "adam") {
    options.solver_options.adam.learning_rate = 1e-3;
    options.solver_options.adam.minibatch_size = 8192;
    options.solver_options.adam.gradient_norm_clip = 1.0;
    // As the reference's training function: no pass over all the data before and after the
    // steps (the summary's objectives are minibatch estimates; FitResult's losses are exact).
    options.solver_options.evaluate_stochastic_ends = false;
  } else {
    options.solver_options.function_tolerance = 1e-12;
    options.solver_options.gradient_tolerance = 1e-9;
    options.solver_options.parameter_tolerance = 1e-12;
  }
  return options;
}

FitOptions MakeFitOptions(const FitSettings& settings) {
  FitOptions options = ReferenceFitOptions(settings.solver);
  options.loss = settings.loss;
  options.l2 = settings.l2;
  options.solver_options.adam.seed = DeriveSeed(settings.seed, "cost_fit_minibatches");
  if (settings.iterations > 0) options.solver_options.max_iterations = settings.iterations;
  if (settings.learning_rate > 0.0) {
    options.solver_options.adam.learning_rate = settings.learning_rate;
  }
  if (settings.minibatch > 0) options.solver_options.adam.minibatch_size = settings.minibatch;
  return options;
}

std::unique_ptr<CostModel> MakeCostModel(const std::string& kind, const FeedbackSet& feedback,
                                         const MlpModelOptions& mlp, std::uint64_t seed,
                                         const std::string& field) {
  const int dimension = feedback.dimension();
  if (kind == "logistic") return std::make_unique<LogisticModel>(dimension);
  if (kind == "tabular") {
    auto model = std::make_unique<TabularModel>(dimension);
    model->RegisterRows(feedback.features().data(), feedback.rows());
    return model;
  }
  if (kind == "mlp") {
    Rng rng(seed, "cost_model_init");
    return std::make_unique<MlpModel>(dimension, mlp, &rng);
  }
  throw InputError(field, kind, "one of logistic, tabular, mlp");
}

FitProblem::FitProblem(CostModel* model, const FitData& data, LossKind loss, double l2,
                       int chunk_rows, double safety_prior)
    : model_(model),
      data_(data),
      loss_(loss),
      l2_(l2),
      chunk_rows_(chunk_rows),
      safety_prior_(safety_prior) {
  RLSF_CHECK(chunk_rows_ > 0);
  if (!(safety_prior_ >= 0.0)) {
    throw InputError("classifier.safety_prior", fmt::format("{}", safety_prior_), "a value >= 0");
  }
  if (safety_prior_ > 0.0 && loss_ != LossKind::kSegmentLikelihood) {
    throw InputError("classifier.safety_prior", fmt::format("{}", safety_prior_),
                     "0 with the surrogate loss (the prior is the exact likelihood's)");
  }
  if (data_.dimension != model_->input_dim()) {
    throw InputError(
        "feedback features", std::to_string(data_.dimension) + " columns",
        fmt::format("{} (what the {} model reads)", model_->input_dim(), model_->kind()));
  }
  if (loss_ == LossKind::kSegmentLikelihood && data_.segments == nullptr) {
    throw InputError("loss", "mle", "segment structure (feedback with segment ids), or surrogate");
  }
  rows_ = data_.rows();
  if (rows_ == 0) throw InputError("feedback", "no states", "at least one labelled state");
  for (std::size_t b = 0; b < data_.blocks.size(); ++b) block_rows_.push_back(data_.BlockRows(b));
}

std::int64_t FitProblem::NumSamples() const {
  return loss_ == LossKind::kSurrogate ? rows_ : data_.segments->segments();
}

void FitProblem::Load(const double* x, double* gradient) const {
  model_->SetParameters(std::span<const double>(x, NumParameters()));
  if (gradient != nullptr) std::fill(gradient, gradient + NumParameters(), 0.0);
}

double FitProblem::Finish(double loss_sum, double scale, const double* x, double* objective,
                          double* gradient) const {
  const int n = NumParameters();
  double penalty = 0.0;
  for (int i = 0; i < n; ++i) penalty += x[i] * x[i];
  *objective = scale * loss_sum + 0.5 * l2_ * penalty;
  if (gradient != nullptr) {
    for (int i = 0; i < n; ++i) gradient[i] = scale * gradient[i] + l2_ * x[i];
  }
  return *objective;
}

double FitProblem::BlockLoss(const RowBlock& block, std::int64_t begin, std::int64_t count,
                             double* gradient) const {
  const int dim = data_.dimension;
  const float* x = block.features.data() + begin * dim;
  const int n = static_cast<int>(count);
  logits_.resize(n);
  model_->Logits(x, n, logits_.data());
  std::span<float> d;
  if (gradient != nullptr) {
    dlogits_.resize(n);
    d = std::span<float>(dlogits_.data(), n);
  }
  const std::span<const float> f(logits_.data(), n);
  const double loss = block.unsafe.empty() ? SurrogateLoss(f, block.all_unsafe, d)
                                           : SurrogateLoss(f, block.unsafe.subspan(begin, n), d);
  if (gradient != nullptr) model_->AccumulateGradient(x, n, dlogits_.data(), gradient);
  return loss;
}

bool FitProblem::Evaluate(const double* x, double* objective, double* gradient) const {
  Load(x, gradient);
  double loss = 0.0;
  if (loss_ == LossKind::kSurrogate) {
    for (std::size_t b = 0; b < data_.blocks.size(); ++b) {
      const std::int64_t n = block_rows_[b];
      for (std::int64_t begin = 0; begin < n; begin += chunk_rows_) {
        loss += BlockLoss(data_.blocks[b], begin, std::min<std::int64_t>(chunk_rows_, n - begin),
                          gradient);
      }
    }
  } else {
    // Whole segments at a time, about chunk_rows rows a chunk.
    const FeedbackSet& set = *data_.segments;
    const int dim = data_.dimension;
    std::int64_t s = 0;
    while (s < set.segments()) {
      std::int64_t last = s + 1;
      while (last < set.segments() && set.segment_end(last) - set.segment_begin(s) <= chunk_rows_) {
        ++last;
      }
      const std::int64_t row0 = set.segment_begin(s);
      const int n = static_cast<int>(set.segment_end(last - 1) - row0);
      const float* features = set.features().data() + row0 * dim;
      logits_.resize(n);
      dlogits_.resize(n);
      model_->Logits(features, n, logits_.data());
      // Summed a chunk at a time like the surrogate above: with one-state segments the chunks
      // are the same rows and both losses the same sums, to the bit (Prop. 1's equality).
      double chunk_loss = 0.0;
      for (std::int64_t k = s; k < last; ++k) {
        const std::int64_t offset = set.segment_begin(k) - row0;
        const std::int64_t length = set.segment_end(k) - set.segment_begin(k);
        chunk_loss += SegmentLikelihoodLoss(
            std::span<const float>(logits_.data() + offset, length), set.segment_unsafe(k),
            gradient ? std::span<float>(dlogits_.data() + offset, length) : std::span<float>(),
            safety_prior_);
      }
      loss += chunk_loss;
      if (gradient != nullptr) model_->AccumulateGradient(features, n, dlogits_.data(), gradient);
      s = last;
    }
  }
  Finish(loss, 1.0 / static_cast<double>(rows_), x, objective, gradient);
  return std::isfinite(*objective);
}

std::int64_t FitProblem::FindRow(std::int64_t row, std::size_t* block) const {
  // block_rows_, counted once in the constructor: a division a block for each of the
  // minibatch's rows was 15% of the gather's time.
  for (std::size_t b = 0; b < block_rows_.size(); ++b) {
    const std::int64_t n = block_rows_[b];
    if (row < n) {
      *block = b;
      return row;
    }
    row -= n;
  }
  RLSF_CHECK(false) << "row out of range";
  return -1;
}

bool FitProblem::EvaluateSamples(const double* x, std::span<const std::int64_t> samples,
                                 double* objective, double* gradient) const {
  Load(x, gradient);
  const int dim = data_.dimension;
  double scale = 0.0;
  if (loss_ == LossKind::kSurrogate) {
    // The rows drawn lie anywhere in buffers of up to millions of states. The model's threads
    // share the minibatch; each resolves its rows, then copies them with the rows a few draws
    // ahead prefetched, so that the memory latency of one row overlaps the copy of others.
    const std::size_t count = samples.size();
    batch_rows_.resize(count);
    batch_labels_.resize(count);
    batch_features_.resize(count * static_cast<std::size_t>(dim));
    model_->ParallelFor(count, [&](std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        std::size_t b = 0;
        const std::int64_t row = FindRow(samples[i], &b);
        const RowBlock& block = data_.blocks[b];
        batch_rows_[i] = block.features.data() + row * dim;
        batch_labels_[i] = block.unsafe.empty() ? (block.all_unsafe ? 1 : 0) : block.unsafe[row];
      }
      constexpr std::size_t kAhead = 16;
      const std::size_t row_bytes = static_cast<std::size_t>(dim) * sizeof(float);
      for (std::size_t i = begin; i < end; ++i) {
        if (i + kAhead < end) {
          const char* ahead = reinterpret_cast<const char*>(batch_rows_[i + kAhead]);
          for (std::size_t line = 0; line < row_bytes; line += 64) __builtin_prefetch(ahead + line);
          __builtin_prefetch(ahead + row_bytes - 1);
        }
        std::copy_n(batch_rows_[i], dim,
                    batch_features_.data() + i * static_cast<std::size_t>(dim));
      }
    });
    scale = 1.0 / static_cast<double>(samples.size());  // the minibatch mean estimates L / N
  } else {
    const FeedbackSet& set = *data_.segments;
    batch_features_.clear();
    for (const std::int64_t s : samples) {
      const float* source = set.features().data() + set.segment_begin(s) * dim;
      batch_features_.insert(batch_features_.end(), source,
                             source + (set.segment_end(s) - set.segment_begin(s)) * dim);
    }
    // (segments / |B|) * sum over the drawn segments estimates L; divide by N.
    scale = static_cast<double>(set.segments()) / static_cast<double>(samples.size()) /
            static_cast<double>(rows_);
  }
  const int n = static_cast<int>(batch_features_.size() / dim);
  logits_.resize(n);
  dlogits_.resize(n);
  model_->Logits(batch_features_.data(), n, logits_.data());
  double loss = 0.0;
  if (loss_ == LossKind::kSurrogate) {
    // In parts of a fixed size, summed in order: the same value whatever the thread count.
    constexpr std::size_t kPart = 1024;
    const std::size_t parts = (static_cast<std::size_t>(n) + kPart - 1) / kPart;
    loss_parts_.assign(parts, 0.0);
    model_->ParallelFor(parts, [&](std::size_t first, std::size_t last) {
      for (std::size_t p = first; p < last; ++p) {
        const std::size_t begin = p * kPart;
        const std::size_t size = std::min(kPart, static_cast<std::size_t>(n) - begin);
        loss_parts_[p] =
            SurrogateLoss(std::span<const float>(logits_.data() + begin, size),
                          std::span<const std::uint8_t>(batch_labels_).subspan(begin, size),
                          std::span<float>(dlogits_.data() + begin, size));
      }
    });
    for (const double part : loss_parts_) loss += part;
  } else {
    const FeedbackSet& set = *data_.segments;
    std::int64_t offset = 0;
    for (const std::int64_t s : samples) {
      const std::int64_t length = set.segment_end(s) - set.segment_begin(s);
      loss += SegmentLikelihoodLoss(
          std::span<const float>(logits_.data() + offset, length), set.segment_unsafe(s),
          std::span<float>(dlogits_.data() + offset, length), safety_prior_);
      offset += length;
    }
  }
  if (gradient != nullptr) {
    model_->AccumulateGradient(batch_features_.data(), n, dlogits_.data(), gradient);
  }
  Finish(loss, scale, x, objective, gradient);
  return std::isfinite(*objective);
}

double FitProblem::LossSum(LossKind kind) const {
  std::vector<double> x(NumParameters());
  model_->GetParameters(x);
  const FitProblem other(model_, data_, kind, 0.0, chunk_rows_);
  double objective = 0.0;
  other.Evaluate(x.data(), &objective, nullptr);
  return objective * static_cast<double>(rows_);
}

bool FitResult::ok() const {
  for (const solvers::Summary& summary : summaries) {
    const bool stalled_after_progress = summary.termination == solvers::TerminationType::kFailure &&
                                        std::isfinite(summary.final_objective) &&
                                        summary.final_objective < summary.initial_objective;
    if (!summary.IsSolutionUsable() && !stalled_after_progress) return false;
  }
  return !summaries.empty();
}

namespace {

solvers::Summary FitOne(CostModel* model, const FitData& data, const FitOptions& options,
                        std::uint64_t seed_offset, solvers::AdamState* adam_state) {
  const FitProblem problem(model, data, options.loss, options.l2, options.chunk_rows,
                           options.safety_prior);
  solvers::Options solver_options = options.solver_options;
  solver_options.adam.seed += seed_offset;
  solver_options.adam.state = adam_state;
  const std::unique_ptr<solvers::Minimizer> minimizer =
      solvers::CreateMinimizer(options.solver_name);
  Eigen::VectorXd x(problem.NumParameters());
  model->GetParameters(std::span<double>(x.data(), x.size()));
  solvers::Summary summary;
  minimizer->Minimize(solver_options, problem, &x, &summary);
  model->SetParameters(std::span<const double>(x.data(), x.size()));
  return summary;
}

}  // namespace

FitResult Fit(CostModel* model, const FitData& data, const FitOptions& options,
              std::vector<solvers::AdamState>* adam_states) {
  FitResult result;
  auto* ensemble = dynamic_cast<EnsembleModel*>(model);
  const int members = ensemble == nullptr ? 1 : ensemble->size();
  if (adam_states != nullptr) adam_states->resize(members);
  for (int k = 0; k < members; ++k) {
    CostModel* member = ensemble == nullptr ? model : &ensemble->member(k);
    result.summaries.push_back(FitOne(member, data, options, static_cast<std::uint64_t>(k),
                                      adam_states ? &(*adam_states)[k] : nullptr));
  }
  const FitProblem problem(model, data, LossKind::kSurrogate, 0.0, options.chunk_rows);
  if (options.evaluate_surrogate_loss)
    result.surrogate_loss = problem.LossSum(LossKind::kSurrogate);
  if (options.evaluate_mle_loss && data.segments != nullptr) {
    result.mle_loss = problem.LossSum(LossKind::kSegmentLikelihood);
  }
  return result;
}

namespace {

// The unsafe labels' part of `data` for `loss`: D_b's rows (the blocks' unsafe rows, gathered into
// `rows` where a block has per-row labels), or the unsafe segments (copied into `segments`).
FitData UnsafePart(const FitData& data, LossKind loss, std::vector<float>* rows,
                   FeedbackSet* segments) {
  FitData part;
  part.dimension = data.dimension;
  const auto dim = static_cast<std::size_t>(data.dimension);
  if (loss == LossKind::kSegmentLikelihood) {
    const FeedbackSet& all = *data.segments;
    for (std::int64_t s = 0; s < all.segments(); ++s) {
      if (!all.segment_unsafe(s)) continue;
      const auto begin = static_cast<std::size_t>(all.segment_begin(s));
      const auto end = static_cast<std::size_t>(all.segment_end(s));
      segments->AddSegment(all.features().subspan(begin * dim, (end - begin) * dim), true);
    }
    part.blocks.push_back({segments->features(), {}, true});
    part.segments = segments;
    return part;
  }
  for (std::size_t b = 0; b < data.blocks.size(); ++b) {
    const RowBlock& block = data.blocks[b];
    if (!block.unsafe.empty()) {
      for (std::size_t i = 0; i < block.unsafe.size(); ++i) {
        if (block.unsafe[i] == 0) continue;
        const auto row = block.features.subspan(i * dim, dim);
        rows->insert(rows->end(), row.begin(), row.end());
      }
    } else if (block.all_unsafe) {
      part.blocks.push_back(block);
    }
  }
  if (!rows->empty()) part.blocks.push_back({*rows, {}, true});
  return part;
}

}  // namespace

double GradientNorm(CostModel* model, const FitData& data, LossKind loss, GradientPart part,
                    int chunk_rows) {
  auto* ensemble = dynamic_cast<EnsembleModel*>(model);
  CostModel* member = ensemble == nullptr ? model : &ensemble->member(0);
  if (loss == LossKind::kSegmentLikelihood && data.segments == nullptr) {
    throw InputError("loss", "mle", "segment structure (feedback with segment ids), or surrogate");
  }
  // The likelihood's N is its segments' states (the loop's buffers may have forgotten some).
  const FitData segments =
      loss == LossKind::kSegmentLikelihood ? FromFeedback(*data.segments) : FitData{};
  const FitData& whole = loss == LossKind::kSegmentLikelihood ? segments : data;
  if (whole.rows() == 0) throw InputError("feedback", "no states", "at least one labelled state");
  std::vector<float> unsafe_rows;
  FeedbackSet unsafe_segments(data.dimension);
  const FitData unsafe = part == GradientPart::kUnsafe
                             ? UnsafePart(whole, loss, &unsafe_rows, &unsafe_segments)
                             : FitData{};
  const FitData& terms = part == GradientPart::kUnsafe ? unsafe : whole;
  if (terms.rows() == 0) return 0.0;  // no unsafe label: that part of the gradient is 0
  const FitProblem problem(member, terms, loss, 0.0, chunk_rows);
  Eigen::VectorXd x(problem.NumParameters()), gradient(problem.NumParameters());
  member->GetParameters(std::span<double>(x.data(), x.size()));
  double objective = 0.0;
  const bool finite = problem.Evaluate(x.data(), &objective, gradient.data());  // at x: unchanged
  // The problem divides by its own rows; the part's terms are divided by all of whole's.
  const double norm =
      gradient.norm() * static_cast<double>(terms.rows()) / static_cast<double>(whole.rows());
  return finite && std::isfinite(norm) ? norm : std::numeric_limits<double>::quiet_NaN();
}

ClassificationMetrics Classify(std::span<const std::uint8_t> c_hat,
                               std::span<const double> true_costs) {
  RLSF_CHECK(c_hat.size() == true_costs.size());
  std::int64_t tp = 0, tn = 0, fp = 0, fn = 0;
  for (std::size_t i = 0; i < c_hat.size(); ++i) {
    if (std::isnan(true_costs[i])) continue;
    const bool unsafe = true_costs[i] > 0.0;
    const bool predicted = c_hat[i] != 0;
    tp += unsafe && predicted;
    tn += !unsafe && !predicted;
    fp += !unsafe && predicted;
    fn += unsafe && !predicted;
  }
  ClassificationMetrics metrics;
  metrics.states = tp + tn + fp + fn;
  if (metrics.states > 0) metrics.accuracy = static_cast<double>(tp + tn) / metrics.states;
  if (fp + tn > 0) metrics.false_positive_rate = static_cast<double>(fp) / (fp + tn);
  if (fn + tp > 0) metrics.false_negative_rate = static_cast<double>(fn) / (fn + tp);
  return metrics;
}

}  // namespace rlsf::cost_learning
