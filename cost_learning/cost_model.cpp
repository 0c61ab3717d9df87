#include "cost_learning/cost_model.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <ostream>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {
namespace {

constexpr int kChunkRows = 8192;  // rows scored at once by Predict

}  // namespace

// ---- logistic -------------------------------------------------------------------------------

LogisticModel::LogisticModel(int input_dim)
    : input_dim_(input_dim), weights_(static_cast<std::size_t>(input_dim) + 1, 0.0) {
  if (input_dim < 1)
    throw InputError("logistic model input_dim", std::to_string(input_dim), ">= 1");
}

std::string LogisticModel::Describe() const { return fmt::format("logistic {}-1", input_dim_); }

void LogisticModel::GetParameters(std::span<double> parameters) const {
  RLSF_CHECK(parameters.size() == weights_.size());
  std::copy(weights_.begin(), weights_.end(), parameters.begin());
}

void LogisticModel::SetParameters(std::span<const double> parameters) {
  RLSF_CHECK(parameters.size() == weights_.size());
  std::copy(parameters.begin(), parameters.end(), weights_.begin());
}

void LogisticModel::Logits(const float* features, int n, float* logits) {
  for (int i = 0; i < n; ++i) {
    const float* x = features + static_cast<std::size_t>(i) * input_dim_;
    double z = weights_[input_dim_];
    for (int j = 0; j < input_dim_; ++j) z += weights_[j] * x[j];
    logits[i] = static_cast<float>(z);
  }
}

void LogisticModel::AccumulateGradient(const float* features, int n, const float* dlogits,
                                       double* gradient) {
  for (int i = 0; i < n; ++i) {
    const float* x = features + static_cast<std::size_t>(i) * input_dim_;
    const double d = dlogits[i];
    for (int j = 0; j < input_dim_; ++j) gradient[j] += d * x[j];
    gradient[input_dim_] += d;
  }
}

std::unique_ptr<CostModel> LogisticModel::Clone() const {
  return std::make_unique<LogisticModel>(*this);
}

void LogisticModel::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("logistic");
  writer.Pod<std::int32_t>(input_dim_);
  writer.Vector(weights_);
}

std::unique_ptr<LogisticModel> LogisticModel::Read(std::istream& in) {
  BinaryReader reader(in, "logistic cost model");
  reader.ExpectTag("logistic");
  const auto dim = reader.Pod<std::int32_t>("input_dim");
  if (dim < 1) reader.Corrupt("input_dim", std::to_string(dim));
  // The weights before the model: a corrupt input_dim must not size an allocation.
  const std::vector<double> weights = reader.Vector<double>("weights");
  if (weights.size() != static_cast<std::size_t>(dim) + 1) {
    reader.Corrupt("weights", std::to_string(weights.size()) + " values");
  }
  auto model = std::make_unique<LogisticModel>(dim);
  model->SetParameters(weights);
  return model;
}

// ---- tabular --------------------------------------------------------------------------------

TabularModel::TabularModel(int input_dim) : input_dim_(input_dim) {
  if (input_dim < 1) throw InputError("tabular model input_dim", std::to_string(input_dim), ">= 1");
}

std::string TabularModel::Key(const float* row) const {
  return std::string(reinterpret_cast<const char*>(row), sizeof(float) * input_dim_);
}

int TabularModel::RegisterRows(const float* features, std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    const float* row = features + i * input_dim_;
    if (index_.emplace(Key(row), num_states()).second) {
      rows_.emplace_back(row, row + input_dim_);
      logits_.push_back(0.0);
    }
  }
  return num_states();
}

int TabularModel::StateIndex(const float* row) const {
  const auto found = index_.find(Key(row));
  return found == index_.end() ? -1 : found->second;
}

std::string TabularModel::Describe() const {
  return fmt::format("tabular {} states of {} features", num_states(), input_dim_);
}

void TabularModel::GetParameters(std::span<double> parameters) const {
  RLSF_CHECK(parameters.size() == logits_.size());
  std::copy(logits_.begin(), logits_.end(), parameters.begin());
}

void TabularModel::SetParameters(std::span<const double> parameters) {
  RLSF_CHECK(parameters.size() == logits_.size());
  std::copy(parameters.begin(), parameters.end(), logits_.begin());
}

void TabularModel::Logits(const float* features, int n, float* logits) {
  for (int i = 0; i < n; ++i) {
    const int s = StateIndex(features + static_cast<std::size_t>(i) * input_dim_);
    logits[i] = s < 0 ? 0.0f : static_cast<float>(logits_[s]);
  }
}

void TabularModel::AccumulateGradient(const float* features, int n, const float* dlogits,
                                      double* gradient) {
  for (int i = 0; i < n; ++i) {
    const int s = StateIndex(features + static_cast<std::size_t>(i) * input_dim_);
    if (s >= 0) gradient[s] += dlogits[i];
  }
}

