#include "cost_learning/cost_model.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <numeric>
#include <sstream>

#include "core/error.h"
#include "core/serialize.h"
#include "cost_learning/fitter.h"
#include "cost_learning/model_file.h"
#include "tests/testing/gradient_check.h"

namespace rlsf::cost_learning {
namespace {

// Feedback with segments of mixed lengths and labels over `dim` continuous features.
FeedbackSet RandomFeedback(int dim, int segments, std::uint64_t seed) {
  Rng rng(seed);
  FeedbackSet set(dim);
  for (int s = 0; s < segments; ++s) {
    const int length = 1 + static_cast<int>(rng.UniformInt(5));
    std::vector<float> features(static_cast<std::size_t>(length) * dim);
    for (float& x : features) x = static_cast<float>(rng.Normal());
    set.AddSegment(features, rng.Bernoulli(0.4));
  }
  return set;
}

std::unique_ptr<CostModel> MakeModel(const std::string& kind, int dim, const FeedbackSet& data) {
  Rng rng(11);
  if (kind == "logistic") return std::make_unique<LogisticModel>(dim);
  if (kind == "tabular") {
    auto model = std::make_unique<TabularModel>(dim);
    model->RegisterRows(data.features().data(), data.rows());
    return model;
  }
  MlpModelOptions options;
  options.hidden_sizes = {8, 8};
  options.activation = kind == "mlp_tanh" ? Activation::kTanh : Activation::kRelu;
  options.num_threads = 1;
  if (kind == "ensemble") {
    std::vector<std::unique_ptr<CostModel>> members;
    members.push_back(std::make_unique<MlpModel>(dim, options, &rng));
    members.push_back(std::make_unique<LogisticModel>(dim));
    return std::make_unique<EnsembleModel>(std::move(members));
  }
  return std::make_unique<MlpModel>(dim, options, &rng);
}

class ModelLossTest : public ::testing::TestWithParam<std::tuple<std::string, LossKind>> {};

TEST_P(ModelLossTest, GradientMatchesFiniteDifferences) {
  const auto& [kind, loss] = GetParam();
  const int dim = 3;
  const FeedbackSet data = RandomFeedback(dim, 12, 5);
  std::unique_ptr<CostModel> model = MakeModel(kind, dim, data);
  const FitData fit_data = FromFeedback(data);
  const FitProblem problem(model.get(), fit_data, loss, /*l2=*/0.01, /*chunk_rows=*/7);
  const int n = problem.NumParameters();
  Rng rng(8);
  Eigen::VectorXd x(n);
  model->GetParameters(std::span<double>(x.data(), n));
  for (int i = 0; i < n; ++i) x[i] += 0.3 * rng.Normal();  // away from the initialisation
  Eigen::VectorXd analytic(n);
  double objective = 0.0;
  ASSERT_TRUE(problem.Evaluate(x.data(), &objective, analytic.data()));
  const Eigen::VectorXd numeric = testing::NumericalGradient(
      [&problem](const Eigen::VectorXd& y) {
        double value = 0.0;
        problem.Evaluate(y.data(), &value, nullptr);
        return value;
      },
      x, 1e-3);
  // The network computes in float: a float-sized tolerance.
  EXPECT_LT(testing::RelativeMaxError(analytic, numeric), 2e-3) << kind;
  EXPECT_GT(analytic.norm(), 1e-3);
  EXPECT_NE(analytic, numeric);  // two computations, not one compared with itself
}

INSTANTIATE_TEST_SUITE_P(
    AllModelsAllLosses, ModelLossTest,
    ::testing::Combine(::testing::Values("logistic", "tabular", "mlp_relu", "mlp_tanh", "ensemble"),
                       ::testing::Values(LossKind::kSurrogate, LossKind::kSegmentLikelihood)),
    [](const auto& test_info) {
      return std::get<0>(test_info.param) + "_" + LossName(std::get<1>(test_info.param));
    });

TEST(CostModelTest, MinibatchGradientOverEverySampleEqualsTheFullOne) {
  const FeedbackSet data = RandomFeedback(2, 10, 6);
  LogisticModel model(2);
  const FitData fit_data = FromFeedback(data);
  for (const LossKind loss : {LossKind::kSurrogate, LossKind::kSegmentLikelihood}) {
    const FitProblem problem(&model, fit_data, loss, 0.0, 4);
    std::vector<std::int64_t> all(static_cast<std::size_t>(problem.NumSamples()));
    std::iota(all.begin(), all.end(), 0);
    Eigen::VectorXd x = Eigen::VectorXd::Constant(3, 0.2), g_full(3), g_batch(3);
    double full = 0.0, batch = 0.0;
    problem.Evaluate(x.data(), &full, g_full.data());
    problem.EvaluateSamples(x.data(), all, &batch, g_batch.data());
    EXPECT_NEAR(batch, full, 1e-9);
    EXPECT_LT((g_batch - g_full).norm(), 1e-9);
  }
}

TEST(CostModelTest, SerialisationRoundTripForEveryKind) {
  const FeedbackSet data = RandomFeedback(3, 6, 7);
  for (const std::string kind : {"logistic", "tabular", "mlp_relu", "ensemble"}) {
    SCOPED_TRACE(kind);
    std::unique_ptr<CostModel> model = MakeModel(kind, 3, data);
    std::vector<double> parameters(model->num_parameters());
    Rng rng(2);
    for (double& p : parameters) p = rng.Normal();
    model->SetParameters(parameters);
    std::stringstream stream;
    model->Write(stream);
    std::unique_ptr<CostModel> back = ReadCostModel(stream);
    EXPECT_EQ(back->kind(), model->kind());
    std::vector<float> a(data.rows()), b(data.rows());
    model->Logits(data.features().data(), static_cast<int>(data.rows()), a.data());
    back->Logits(data.features().data(), static_cast<int>(data.rows()), b.data());
    EXPECT_EQ(a, b);
  }
}

TEST(CostModelTest, CorruptStreamIsAnInputError) {
  LogisticModel model(4);
  std::stringstream stream;
  model.Write(stream);
  std::string bytes = stream.str();
  std::stringstream truncated(bytes.substr(0, bytes.size() - 5));
  EXPECT_THROW(ReadCostModel(truncated), InputError);
  std::stringstream unknown("\x05\0\0\0\0\0\0\0nope!" + std::string(20, '\0'));
  EXPECT_THROW(ReadCostModel(unknown), InputError);
}

// A model file proves its integrity: every byte of a small file (an MLP and a logistic model,
// feature indices, extra features, threshold) flipped in turn is refused with an error naming the
// file, as is the file cut short; the file itself still loads, with the same predictions.
TEST(CostModelTest, AFlippedByteAnywhereInAModelFileIsRefused) {
  const FeedbackSet data = RandomFeedback(3, 6, 7);
  const std::string path =
      ::testing::TempDir() + "rlsf_flipped_model_" + std::to_string(::getpid()) + ".bin";
  for (const std::string kind : {"mlp_relu", "logistic"}) {
    SCOPED_TRACE(kind);
    SavedCostModel saved;
    saved.model = MakeModel(kind, 3, data);
    saved.features.indices = {0, 2, 1};
    saved.features.extra_features = {"speed"};
    saved.threshold = 0.4;
    SaveCostModel(saved, path);
    std::ifstream in(path, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_GT(bytes.size(), 64u);
    int accepted = 0;
    for (std::size_t i = 0; i <= bytes.size(); ++i) {
      std::string damaged = bytes;
      if (i < bytes.size()) {
        damaged[i] = static_cast<char>(damaged[i] ^ 0x10);
      } else {
        damaged.resize(bytes.size() - 3);  // cut short
      }
      std::ofstream(path, std::ios::binary | std::ios::trunc) << damaged;
      try {
        LoadCostModel(path);
        ++accepted;
        ADD_FAILURE() << "byte " << i << " of " << bytes.size() << " changed: accepted";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
      }
      if (accepted > 3) break;
    }
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
    const SavedCostModel back = LoadCostModel(path);
    EXPECT_EQ(back.features.indices, saved.features.indices);
    EXPECT_EQ(back.threshold, saved.threshold);
    std::vector<float> a(data.rows()), b(data.rows());
    saved.model->Logits(data.features().data(), static_cast<int>(data.rows()), a.data());
    back.model->Logits(data.features().data(), static_cast<int>(data.rows()), b.data());
    EXPECT_EQ(a, b);
  }
  std::remove(path.c_str());
}

// Regressions of the model-file fuzz target: a corrupt size or dimension is an InputError, found
// without allocating what it claims; an ensemble whose members disagree on their input is refused
// (it was a failed internal check, which aborts).
TEST(CostModelTest, CorruptSizesAndMismatchedMembersAreInputErrors) {
  {  // A logistic model claiming 2^31 - 1 inputs, with 3 weights.
    std::stringstream stream;
    BinaryWriter writer(stream);
    writer.Tag("logistic");
    writer.Pod<std::int32_t>(0x7fffffff);
    writer.Vector(std::vector<double>{1.0, 2.0, 3.0});
    EXPECT_THROW(ReadCostModel(stream), InputError);
  }
  {  // An MLP claiming two 16384-wide layers (about 2.7e8 parameters, 1 GiB) in a few bytes: the
     // error comes before the memory is taken (the peak resident size grows by far less).
    std::stringstream stream;
    BinaryWriter writer(stream);
    writer.Tag("mlp");
    stream.write("RLSFMLP", 8);  // Mlp's format tag, with its NUL
    const std::uint32_t head[] = {1, 0, 3, 16384, 16384, 1};
    stream.write(reinterpret_cast<const char*>(head), sizeof(head));
    const std::uint64_t count = 16384ull * 16384 + 16384 + 16384 + 1;
    stream.write(reinterpret_cast<const char*>(&count), sizeof(count));
    stream.write("\0\0\0\0\0\0\0\0", 8);
    rusage before{}, after{};
    getrusage(RUSAGE_SELF, &before);
    EXPECT_THROW(ReadCostModel(stream), InputError);
    getrusage(RUSAGE_SELF, &after);
    EXPECT_LT(after.ru_maxrss - before.ru_maxrss, 256 * 1024) << "KiB";
  }
  {  // An ensemble of a 3-input and a 4-input member.
    std::stringstream a, b;
    LogisticModel(3).Write(a);
    LogisticModel(4).Write(b);
    std::stringstream stream;
    BinaryWriter writer(stream);
    writer.Tag("ensemble");
    writer.Pod<std::int32_t>(2);
    stream << a.str() << b.str();
    try {
      ReadCostModel(stream);
      FAIL() << "no error";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("member input_dim"), std::string::npos) << e.what();
    }
  }
}

TEST(CostModelTest, TabularKnowsItsRowsAndLeavesOthersAtOneHalf) {
  TabularModel model(2);
  const std::vector<float> rows = {0, 0, 1, 0, 0, 0, 1, 1};
  EXPECT_EQ(model.RegisterRows(rows.data(), 4), 3);  // (0,0) twice
  EXPECT_EQ(model.StateIndex(rows.data() + 4), 0);
  const std::vector<double> logits = {2.0, -1.0, 0.5};
  model.SetParameters(logits);
  const std::vector<float> query = {1, 0, 5, 5};
  std::vector<float> out(2);
  model.Logits(query.data(), 2, out.data());
  EXPECT_EQ(out[0], -1.0f);
  EXPECT_EQ(out[1], 0.0f);  // never registered: p_safe = 1/2
}

TEST(CostModelTest, PredictThresholdsAndEnsembleVotes) {
  std::vector<std::unique_ptr<CostModel>> members;
  for (const double bias : {-3.0, 1.0, 2.0}) {
    auto m = std::make_unique<LogisticModel>(1);
    const std::vector<double> w = {0.0, bias};
    m->SetParameters(w);
    members.push_back(std::move(m));
  }
  EnsembleModel ensemble(std::move(members));
  const std::vector<float> x = {0.0f};
  const CostPrediction prediction = Predict(ensemble, x);
  // Members' p_safe: 0.953, 0.269, 0.119: two of three call it unsafe.
  EXPECT_EQ(prediction.c_hat[0], 1);
  EXPECT_NEAR(prediction.p_safe[0], (0.95257 + 0.26894 + 0.11920) / 3.0, 1e-4);
  LogisticModel single(1);
  const std::vector<double> w = {0.0, -0.1};  // p_safe = sigmoid(0.1) = 0.525
  single.SetParameters(w);
  EXPECT_EQ(Predict(single, x, 0.5).c_hat[0], 0);
  EXPECT_EQ(Predict(single, x, 0.6).c_hat[0], 1);  // threshold tau configurable
}

}  // namespace
}  // namespace rlsf::cost_learning
