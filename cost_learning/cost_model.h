#pragma once
// Classifiers of state safety. A model maps features x (what FeatureSpec extracts from a step) to
// a logit f(x), with p_safe(x) = sigmoid(-f(x)); its parameters are one flat vector with an
// analytic gradient, so that any solver backend can fit it (cost_learning/fitter.h).
//
// Kinds: logistic (f = w'x + b on raw features), tabular (one logit per distinct feature row, for
// finite state spaces), mlp (core/mlp.h, float, batched), ensemble (members of one kind; p_safe is
// their mean, the inferred cost their majority vote).

#include <cstddef>
#include <functional>
#include <iosfwd>
#include <memory>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "core/mlp.h"
#include "core/random.h"

namespace rlsf::cost_learning {

class CostModel {
 public:
  virtual ~CostModel() = default;
  virtual std::string kind() const = 0;
  virtual std::string Describe() const = 0;
  virtual int input_dim() const = 0;
  virtual int num_parameters() const = 0;
  virtual void GetParameters(std::span<double> parameters) const = 0;
  virtual void SetParameters(std::span<const double> parameters) = 0;

  // logits (n) of features (n x input_dim, row-major). Not thread-safe: models keep workspaces.
  virtual void Logits(const float* features, int n, float* logits) = 0;
  // After Logits(features, n, ...) with unchanged parameters: adds the gradient of
  // sum_i dlogits[i] * f(x_i) with respect to the parameters to `gradient` (num_parameters()).
  virtual void AccumulateGradient(const float* features, int n, const float* dlogits,
                                  double* gradient) = 0;

  // Calls fn(begin, end) on contiguous parts of [0, n) that cover it once, on the model's own
  // threads where it has them (serially otherwise), for work beside Logits and
  // AccumulateGradient (never during them).
  virtual void ParallelFor(std::size_t n, const std::function<void(std::size_t, std::size_t)>& fn) {
    if (n > 0) fn(0, n);
  }

  virtual std::unique_ptr<CostModel> Clone() const = 0;
  // Binary form: a kind tag then the model's own data. ReadCostModel restores any kind.
  virtual void Write(std::ostream& out) const = 0;
};

std::unique_ptr<CostModel> ReadCostModel(std::istream& in);

class LogisticModel : public CostModel {
 public:
  explicit LogisticModel(int input_dim);
  std::string kind() const override { return "logistic"; }
  std::string Describe() const override;
  int input_dim() const override { return input_dim_; }
  int num_parameters() const override { return input_dim_ + 1; }
  void GetParameters(std::span<double> parameters) const override;
  void SetParameters(std::span<const double> parameters) override;
  void Logits(const float* features, int n, float* logits) override;
  void AccumulateGradient(const float* features, int n, const float* dlogits,
                          double* gradient) override;
  std::unique_ptr<CostModel> Clone() const override;
  void Write(std::ostream& out) const override;
  static std::unique_ptr<LogisticModel> Read(std::istream& in);

 private:
  int input_dim_;
  std::vector<double> weights_;  // (input_dim), then the bias
};

// One logit per distinct feature row (bitwise equal floats). Rows are registered from the data
// before fitting; a row never registered gets logit 0 (p_safe = 1/2) and no gradient.
class TabularModel : public CostModel {
 public:
  explicit TabularModel(int input_dim);
  // Registers every distinct row of features (n x input_dim); returns how many are known now.
  int RegisterRows(const float* features, std::int64_t n);
  int num_states() const { return static_cast<int>(logits_.size()); }
  // The index of a row, or -1 when it was never registered.
  int StateIndex(const float* row) const;

  std::string kind() const override { return "tabular"; }
  std::string Describe() const override;
  int input_dim() const override { return input_dim_; }
  int num_parameters() const override { return num_states(); }
  void GetParameters(std::span<double> parameters) const override;
  void SetParameters(std::span<const double> parameters) override;
  void Logits(const float* features, int n, float* logits) override;
  void AccumulateGradient(const float* features, int n, const float* dlogits,
                          double* gradient) override;
  std::unique_ptr<CostModel> Clone() const override;
  void Write(std::ostream& out) const override;
  static std::unique_ptr<TabularModel> Read(std::istream& in);

 private:
  std::string Key(const float* row) const;
  int input_dim_;
  std::unordered_map<std::string, int> index_;
  std::vector<std::vector<float>> rows_;  // registration order
  std::vector<double> logits_;
};

struct MlpModelOptions {
  std::vector<int> hidden_sizes = {64, 64};  // the reference: 2 x 64
  Activation activation = Activation::kRelu;
  MlpInitOptions init;  // Xavier-uniform, bias 0.01
  int num_threads = 0;  // 0: the machine's cores
};

class MlpModel : public CostModel {
 public:
  MlpModel(int input_dim, const MlpModelOptions& options, Rng* rng);
  explicit MlpModel(Mlp network, int num_threads = 0);
  const Mlp& network() const { return network_; }

  std::string kind() const override { return "mlp"; }
  std::string Describe() const override { return "mlp " + network_.Describe(); }
  int input_dim() const override { return network_.input_size(); }
  int num_parameters() const override { return static_cast<int>(network_.num_parameters()); }
  void GetParameters(std::span<double> parameters) const override;
  void SetParameters(std::span<const double> parameters) override;
  void Logits(const float* features, int n, float* logits) override;
  void AccumulateGradient(const float* features, int n, const float* dlogits,
                          double* gradient) override;
  void ParallelFor(std::size_t n,
                   const std::function<void(std::size_t, std::size_t)>& fn) override {
    workspace_.ParallelFor(n, fn);
  }
  std::unique_ptr<CostModel> Clone() const override;
  void Write(std::ostream& out) const override;
  static std::unique_ptr<MlpModel> Read(std::istream& in);

 private:
  Mlp network_;
  int num_threads_;
  MlpWorkspace workspace_;
  std::vector<float> gradient_;  // (num_parameters) scratch
};

// Members of one kind with their own parameters. As a CostModel its parameters are the members'
// concatenated and its logit the mean of theirs; the fitter fits each member on its own.
class EnsembleModel : public CostModel {
 public:
  explicit EnsembleModel(std::vector<std::unique_ptr<CostModel>> members);
  int size() const { return static_cast<int>(members_.size()); }
  CostModel& member(int k) { return *members_[k]; }
  const CostModel& member(int k) const { return *members_[k]; }

  std::string kind() const override { return "ensemble"; }
  std::string Describe() const override;
  int input_dim() const override { return members_.front()->input_dim(); }
  int num_parameters() const override;
  void GetParameters(std::span<double> parameters) const override;
  void SetParameters(std::span<const double> parameters) override;
  void Logits(const float* features, int n, float* logits) override;
  void AccumulateGradient(const float* features, int n, const float* dlogits,
                          double* gradient) override;
  std::unique_ptr<CostModel> Clone() const override;
  void Write(std::ostream& out) const override;
  static std::unique_ptr<EnsembleModel> Read(std::istream& in);

 private:
  std::vector<std::unique_ptr<CostModel>> members_;
  std::vector<float> scratch_;
};

// What the learner uses: p_safe and the inferred cost c_hat = 1[p_safe < threshold] (an ensemble
// votes by majority), or the soft cost 1 - p_safe. Chunked so any number of rows can be scored.
struct CostPrediction {
  std::vector<float> p_safe;
  std::vector<std::uint8_t> c_hat;
};
CostPrediction Predict(CostModel& model, std::span<const float> features, double threshold = 0.5);

}  // namespace rlsf::cost_learning
