#include "core/random.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <vector>

namespace rlsf {
namespace {

TEST(RngTest, SameSeedSameStreamDifferentSeedDifferentStream) {
  Rng a(42), b(42), c(43);
  bool any_difference = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.Next();
    EXPECT_EQ(x, b.Next());
    any_difference |= x != c.Next();
  }
  EXPECT_TRUE(any_difference);
}

TEST(RngTest, KnownFirstDrawsPinThePortableStream) {
  // The generator is our own so that every platform draws the same numbers: pin two values so a
  // change to it (which would change every run's results) cannot go unnoticed.
  Rng rng(0);
  EXPECT_EQ(rng.Next(), 5987356902031041503ULL);
  EXPECT_EQ(rng.Next(), 7051070477665621255ULL);
  Rng normal(0);
  EXPECT_DOUBLE_EQ(normal.Normal(), -0.65426512664059489);
}

TEST(RngTest, NamedStreamsAreIndependent) {
  EXPECT_NE(DeriveSeed(1, "env", 0), DeriveSeed(1, "env", 1));
  EXPECT_NE(DeriveSeed(1, "env", 0), DeriveSeed(1, "policy", 0));
  EXPECT_NE(DeriveSeed(1, "env", 0), DeriveSeed(2, "env", 0));
  EXPECT_EQ(DeriveSeed(7, "env", 3), DeriveSeed(7, "env", 3));
  Rng a(1, "env", 0), b(1, "env", 0);
  EXPECT_EQ(a.Next(), b.Next());
}

TEST(RngTest, UniformMomentsAndRange) {
  Rng rng(5);
  const int n = 200000;
  double sum = 0.0, sum_sq = 0.0;
  for (int i = 0; i < n; ++i) {
    const double u = rng.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum_sq += u * u;
  }
  const double mean = sum / n;
  const double variance = sum_sq / n - mean * mean;
  // Standard error of the mean: sqrt(1/12 / n) ~ 6.5e-4; 5 sigma.
  EXPECT_NEAR(mean, 0.5, 3.3e-3);
  EXPECT_NEAR(variance, 1.0 / 12.0, 2e-3);
}

TEST(RngTest, NormalMoments) {
  Rng rng(6);
  const int n = 200000;
  double sum = 0.0, sum_sq = 0.0, sum_4 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = rng.Normal();
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sum_sq += z * z;
    sum_4 += z * z * z * z;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.012);     // 5 standard errors
  EXPECT_NEAR(sum_sq / n, 1.0, 0.017);  // var(z^2) = 2
  EXPECT_NEAR(sum_4 / n, 3.0, 0.15);    // kurtosis of the normal
}

TEST(RngTest, UniformIntIsUnbiasedAndInRange) {
  Rng rng(7);
  std::vector<int> counts(6, 0);
  const int n = 60000;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t k = rng.UniformInt(6);
    ASSERT_LT(k, 6u);
    ++counts[k];
  }
  for (const int count : counts) EXPECT_NEAR(count, n / 6, 5 * std::sqrt(n / 6.0));
  EXPECT_EQ(rng.UniformInt(1), 0u);
}

TEST(RngTest, StateRoundTripResumesExactly) {
  Rng rng(9);
  for (int i = 0; i < 10; ++i) rng.Next();
  const Rng::State saved = rng.state();
  const double expected = rng.Normal();
  Rng resumed(123);
  resumed.set_state(saved);
  EXPECT_EQ(resumed.Normal(), expected);
}

}  // namespace
}  // namespace rlsf
