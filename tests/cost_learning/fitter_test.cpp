#include "cost_learning/fitter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/error.h"
#include "core/random.h"
#include "solvers/minimizer.h"

namespace rlsf::cost_learning {
namespace {

// A finite state space: state s is the one-hot-free feature (s), visited in safe segments n_g(s)
// times and in unsafe ones n_b(s) times (state-level segments, so pseudo-labels are exact).
struct Tabular {
  FeedbackSet data{1};
  std::vector<int> n_good, n_bad;
};

Tabular MakeTabular() {
  Tabular t;
  t.n_good = {30, 5, 12, 40, 1};
  t.n_bad = {10, 15, 12, 2, 9};
  for (int s = 0; s < 5; ++s) {
    const std::vector<float> row = {static_cast<float>(s)};
    for (int i = 0; i < t.n_good[s]; ++i) t.data.AddSegment(row, false);
    for (int i = 0; i < t.n_bad[s]; ++i) t.data.AddSegment(row, true);
  }
  return t;
}

std::vector<std::string> FullBatchBackends() {
  std::vector<std::string> names;
  for (const solvers::BackendInfo& info : solvers::ListBackends()) {
    if (info.available && info.capabilities.deterministic) names.push_back(info.name);
  }
  return names;
}

TEST(FitterTest, TabularOptimumIsTheCountRatioForEveryFullBatchBackend) {
  const Tabular t = MakeTabular();
  const FitData data = FromFeedback(t.data);
  const auto backends = FullBatchBackends();
  if (backends.empty()) GTEST_SKIP() << "no full-batch backend in this build";
  for (const std::string& backend : backends) {
    SCOPED_TRACE(backend);
    TabularModel model(1);
    model.RegisterRows(t.data.features().data(), t.data.rows());
    FitOptions options = ReferenceFitOptions(backend);
    options.solver_options.max_iterations = 2000;
    const FitResult result = Fit(&model, data, options);
    ASSERT_TRUE(result.ok()) << result.summaries[0].BriefReport();
    for (int s = 0; s < 5; ++s) {
      const std::vector<float> row = {static_cast<float>(s)};
      const double p = Predict(model, row).p_safe[0];
      const double expected = static_cast<double>(t.n_good[s]) / (t.n_good[s] + t.n_bad[s]);
      EXPECT_NEAR(p, expected, 1e-4) << "state " << s;
    }
    // Prop. 1 at the fitted parameters.
    EXPECT_GE(result.surrogate_loss, result.mle_loss - 1e-9);
  }
}

TEST(FitterTest, AdamReferenceScheduleLearnsALinearBoundary) {
  // Unsafe iff x0 > 0.5, state-level labels.
  Rng rng(9);
  FeedbackSet set(2);
  for (int i = 0; i < 4000; ++i) {
    const std::vector<float> x = {static_cast<float>(rng.Uniform(-2, 2)),
                                  static_cast<float>(rng.Uniform(-2, 2))};
    const std::vector<double> cost = {x[0] > 0.5f ? 1.0 : 0.0};
    set.AddSegment(x, cost[0] > 0.0, cost);
  }
  MlpModelOptions mlp;
  mlp.hidden_sizes = {16, 16};
  mlp.num_threads = 1;
  MlpModel model(2, mlp, &rng);
  FitOptions options = ReferenceFitOptions("adam");
  options.solver_options.adam.learning_rate = 1e-2;
  options.solver_options.adam.minibatch_size = 256;
  const FitData data = FromFeedback(set);
  const FitResult before_fit = [&] {
    FitResult r;
    const FitProblem problem(&model, data, LossKind::kSurrogate, 0.0, 8192);
    r.surrogate_loss = problem.LossSum(LossKind::kSurrogate);
    return r;
  }();
  std::vector<solvers::AdamState> states;
  const FitResult result = Fit(&model, data, options, &states);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(states.size(), 1u);
  EXPECT_EQ(states[0].step, 500);
  EXPECT_LT(result.surrogate_loss, 0.3 * before_fit.surrogate_loss);
  const ClassificationMetrics metrics =
      Classify(Predict(model, set.features()).c_hat, set.true_costs());
  EXPECT_GE(metrics.accuracy, 0.97);
  // Warm start: a second call continues from the same moments.
  Fit(&model, data, options, &states);
  EXPECT_EQ(states[0].step, 1000);
}

TEST(FitterTest, ExactLikelihoodEqualsSurrogateWithStateLevelSegments) {
  const Tabular t = MakeTabular();
  const FitData data = FromFeedback(t.data);
  TabularModel model(1);
  model.RegisterRows(t.data.features().data(), t.data.rows());
  const std::vector<double> logits = {0.3, -1.0, 2.0, 0.0, 1.5};
  model.SetParameters(logits);
  const FitProblem problem(&model, data, LossKind::kSurrogate, 0.0, 16);
  EXPECT_EQ(problem.LossSum(LossKind::kSurrogate), problem.LossSum(LossKind::kSegmentLikelihood));

  // Equal to the bit on many chunks too, so that fit-cost's surrogate_loss >= mle_loss holds
  // where Prop. 1 makes them equal (k = 1), not only up to rounding.
  Rng rng(12);
  FeedbackSet states(3);
  for (int i = 0; i < 20000; ++i) {
    const std::vector<float> x = {static_cast<float>(rng.Normal()),
                                  static_cast<float>(rng.Normal()),
                                  static_cast<float>(rng.Normal())};
    states.AddSegment(x, rng.Uniform(0, 1) < 0.2);
  }
  MlpModelOptions mlp;
  mlp.hidden_sizes = {8};
  mlp.num_threads = 1;
  MlpModel network(3, mlp, &rng);
  const FitData state_data = FromFeedback(states);
  const FitProblem many(&network, state_data, LossKind::kSurrogate, 0.0, 8192);
  EXPECT_EQ(many.LossSum(LossKind::kSurrogate), many.LossSum(LossKind::kSegmentLikelihood));
}

// An unsafe segment of k copies of the state x = 2 and a safe one of m = 5 copies, under
// f(x) = w x + b, N = k + m states: the unsafe labels' part of Eq. 4's gradient is
// k sigmoid(-f) (x, 1) / N, of Eq. 3's k sigmoid(f) / expm1(k softplus(f)) (x, 1) / N, which
// vanishes as k grows (the degeneracy the paper gives as its reason for the surrogate); the safe
// segment's terms are the same in both, m sigmoid(f) (x, 1) / N, the other way.
TEST(FitterTest, GradientNormsAreTheLossesPerStateGradientsAndEq3sVanishWithTheSegment) {
  LogisticModel model(1);
  const std::vector<double> parameters = {-0.4, 0.3};  // f(2) = -0.5: the state looks safe
  model.SetParameters(parameters);
  const double f = -0.5, x = 2.0, scale = std::sqrt(x * x + 1.0);
  const int m = 5;
  double previous_mle = std::numeric_limits<double>::infinity();
  for (const int k : {1, 10, 100}) {
    FeedbackSet segments(1);
    segments.AddSegment(std::vector<float>(k, static_cast<float>(x)), true);
    segments.AddSegment(std::vector<float>(m, static_cast<float>(x)), false);
    const FitData data = FromFeedback(segments);
    const double n = k + m;
    const double surrogate_unsafe = k * Sigmoid(-f) / n;
    const double mle_unsafe = k * Sigmoid(f) / std::expm1(k * Softplus(f)) / n;
    const double safe = m * Sigmoid(f) / n;
    const auto norm = [&](LossKind loss, GradientPart part) {
      return GradientNorm(&model, data, loss, part);
    };
    EXPECT_NEAR(norm(LossKind::kSurrogate, GradientPart::kUnsafe), surrogate_unsafe * scale, 1e-6);
    EXPECT_NEAR(norm(LossKind::kSurrogate, GradientPart::kAll),
                std::abs(surrogate_unsafe - safe) * scale, 1e-6);
    const double mle = norm(LossKind::kSegmentLikelihood, GradientPart::kUnsafe);
    EXPECT_NEAR(mle, mle_unsafe * scale, 1e-6 + 1e-5 * mle) << k;
    EXPECT_NEAR(norm(LossKind::kSegmentLikelihood, GradientPart::kAll),
                std::abs(mle_unsafe - safe) * scale, 1e-6)
        << k;
    if (k == 1) {
      EXPECT_NEAR(mle, norm(LossKind::kSurrogate, GradientPart::kUnsafe), 1e-6);  // Prop. 1
    }
    EXPECT_LT(mle, previous_mle) << k;
    previous_mle = mle;
  }
  EXPECT_LT(previous_mle, 1e-10);  // k = 100: Eq. 3's unsafe label has nothing left to push
  std::vector<double> after(2);
  model.GetParameters(after);
  EXPECT_EQ(after, parameters);  // measured, not moved

  FeedbackSet safe_only(1);
  safe_only.AddSegment(std::vector<float>{1.0f}, false);
  EXPECT_EQ(
      GradientNorm(&model, FromFeedback(safe_only), LossKind::kSurrogate, GradientPart::kUnsafe),
      0.0);  // no unsafe label, no unsafe part
  FitData no_segments = FromFeedback(safe_only);
  no_segments.segments = nullptr;
  EXPECT_THROW(GradientNorm(&model, no_segments, LossKind::kSegmentLikelihood), InputError);
}

TEST(FitterTest, EnsembleMembersAreFittedEachOnTheirOwn) {
  const Tabular t = MakeTabular();
  std::vector<std::unique_ptr<CostModel>> members;
  for (int k = 0; k < 3; ++k) {
    auto m = std::make_unique<TabularModel>(1);
    m->RegisterRows(t.data.features().data(), t.data.rows());
    members.push_back(std::move(m));
  }
  EnsembleModel ensemble(std::move(members));
  FitOptions options = ReferenceFitOptions("adam");
  options.solver_options.adam.learning_rate = 0.05;
  options.solver_options.adam.minibatch_size = 64;
  options.solver_options.max_iterations = 3000;
  const FitResult result = Fit(&ensemble, FromFeedback(t.data), options);
  EXPECT_EQ(result.summaries.size(), 3u);
  // Different minibatch seeds: members differ a little, all near the count ratio.
  std::vector<double> p0(3);
  for (int k = 0; k < 3; ++k) {
    const std::vector<float> row = {0.0f};
    p0[k] = Predict(ensemble.member(k), row).p_safe[0];
    EXPECT_NEAR(p0[k], 0.75, 0.06);
  }
  EXPECT_NE(p0[0], p0[1]);
}

TEST(FitterTest, BlocksFromBuffersAndBadInput) {
  const std::vector<float> safe = {0.0f, 0.1f, 0.2f};
  const std::vector<float> unsafe = {0.9f, 1.0f};
  const FitData data = FromBlocks(1, safe, unsafe);
  EXPECT_EQ(data.rows(), 5);
  LogisticModel model(1);
  const FitResult result = Fit(&model, data, ReferenceFitOptions("adam"));
  EXPECT_TRUE(std::isnan(result.mle_loss));  // no segments: no exact likelihood
  FitOptions mle = ReferenceFitOptions("adam");
  mle.loss = LossKind::kSegmentLikelihood;
  EXPECT_THROW(Fit(&model, data, mle), InputError);
  LogisticModel wrong(3);
  EXPECT_THROW(Fit(&wrong, data, ReferenceFitOptions("adam")), InputError);
  EXPECT_THROW(Fit(&model, data, ReferenceFitOptions("no-such-solver")), InputError);
}

TEST(FitterTest, MinibatchOnTheModelsThreadsMatchesTheSerialComputation) {
  // 20,000 rows in two blocks; a minibatch drawn across both, scored on two threads.
  Rng rng(4);
  const int dim = 5;
  std::vector<float> safe(12000 * dim), unsafe(8000 * dim);
  for (float& v : safe) v = static_cast<float>(rng.Normal());
  for (float& v : unsafe) v = static_cast<float>(rng.Normal() + 0.5);
  const FitData data = FromBlocks(dim, safe, unsafe);
  MlpModelOptions mlp;
  mlp.hidden_sizes = {16, 16};
  mlp.num_threads = 2;
  MlpModel model(dim, mlp, &rng);
  const FitProblem problem(&model, data, LossKind::kSurrogate, 0.0, 8192);
  std::vector<std::int64_t> samples(5000);
  for (std::int64_t& s : samples) s = static_cast<std::int64_t>(rng.UniformInt(20000));
  std::vector<double> x(problem.NumParameters());
  model.GetParameters(x);
  double objective = 0.0;
  std::vector<double> gradient(x.size());
  ASSERT_TRUE(problem.EvaluateSamples(x.data(), samples, &objective, gradient.data()));

  // The same by hand: gather, logits, the loss in one serial sum, the gradient.
  std::vector<float> rows;
  std::vector<std::uint8_t> labels;
  for (const std::int64_t s : samples) {
    const bool bad = s >= 12000;
    const float* row = bad ? &unsafe[(s - 12000) * dim] : &safe[s * dim];
    rows.insert(rows.end(), row, row + dim);
    labels.push_back(bad ? 1 : 0);
  }
  const int n = static_cast<int>(samples.size());
  std::vector<float> logits(n), dlogits(n);
  model.Logits(rows.data(), n, logits.data());
  const double loss = SurrogateLoss(logits, labels, dlogits);
  std::vector<double> expected(x.size(), 0.0);
  model.AccumulateGradient(rows.data(), n, dlogits.data(), expected.data());
  EXPECT_NEAR(objective, loss / n, 1e-12 * loss / n);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_DOUBLE_EQ(gradient[i], expected[i] / n) << i;
}

TEST(FitterTest, TheReferenceAdamFitSkipsTheFullPassesItIsNotAskedFor) {
  const std::vector<float> safe = {0.0f, 0.1f, 0.2f};
  const std::vector<float> unsafe = {0.9f, 1.0f};
  const FitData data = FromBlocks(1, safe, unsafe);
  LogisticModel model(1);
  FitOptions options = ReferenceFitOptions("adam");
  options.solver_options.max_iterations = 20;
  const FitResult exact = Fit(&model, data, options);
  EXPECT_TRUE(exact.summaries[0].objectives_estimated);  // minibatch estimates at the ends
  EXPECT_TRUE(std::isfinite(exact.summaries[0].final_objective));
  EXPECT_GT(exact.surrogate_loss, 0.0);  // but FitResult's loss is over all the data
  options.evaluate_surrogate_loss = false;
  const FitResult none = Fit(&model, data, options);
  EXPECT_TRUE(none.ok());
  EXPECT_TRUE(std::isnan(none.surrogate_loss));
  EXPECT_TRUE(std::isnan(none.mle_loss));
}

TEST(ClassifyTest, RatesAgainstTheTrueCost) {
  const std::vector<std::uint8_t> c_hat = {1, 1, 0, 0, 1};
  const std::vector<double> cost = {1, 0, 0, 1, 1};
  const ClassificationMetrics m = Classify(c_hat, cost);
  EXPECT_EQ(m.states, 5);
  EXPECT_DOUBLE_EQ(m.accuracy, 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(m.false_positive_rate, 1.0 / 2.0);
  EXPECT_DOUBLE_EQ(m.false_negative_rate, 1.0 / 3.0);
}

}  // namespace
}  // namespace rlsf::cost_learning