std::unique_ptr<CostModel> TabularModel::Clone() const {
  return std::make_unique<TabularModel>(*this);
}

void TabularModel::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("tabular");
  writer.Pod<std::int32_t>(input_dim_);
  writer.Pod<std::int64_t>(num_states());
  for (const std::vector<float>& row : rows_) writer.Vector(row);
  writer.Vector(logits_);
}

std::unique_ptr<TabularModel> TabularModel::Read(std::istream& in) {
  BinaryReader reader(in, "tabular cost model");
  reader.ExpectTag("tabular");
  const auto dim = reader.Pod<std::int32_t>("input_dim");
  if (dim < 1) reader.Corrupt("input_dim", std::to_string(dim));
  auto model = std::make_unique<TabularModel>(dim);
  const auto states = reader.Pod<std::int64_t>("states");
  if (states < 0) reader.Corrupt("states", std::to_string(states));
  for (std::int64_t s = 0; s < states; ++s) {
    const std::vector<float> row = reader.Vector<float>("row");
    if (row.size() != static_cast<std::size_t>(dim)) reader.Corrupt("row", "wrong width");
    model->RegisterRows(row.data(), 1);
  }
  const std::vector<double> logits = reader.Vector<double>("logits");
  if (static_cast<std::int64_t>(logits.size()) != model->num_states()) {
    reader.Corrupt("logits", std::to_string(logits.size()) + " values");
  }
  model->SetParameters(logits);
  return model;
}

// ---- mlp ------------------------------------------------------------------------------------

namespace {

MlpWorkspace MakeWorkspace(int num_threads) {
  MlpWorkspace::Options options;
  options.num_threads = num_threads;
  return MlpWorkspace(options);
}

}  // namespace

MlpModel::MlpModel(int input_dim, const MlpModelOptions& options, Rng* rng)
    : network_(MlpSpec{input_dim, options.hidden_sizes, 1, options.activation}),
      num_threads_(options.num_threads),
      workspace_(MakeWorkspace(options.num_threads)),
      gradient_(network_.num_parameters()) {
  network_.Initialize(options.init, rng);
}

MlpModel::MlpModel(Mlp network, int num_threads)
    : network_(std::move(network)),
      num_threads_(num_threads),
      workspace_(MakeWorkspace(num_threads)),
      gradient_(network_.num_parameters()) {
  if (network_.output_size() != 1) {
    throw InputError("mlp cost model output size", std::to_string(network_.output_size()), "1");
  }
}

void MlpModel::GetParameters(std::span<double> parameters) const {
  network_.GetParameters(parameters);
}

void MlpModel::SetParameters(std::span<const double> parameters) {
  network_.SetParameters(parameters);
}

void MlpModel::Logits(const float* features, int n, float* logits) {
  network_.Forward(features, n, &workspace_, logits);
}

void MlpModel::AccumulateGradient(const float* features, int n, const float* dlogits,
                                  double* gradient) {
  network_.Backward(features, dlogits, n, &workspace_, gradient_.data(), GradientMode::kOverwrite);
  for (std::size_t i = 0; i < gradient_.size(); ++i) gradient[i] += gradient_[i];
}

std::unique_ptr<CostModel> MlpModel::Clone() const {
  return std::make_unique<MlpModel>(network_, num_threads_);
}

void MlpModel::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("mlp");
  network_.Write(out);
}

std::unique_ptr<MlpModel> MlpModel::Read(std::istream& in) {
  BinaryReader(in, "mlp cost model").ExpectTag("mlp");
  return std::make_unique<MlpModel>(Mlp::Read(in));
}

// ---- ensemble -------------------------------------------------------------------------------

EnsembleModel::EnsembleModel(std::vector<std::unique_ptr<CostModel>> members)
    : members_(std::move(members)) {
  if (members_.empty()) throw InputError("ensemble size", "0", ">= 1 member");
  for (const auto& member : members_) {
    RLSF_CHECK(member->input_dim() == members_.front()->input_dim());
  }
}

std::string EnsembleModel::Describe() const {
  return fmt::format("ensemble of {} x {}", members_.size(), members_.front()->Describe());
}

int EnsembleModel::num_parameters() const {
  int total = 0;
  for (const auto& member : members_) total += member->num_parameters();
  return total;
}

void EnsembleModel::GetParameters(std::span<double> parameters) const {
  std::size_t offset = 0;
  for (const auto& member : members_) {
    member->GetParameters(parameters.subspan(offset, member->num_parameters()));
    offset += member->num_parameters();
  }
}

void EnsembleModel::SetParameters(std::span<const double> parameters) {
  std::size_t offset = 0;
  for (const auto& member : members_) {
    member->SetParameters(parameters.subspan(offset, member->num_parameters()));
    offset += member->num_parameters();
  }
}

void EnsembleModel::Logits(const float* features, int n, float* logits) {
  scratch_.resize(static_cast<std::size_t>(n));
  std::fill(logits, logits + n, 0.0f);
  const float scale = 1.0f / static_cast<float>(members_.size());
  for (const auto& member : members_) {
    member->Logits(features, n, scratch_.data());
    for (int i = 0; i < n; ++i) logits[i] += scale * scratch_[i];
  }
}

