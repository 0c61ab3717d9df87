#pragma once
// Running observation normalisation: per-dimension mean and variance over every observation
// seen, merged batch by batch with Chan et al.'s parallel form of Welford's update (in double):
//   n = n_a + n_b,  delta = mean_b - mean_a,
//   mean = mean_a + delta n_b / n,  M2 = M2_a + M2_b + delta^2 n_a n_b / n,  var = M2 / n,
// and  x_hat = clip((x - mean) / sqrt(var + epsilon), -clip, clip)  as float for the networks.
// Before the first observation it is the identity (then clipped).
//
// The statistics change only through Update, which the loop calls while collecting; they stay
// frozen during updates (the buffer keeps the normalised observations the policy acted on), and
// set_frozen(true) makes Update a no-op (evaluation runs). Checkpointable.

#include <cstdint>
#include <iosfwd>
#include <span>
#include <vector>

namespace rlsf::policy {

struct NormalizerOptions {
  bool enabled = true;    // false: Normalize only converts to float (no centring, no clipping)
  double clip = 10.0;     // |x_hat| <= clip (SB3's VecNormalize default); 0: no clipping
  double epsilon = 1e-8;  // added to the variance
};

class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  RunningNormalizer(int dim, const NormalizerOptions& options);

  int dim() const { return static_cast<int>(mean_.size()); }
  const NormalizerOptions& options() const { return options_; }
  double count() const { return count_; }
  std::span<const double> mean() const { return mean_; }
  std::span<const double> m2() const { return m2_; }
  double variance(int j) const { return count_ > 0 ? m2_[j] / count_ : 1.0; }
  bool frozen() const { return frozen_; }
  void set_frozen(bool frozen) { frozen_ = frozen; }

  // Adds rows (count x dim) to the statistics (no-op when frozen or disabled). A non-finite
  // value throws InputError naming the observation's row and column.
  void Update(const double* rows, int count);
  // out (count x dim) = normalised rows, with the current statistics.
  void Normalize(const double* rows, int count, float* out) const;

  void Write(std::ostream& out) const;
  void Read(std::istream& in);  // InputError on a corrupt stream or another dimension

 private:
  NormalizerOptions options_;
  double count_ = 0.0;
  std::vector<double> mean_, m2_;
  std::vector<double> batch_mean_, batch_m2_;  // scratch for Update
  bool frozen_ = false;
};

}  // namespace rlsf::policy
