#include "policy/normalizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "core/random.h"

namespace rlsf::policy {
namespace {

TEST(RunningNormalizer, ChanMergeEqualsTheTwoPassStatistics) {
  RunningNormalizer normalizer(2, NormalizerOptions());
  Rng rng(3);
  std::vector<double> all;
  for (const int count : {1, 7, 3, 50, 2}) {
    std::vector<double> rows(count * 2);
    for (int i = 0; i < count; ++i) {
      rows[2 * i] = 5.0 + 2.0 * rng.Normal();
      rows[2 * i + 1] = -1.0 + 0.1 * rng.Normal();
    }
    normalizer.Update(rows.data(), count);
    all.insert(all.end(), rows.begin(), rows.end());
  }
  const int n = static_cast<int>(all.size() / 2);
  EXPECT_EQ(normalizer.count(), n);
  for (int j = 0; j < 2; ++j) {
    double mean = 0.0, squares = 0.0;
    for (int i = 0; i < n; ++i) mean += all[2 * i + j] / n;
    for (int i = 0; i < n; ++i) squares += (all[2 * i + j] - mean) * (all[2 * i + j] - mean);
    EXPECT_NEAR(normalizer.mean()[j], mean, 1e-12);
    EXPECT_NEAR(normalizer.variance(j), squares / n, 1e-12);
  }
  // Normalised values: (x - mean) / sqrt(var + eps).
  const double x[2] = {7.0, -1.05};
  float out[2];
  normalizer.Normalize(x, 1, out);
  EXPECT_NEAR(out[0], (7.0 - normalizer.mean()[0]) / std::sqrt(normalizer.variance(0) + 1e-8),
              1e-5);
}

TEST(RunningNormalizer, ClipsFreezesAndStartsAsTheIdentity) {
  NormalizerOptions options;
  options.clip = 3.0;
  RunningNormalizer normalizer(1, options);
  const double start[2] = {0.5, 7.0};
  float out[2];
  normalizer.Normalize(start, 2, out);
  EXPECT_FLOAT_EQ(out[0], 0.5f);  // identity before any data
  EXPECT_FLOAT_EQ(out[1], 3.0f);  // then clipped
  const double rows[4] = {1.0, 2.0, 3.0, 4.0};
  normalizer.Update(rows, 4);
  normalizer.set_frozen(true);
  const double more[1] = {100.0};
  normalizer.Update(more, 1);
  EXPECT_EQ(normalizer.count(), 4);
  const double far[1] = {-1000.0};
  normalizer.Normalize(far, 1, out);
  EXPECT_FLOAT_EQ(out[0], -3.0f);
  const double bad[1] = {NAN};
  normalizer.set_frozen(false);
  EXPECT_THROW(normalizer.Update(bad, 1), InputError);
}

TEST(RunningNormalizer, WriteReadRoundTrip) {
  RunningNormalizer a(3, NormalizerOptions());
  const double rows[6] = {1, 2, 3, 4, 5, 7};
  a.Update(rows, 2);
  std::stringstream stream;
  a.Write(stream);
  RunningNormalizer b(3, NormalizerOptions());
  b.Read(stream);
  float out_a[6], out_b[6];
  a.Normalize(rows, 2, out_a);
  b.Normalize(rows, 2, out_b);
  for (int k = 0; k < 6; ++k) EXPECT_EQ(out_a[k], out_b[k]);
  RunningNormalizer c(2, NormalizerOptions());
  std::stringstream again;
  a.Write(again);
  EXPECT_THROW(c.Read(again), InputError);
}

}  // namespace
}  // namespace rlsf::policy
