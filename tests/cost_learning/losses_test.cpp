#include "cost_learning/losses.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/error.h"
#include "core/random.h"

namespace rlsf::cost_learning {
namespace {

TEST(LossesTest, SurrogateByHand) {
  // Two rows: f = 0 safe (-log 1/2), f = ln 3 unsafe: p_safe = 1/4, -log(1 - 1/4) = log(4/3).
  const std::vector<float> logits = {0.0f, static_cast<float>(std::log(3.0))};
  const std::vector<std::uint8_t> unsafe = {0, 1};
  std::vector<float> d(2);
  const double loss = SurrogateLoss(logits, unsafe, d);
  EXPECT_NEAR(loss, std::log(2.0) + std::log(4.0 / 3.0), 1e-6);
  EXPECT_NEAR(d[0], 0.5, 1e-7);         // sigmoid(0)
  EXPECT_NEAR(d[1], 0.75 - 1.0, 1e-6);  // sigmoid(ln 3) - 1
}

TEST(LossesTest, SegmentLikelihoodByHand) {
  // Unsafe segment of two states with p_safe = 1/2 each: P(unsafe) = 1 - 1/4 = 3/4.
  const std::vector<float> logits = {0.0f, 0.0f};
  std::vector<float> d(2);
  EXPECT_NEAR(SegmentLikelihoodLoss(logits, true, d), -std::log(0.75), 1e-7);
  // dL/df_i = -sigmoid(f_i) / expm1(S), S = 2 ln 2: -0.5 / 3.
  EXPECT_NEAR(d[0], -0.5 / 3.0, 1e-7);
  // A safe segment: the same as the surrogate, both states safe.
  EXPECT_NEAR(SegmentLikelihoodLoss(logits, false, d), 2.0 * std::log(2.0), 1e-7);
}

TEST(LossesTest, Log1mExpIsAccurateOnBothBranches) {
  for (const double a : {-1e-10, -1e-5, -0.1, -0.69, -0.7, -5.0, -40.0}) {
    const double exact = std::log(-std::expm1(a));  // accurate reference for these a
    EXPECT_NEAR(Log1mExp(a), exact, 1e-12 * std::max(1.0, std::abs(exact))) << a;
  }
  EXPECT_TRUE(std::isfinite(Log1mExp(-1e-300)));
}

TEST(LossesTest, ExactLikelihoodStaysFiniteForLongSegments) {
  for (const float f : {-20.0f, 0.0f, 5.0f}) {
    const std::vector<float> logits(1000, f);
    std::vector<float> d(1000);
    const double loss = SegmentLikelihoodLoss(logits, true, d);
    EXPECT_TRUE(std::isfinite(loss)) << f;
    EXPECT_GE(loss, 0.0);
    for (const float g : d) ASSERT_TRUE(std::isfinite(g));
  }
}

TEST(LossesTest, SurrogateBoundsTheExactLikelihood) {
  Rng rng(3);
  for (int trial = 0; trial < 500; ++trial) {
    const int length = 1 + static_cast<int>(rng.UniformInt(50));
    std::vector<float> logits(length);
    for (float& f : logits) f = static_cast<float>(rng.Normal() * 4.0);
    const bool unsafe = rng.Bernoulli(0.5);
    const double sur = SurrogateLoss(logits, unsafe);
    const double mle = SegmentLikelihoodLoss(logits, unsafe);
    EXPECT_GE(sur, mle - 1e-9 * std::abs(mle)) << "trial " << trial;
    if (!unsafe || length == 1) {
      EXPECT_NEAR(sur, mle, 1e-9 * std::max(1.0, sur));
    }
  }
}

TEST(LossesTest, GradientsMatchFiniteDifferences) {
  Rng rng(4);
  for (const bool unsafe : {false, true}) {
    std::vector<float> logits(6);
    for (float& f : logits) f = static_cast<float>(rng.Normal());
    std::vector<float> d(6);
    SegmentLikelihoodLoss(logits, unsafe, d);
    for (int i = 0; i < 6; ++i) {
      std::vector<float> up = logits, down = logits;
      const float h = 1e-2f;
      up[i] += h;
      down[i] -= h;
      const double numeric =
          (SegmentLikelihoodLoss(up, unsafe) - SegmentLikelihoodLoss(down, unsafe)) / (2 * h);
      EXPECT_NEAR(d[i], numeric, 2e-4) << unsafe << " " << i;
      EXPECT_NE(d[i], 0.0f);
    }
  }
}

// The safety prior (per-step credit): an unsafe segment's states pay w * softplus(f) on top of
// the likelihood; a safe segment is unchanged; the gradient matches finite differences.
TEST(LossesTest, TheSafetyPriorAddsPseudoObservationsOfSafety) {
  const std::vector<float> logits = {0.0f, 0.0f};
  std::vector<float> d(2);
  EXPECT_NEAR(SegmentLikelihoodLoss(logits, true, d, 0.5),
              -std::log(0.75) + 0.5 * 2.0 * std::log(2.0), 1e-7);
  EXPECT_NEAR(d[0], -0.5 / 3.0 + 0.5 * 0.5, 1e-7);
  EXPECT_EQ(SegmentLikelihoodLoss(logits, false, {}, 0.5), SegmentLikelihoodLoss(logits, false));
  Rng rng(8);
  std::vector<float> f(5);
  for (float& x : f) x = static_cast<float>(rng.Normal());
  std::vector<float> g(5);
  SegmentLikelihoodLoss(f, true, g, 0.3);
  for (int i = 0; i < 5; ++i) {
    std::vector<float> up = f, down = f;
    const float h = 1e-2f;
    up[i] += h;
    down[i] -= h;
    const double numeric =
        (SegmentLikelihoodLoss(up, true, {}, 0.3) - SegmentLikelihoodLoss(down, true, {}, 0.3)) /
        (2 * h);
    EXPECT_NEAR(g[i], numeric, 2e-4) << i;
  }
}

TEST(LossesTest, ParseLossNamesTheField) {
  EXPECT_EQ(ParseLoss("surrogate"), LossKind::kSurrogate);
  EXPECT_EQ(ParseLoss("mle"), LossKind::kSegmentLikelihood);
  try {
    ParseLoss("hinge");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--loss: got 'hinge', expected one of surrogate, mle");
  }
}

}  // namespace
}  // namespace rlsf::cost_learning
