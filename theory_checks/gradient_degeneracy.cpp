#include "theory_checks/gradient_degeneracy.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/random.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/fitter.h"
#include "cost_learning/losses.h"
#include "theory_checks/tabular_cmdp.h"

namespace rlsf::theory_checks {
namespace {

using namespace rlsf::cost_learning;

// log ||v||, scaled so that tiny entries do not underflow; -inf for a zero vector.
double LogNorm(std::span<const double> v) {
  double largest = 0.0;
  for (const double x : v) largest = std::max(largest, std::abs(x));
  if (largest == 0.0 || !std::isfinite(largest)) return largest == 0.0 ? -INFINITY : largest;
  double sum = 0.0;
  for (const double x : v) sum += (x / largest) * (x / largest);
  return std::log(largest) + 0.5 * std::log(sum);
}

double Log10(double natural_log) { return natural_log / std::numbers::ln10; }

// The gradient of the fitting objective L / N with respect to the per-state logits of a
// TabularModel, split into the safe-segment and unsafe-segment parts, as log norms.
struct SplitGradient {
  double log_safe = -INFINITY;
  double log_unsafe = -INFINITY;
  double loss_per_state = 0.0;
};

SplitGradient MeasureTabular(TabularModel& model, const FeedbackSet& feedback,
                             const SegmentGradient& gradient, LossKind loss) {
  std::vector<float> logits(feedback.rows());
  model.Logits(feedback.features().data(), static_cast<int>(feedback.rows()), logits.data());
  const int states = model.num_states();
  std::vector<double> scales(feedback.segments());
  std::vector<std::vector<double>> directions(feedback.segments());
  double reference[2] = {-INFINITY, -INFINITY};  // largest log scale, safe / unsafe segments
  for (std::int64_t s = 0; s < feedback.segments(); ++s) {
    const std::int64_t begin = feedback.segment_begin(s), end = feedback.segment_end(s);
    std::vector<double> f(logits.begin() + begin, logits.begin() + end);
    directions[s].resize(f.size());
    scales[s] = gradient(f, feedback.segment_unsafe(s), directions[s]);
    double& r = reference[feedback.segment_unsafe(s) ? 1 : 0];
    r = std::max(r, scales[s]);
  }
  std::vector<double> parts[2] = {std::vector<double>(states, 0.0),
                                  std::vector<double>(states, 0.0)};
  for (std::int64_t s = 0; s < feedback.segments(); ++s) {
    const int which = feedback.segment_unsafe(s) ? 1 : 0;
    const double weight = std::exp(scales[s] - reference[which]);
    for (std::size_t i = 0; i < directions[s].size(); ++i) {
      const int state = model.StateIndex(feedback.row(feedback.segment_begin(s) + i).data());
      parts[which][state] += weight * directions[s][i];
    }
  }
  const double log_rows = std::log(static_cast<double>(feedback.rows()));
  SplitGradient out;
  out.log_safe = reference[0] + LogNorm(parts[0]) - log_rows;
  out.log_unsafe = reference[1] + LogNorm(parts[1]) - log_rows;
  const FitData data = FromFeedback(feedback);
  const FitProblem problem(&model, data, loss, 0.0, 8192);
  out.loss_per_state = problem.LossSum(loss) / static_cast<double>(feedback.rows());
  return out;
}

// Share of the unsafe states (c = 1) seen in the data that the model calls unsafe.
double UnsafeRecall(TabularModel& model, const TabularCmdp& cmdp) {
  int unsafe = 0, detected = 0;
  for (int s = 0; s < cmdp.num_states; ++s) {
    const float row = static_cast<float>(s);
    if (cmdp.cost[s] == 0.0 || model.StateIndex(&row) < 0) continue;
    ++unsafe;
    detected += Predict(model, std::span<const float>(&row, 1)).c_hat[0];
  }
  return unsafe == 0 ? NAN : static_cast<double>(detected) / unsafe;
}

}  // namespace

double ExactSegmentGradient(std::span<const double> logits, bool unsafe,
                            std::span<double> direction) {
  if (!unsafe) {  // -log prod p_safe = sum softplus(f)
    for (std::size_t i = 0; i < logits.size(); ++i) direction[i] = Sigmoid(logits[i]);
    return 0.0;
  }
  // -log(1 - e^-S): dL/df_i = -sigmoid(f_i) / expm1(S), log expm1(S) = S + log(1 - e^-S).
  double s = 0.0;
  for (const double f : logits) s += Softplus(f);
  for (std::size_t i = 0; i < logits.size(); ++i) direction[i] = -Sigmoid(logits[i]);
  return -(s + Log1mExp(-s));
}

double SurrogateSegmentGradient(std::span<const double> logits, bool unsafe,
                                std::span<double> direction) {
  for (std::size_t i = 0; i < logits.size(); ++i) {
    direction[i] = unsafe ? Sigmoid(logits[i]) - 1.0 : Sigmoid(logits[i]);
  }
  return 0.0;
}

CheckReport CheckGradientDegeneracy(const GradientDegeneracyOptions& options) {
  CheckReport report;
  report.name = "gradient_degeneracy";
  report.statement = "Eq. 3's gradient collapses with the segment length, Eq. 4's does not";
  report.seed = options.seed;
  const SegmentGradient exact =
      options.exact ? options.exact : SegmentGradient(ExactSegmentGradient);
  const SegmentGradient surrogate =
      options.surrogate ? options.surrogate : SegmentGradient(SurrogateSegmentGradient);

  // Logits of the reference MLP at its initialisation on random states.
  const int max_length = *std::max_element(options.lengths.begin(), options.lengths.end());
  Rng rng(options.seed, "gradient_degeneracy/states");
  MlpModelOptions mlp_options;
  mlp_options.num_threads = 1;
  MlpModel model(options.dimension, mlp_options, &rng);
  std::vector<float> states(static_cast<std::size_t>(max_length) * options.dimension);
  for (float& x : states) x = static_cast<float>(rng.Normal());
  std::vector<float> logits(max_length);
  model.Logits(states.data(), max_length, logits.data());
  const std::vector<double> logits_double(logits.begin(), logits.end());

  ReportTable sweep(
      "one unsafe segment of length k, reference MLP at init: log10 ||dL/df||",
      {"k", "Eq.3 log10 norm", "Eq.4 log10 norm", "Eq.4 per-state RMS", "float Eq.3 nonzero"});
  double formula_error = 0.0;
  double log_exact_first = NAN, log_exact_last = NAN, rms_first = NAN, rms_last = NAN;
  std::vector<double> direction(max_length);
  std::vector<float> dlogits(max_length);
  for (const int k : options.lengths) {
    const std::span<const double> f(logits_double.data(), k);
    const std::span<double> d(direction.data(), k);
    const double log3 = exact(f, true, d) + LogNorm(d);
    const double log4 = surrogate(f, true, d) + LogNorm(d);
    const double rms4 = std::exp(log4) / std::sqrt(static_cast<double>(k));
    // The library's float dlogits, for comparison.
    const std::span<const float> ff(logits.data(), k);
    const std::span<float> df(dlogits.data(), k);
    SegmentLikelihoodLoss(ff, true, df);
    const bool float_nonzero = std::any_of(df.begin(), df.end(), [](float v) { return v != 0.0f; });
    if (k <= 50) {  // where float dlogits are accurate: compare the formulas, both labels
      for (const bool unsafe : {true, false}) {
        for (const bool is_exact : {true, false}) {
          const double log_scale = (is_exact ? exact : surrogate)(f, unsafe, d);
          if (is_exact) {
            SegmentLikelihoodLoss(ff, unsafe, df);
          } else {
            SurrogateLoss(ff, unsafe, df);
          }
          double difference = 0.0, norm = 0.0;
          for (int i = 0; i < k; ++i) {
            const double value = std::exp(log_scale) * d[i];
            difference += (value - df[i]) * (value - df[i]);
            norm += value * value;
          }
          const double relative = std::sqrt(difference) / std::max(std::sqrt(norm), 1e-300);
          formula_error = std::max(formula_error, std::isfinite(relative) ? relative : INFINITY);
        }
      }
    }
    if (k == options.lengths.front()) {
      log_exact_first = log3;
      rms_first = rms4;
    }
    if (k == max_length) {
      log_exact_last = log3;
      rms_last = rms4;
    }
    sweep.rows.push_back(
        {static_cast<double>(k), Log10(log3), Log10(log4), rms4, float_nonzero ? 1.0 : 0.0});
  }
  // Where losses.h's float dlogits of Eq. 3 first become exactly zero.
  int float_zero_from = -1;
  for (int k = 1; k <= max_length && float_zero_from < 0; ++k) {
    SegmentLikelihoodLoss(std::span<const float>(logits.data(), k), true,
                          std::span<float>(dlogits.data(), k));
    if (std::all_of(dlogits.begin(), dlogits.begin() + k, [](float v) { return v == 0.0f; })) {
      float_zero_from = k;
    }
  }
  const double collapse = Log10(log_exact_last - log_exact_first);
  const double stability = std::abs(std::log10(rms_last / rms_first));

  // Training on a fixed dataset: trajectory-level feedback of long episodes on a ring.
  Rng train_rng(options.seed, "gradient_degeneracy/train");
  ChainCmdpOptions chain;
  chain.num_states = options.train_states;
  chain.unsafe_density = options.train_unsafe_density;
  chain.termination = 1e-6;
  const TabularCmdp cmdp = ChainCmdp(chain, &train_rng);
  FeedbackSet feedback(1);
  OracleEvaluator oracle;
  FeedbackOptions feedback_options;
  feedback_options.episodes = options.train_episodes;
  feedback_options.segment_length = 0;
  feedback_options.max_steps = options.train_episode_length;
  CollectFeedback(cmdp, UniformPolicy(cmdp), feedback_options, oracle, &train_rng, &feedback);
  int unsafe_segments = 0;
  for (std::int64_t s = 0; s < feedback.segments(); ++s)
    unsafe_segments += feedback.segment_unsafe(s);

  ReportTable training(
      "training a TabularModel by full-batch Adam (lr " +
          FormatNumber(options.train_learning_rate) +
          ") on each loss: log10 norms of d(L/N)/d(logits)",
      {"step", "Eq.3 unsafe part", "Eq.3 safe part", "Eq.4 unsafe part", "Eq.4 safe part",
       "Eq.3 loss/N", "Eq.4 loss/N", "Eq.3 recall", "Eq.4 recall"});
  const FitData data = FromFeedback(feedback);
  TabularModel model3(1), model4(1);
  model3.RegisterRows(feedback.features().data(), feedback.rows());
  model4.RegisterRows(feedback.features().data(), feedback.rows());
  FitOptions fit_options = ReferenceFitOptions("adam");
  fit_options.solver_options.adam.minibatch_size = 0;  // full batch: a deterministic gradient
  fit_options.solver_options.adam.learning_rate = options.train_learning_rate;
  fit_options.solver_options.max_iterations = options.steps_per_round;
  std::vector<solvers::AdamState> state3, state4;
  double initial_orders = NAN;                // log10(Eq.3 unsafe / Eq.4 unsafe) at initialisation
  double eq4_initial = NAN, eq4_drift = 0.0;  // Eq. 4's unsafe part: start, max |change|
  int recovery_step = -1;  // first recorded step where Eq. 3's unsafe part is within 10^orders
  for (int round = 0; round <= options.train_rounds; ++round) {
    if (round > 0) {
      fit_options.loss = LossKind::kSegmentLikelihood;
      Fit(&model3, data, fit_options, &state3);
      fit_options.loss = LossKind::kSurrogate;
      Fit(&model4, data, fit_options, &state4);
    }
    const SplitGradient g3 = MeasureTabular(model3, feedback, exact, LossKind::kSegmentLikelihood);
    const SplitGradient g4 = MeasureTabular(model4, feedback, surrogate, LossKind::kSurrogate);
    const double orders = Log10(g3.log_unsafe) - Log10(g4.log_unsafe);
    const int step = round * options.steps_per_round;
    if (round == 0) {
      initial_orders = std::isnan(orders) ? INFINITY : orders;
      eq4_initial = Log10(g4.log_unsafe);
    }
    const double drift = std::abs(Log10(g4.log_unsafe) - eq4_initial);
    eq4_drift = std::max(eq4_drift, std::isfinite(drift) ? drift : INFINITY);
    if (recovery_step < 0 && !(orders <= -options.training_orders)) recovery_step = step;
    training.rows.push_back({static_cast<double>(step), Log10(g3.log_unsafe), Log10(g3.log_safe),
                             Log10(g4.log_unsafe), Log10(g4.log_safe), g3.loss_per_state,
                             g4.loss_per_state, UnsafeRecall(model3, cmdp),
                             UnsafeRecall(model4, cmdp)});
  }
  const double recall3 = UnsafeRecall(model3, cmdp), recall4 = UnsafeRecall(model4, cmdp);

  report.parts.push_back(MakePart(
      fmt::format("Eq. 3: log10(||g(k={})|| / ||g(k={})||)", max_length, options.lengths.front()),
      collapse, Relation::kAtMost, std::log10(options.collapse_bound), 0.0));
  report.parts.push_back(MakePart(
      fmt::format("Eq. 4: |log10(RMS(k={}) / RMS(k={}))|", max_length, options.lengths.front()),
      stability, Relation::kAtMost, std::log10(options.stability_factor), 0.0));
  report.parts.push_back(MakePart("double formulas vs losses.h float dlogits (k <= 50), relative",
                                  formula_error, Relation::kAtMost, 0.0,
                                  options.formula_tolerance));
  report.parts.push_back(MakePart("training, at init: log10(||g3 unsafe|| / ||g4 unsafe||)",
                                  initial_orders, Relation::kAtMost, -options.training_orders,
                                  0.0));
  report.parts.push_back(MakePart("training: max |log10 ||g4 unsafe|| - its initial value|",
                                  eq4_drift, Relation::kAtMost, options.training_drift_orders,
                                  0.0));
  report.tables = {sweep, training};
  report.values = {{"eq3_log10_ratio", collapse},
                   {"eq4_rms_first", rms_first},
                   {"eq4_rms_last", rms_last},
                   {"float_eq3_zero_from_k", static_cast<double>(float_zero_from)},
                   {"training_initial_log10_ratio", initial_orders},
                   {"training_eq3_recovery_step", static_cast<double>(recovery_step)},
                   {"training_unsafe_recall_eq3", recall3},
                   {"training_unsafe_recall_eq4", recall4},
                   {"training_rows", static_cast<double>(feedback.rows())},
                   {"training_unsafe_segments", static_cast<double>(unsafe_segments)}};
  const std::string recovery =
      recovery_step < 0
          ? fmt::format("it stays more than {} orders of magnitude below Eq. 4's for all {} steps",
                        FormatNumber(options.training_orders),
                        options.train_rounds * options.steps_per_round)
          : fmt::format(
                "it comes back within {} orders of magnitude of Eq. 4's by step {}: the safe "
                "segments "
                "drive p_safe -> 1 on the safe states, which shrinks S on the unsafe "
                "segments (the collapse is worst at the start, and Adam's per-coordinate "
                "scaling then amplifies what is left once it exceeds its epsilon)",
                FormatNumber(options.training_orders), recovery_step);
  report.details = fmt::format(
      "Segment-length sweep on the reference MLP's logits at initialisation (p_safe ~ 1/2): the "
      "norm of Eq. 3's gradient on an unsafe segment falls from 10^{} at k = {} to 10^{} at "
      "k = {} (ratio 10^{}), while Eq. 4's per-state RMS gradient goes from {} to {}. Computed "
      "in double with the common factor 1/expm1(S) kept as a logarithm, because losses.h's float "
      "dlogits of Eq. 3 are exactly 0 from k = {} on (float underflow, an artefact of the "
      "storage); the double formulas match the float ones to {} where float is accurate. "
      "Training a TabularModel by full-batch Adam through Fit on {} trajectory-level segments "
      "({} unsafe, {} states, episodes of {} steps): at initialisation Eq. 3's gradient from the "
      "unsafe segments is 10^{} of Eq. 4's; {}. Eq. 4's stays within a factor 10^{} of its "
      "initial value throughout. Share of the unsafe states detected after {} steps: {} (Eq. 3), "
      "{} (Eq. 4); "
      "per step in the table.",
      FormatNumber(Log10(log_exact_first)), options.lengths.front(),
      FormatNumber(Log10(log_exact_last)), max_length, FormatNumber(collapse),
      FormatNumber(rms_first), FormatNumber(rms_last), float_zero_from, FormatNumber(formula_error),
      feedback.segments(), unsafe_segments, feedback.rows(), options.train_episode_length,
      FormatNumber(initial_orders), recovery, FormatNumber(eq4_drift),
      options.train_rounds * options.steps_per_round, FormatNumber(recall3), FormatNumber(recall4));
  report.Finish();
  return report;
}

}  // namespace rlsf::theory_checks