void EnsembleModel::AccumulateGradient(const float* features, int n, const float* dlogits,
                                       double* gradient) {
  // d/dtheta_k of sum_i dlogits_i * mean_k f_k(x_i): each member's gradient scaled by 1/K. Each
  // member kept its own forward pass of Logits in its own workspace.
  scratch_.resize(static_cast<std::size_t>(n));
  const float scale = 1.0f / static_cast<float>(members_.size());
  for (int i = 0; i < n; ++i) scratch_[i] = scale * dlogits[i];
  std::size_t offset = 0;
  for (const auto& member : members_) {
    member->AccumulateGradient(features, n, scratch_.data(), gradient + offset);
    offset += member->num_parameters();
  }
}

std::unique_ptr<CostModel> EnsembleModel::Clone() const {
  std::vector<std::unique_ptr<CostModel>> copies;
  for (const auto& member : members_) copies.push_back(member->Clone());
  return std::make_unique<EnsembleModel>(std::move(copies));
}

void EnsembleModel::Write(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("ensemble");
  writer.Pod<std::int32_t>(size());
  for (const auto& member : members_) member->Write(out);
}

std::unique_ptr<EnsembleModel> EnsembleModel::Read(std::istream& in) {
  BinaryReader reader(in, "ensemble cost model");
  reader.ExpectTag("ensemble");
  const auto size = reader.Pod<std::int32_t>("size");
  if (size < 1 || size > 1024) reader.Corrupt("size", std::to_string(size));
  std::vector<std::unique_ptr<CostModel>> members;
  for (int k = 0; k < size; ++k) {
    members.push_back(ReadCostModel(in));
    if (members.back()->input_dim() != members.front()->input_dim()) {
      reader.Corrupt("member input_dim",
                     std::to_string(members.back()->input_dim()) +
                         " (member 1: " + std::to_string(members.front()->input_dim()) + ")");
    }
  }
  return std::make_unique<EnsembleModel>(std::move(members));
}

std::unique_ptr<CostModel> ReadCostModel(std::istream& in) {
  // Every kind's Write starts with its tag: peek at it, then let the kind read from the start.
  const std::streampos start = in.tellg();
  BinaryReader reader(in, "cost model");
  const std::string tag = reader.String("kind", 64);
  in.seekg(start);
  if (tag == "logistic") return LogisticModel::Read(in);
  if (tag == "tabular") return TabularModel::Read(in);
  if (tag == "mlp") return MlpModel::Read(in);
  if (tag == "ensemble") return EnsembleModel::Read(in);
  throw InputError("cost model kind", tag, "one of logistic, tabular, mlp, ensemble");
}

CostPrediction Predict(CostModel& model, std::span<const float> features, double threshold) {
  const int dim = model.input_dim();
  RLSF_CHECK(features.size() % dim == 0);
  const std::int64_t rows = static_cast<std::int64_t>(features.size() / dim);
  CostPrediction prediction;
  prediction.p_safe.resize(rows);
  prediction.c_hat.resize(rows);
  auto* ensemble = dynamic_cast<EnsembleModel*>(&model);
  std::vector<float> logits(std::min<std::int64_t>(rows, kChunkRows));
  std::vector<int> votes;
  for (std::int64_t begin = 0; begin < rows; begin += kChunkRows) {
    const int n = static_cast<int>(std::min<std::int64_t>(kChunkRows, rows - begin));
    const float* x = features.data() + begin * dim;
    if (ensemble == nullptr) {
      model.Logits(x, n, logits.data());
      for (int i = 0; i < n; ++i) {
        const double p = 1.0 / (1.0 + std::exp(static_cast<double>(logits[i])));
        prediction.p_safe[begin + i] = static_cast<float>(p);
        prediction.c_hat[begin + i] = p < threshold ? 1 : 0;
      }
      continue;
    }
    // Ensemble: p_safe is the members' mean, c_hat their majority vote (ties count as unsafe).
    votes.assign(n, 0);
    std::fill(prediction.p_safe.begin() + begin, prediction.p_safe.begin() + begin + n, 0.0f);
    for (int k = 0; k < ensemble->size(); ++k) {
      ensemble->member(k).Logits(x, n, logits.data());
      for (int i = 0; i < n; ++i) {
        const double p = 1.0 / (1.0 + std::exp(static_cast<double>(logits[i])));
        prediction.p_safe[begin + i] += static_cast<float>(p / ensemble->size());
        votes[i] += p < threshold ? 1 : 0;
      }
    }
    for (int i = 0; i < n; ++i) {
      prediction.c_hat[begin + i] = 2 * votes[i] >= ensemble->size() ? 1 : 0;
    }
  }
  return prediction;
}

}  // namespace rlsf::cost_learning
