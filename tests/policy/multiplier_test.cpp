#include "policy/multiplier.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <vector>

#include "core/error.h"

namespace rlsf::policy {
namespace {

MultiplierInputs Cost(double episode_cost, double limit = 10.0) {
  MultiplierInputs inputs;
  inputs.episode_cost = episode_cost;
  inputs.cost_limit = limit;
  return inputs;
}

TEST(GradientAscent, RisesWhileViolatedFallsToZeroAndRespectsTheCap) {
  MultiplierOptions options;
  options.rule = MultiplierRule::kGradientAscent;
  options.gradient_ascent_learning_rate = 0.1;
  LagrangeMultiplier multiplier(options);
  EXPECT_EQ(multiplier.lambda(), 0.0);
  for (const double expected : {1.0, 2.0, 3.0}) {
    multiplier.Update(Cost(20.0));  // J - d = 10
    EXPECT_NEAR(multiplier.lambda(), expected, 1e-12);
  }
  for (const double expected : {2.0, 1.0, 0.0, 0.0, 0.0}) {
    multiplier.Update(Cost(0.0));  // J - d = -10
    EXPECT_NEAR(multiplier.lambda(), expected, 1e-12);
  }
  multiplier.Update(Cost(std::nan("")));  // no finished episode: unchanged
  EXPECT_EQ(multiplier.lambda(), 0.0);
  for (int k = 0; k < 5; ++k) multiplier.Update(Cost(1000.0));
  EXPECT_EQ(multiplier.lambda(), 5.0);
}

TEST(SoftplusAdam, TargetFormulaAndDirection) {
  // d (1 - gamma^T) / ((1 - gamma) T) with d = 25, gamma = 0.99, T = 1000.
  EXPECT_NEAR(ReferenceCostValueTarget(25.0, 0.99, 1000),
              25.0 * (1.0 - std::pow(0.99, 1000)) / (0.01 * 1000.0), 1e-12);
  EXPECT_EQ(ReferenceCostValueTarget(0.0, 0.99, 1000), 0.0);
  EXPECT_EQ(ReferenceCostValueTarget(3.0, 1.0, 7), 3.0);

  LagrangeMultiplier multiplier{MultiplierOptions()};  // the reference: softplus-adam
  EXPECT_TRUE(multiplier.UsesCostValues());
  EXPECT_NEAR(multiplier.lambda(), std::log(2.0), 1e-12);  // rho = 0
  const std::vector<float> high(100, 5.0f), low(100, 0.0f);
  MultiplierInputs inputs;
  inputs.cost_limit = 25.0;
  inputs.cost_gamma = 0.99;
  inputs.horizon = 1000;      // target about 2.5
  inputs.cost_values = high;  // V_c above the target: violated
  multiplier.Update(inputs);
  // Adam's first step has size lr (0.01) in the direction of -gradient.
  EXPECT_NEAR(multiplier.rho(), 0.01, 1e-8);
  double previous = multiplier.lambda();
  for (int k = 0; k < 20; ++k) {
    multiplier.Update(inputs);
    EXPECT_GT(multiplier.lambda(), previous);
    previous = multiplier.lambda();
  }
  inputs.cost_values = low;  // satisfied: rho falls back
  const double rho = multiplier.rho();
  for (int k = 0; k < 40; ++k) multiplier.Update(inputs);
  EXPECT_LT(multiplier.rho(), rho);
  EXPECT_LT(multiplier.lambda(), previous);
  // Violated for long: rho grows past softplus^-1(5), lambda stays at the cap.
  inputs.cost_values = high;
  for (int k = 0; k < 2000; ++k) multiplier.Update(inputs);
  EXPECT_GT(multiplier.uncapped_lambda(), 5.0);
  EXPECT_EQ(multiplier.lambda(), 5.0);
}

TEST(Pid, TermsByHand) {
  MultiplierOptions options;
  options.rule = MultiplierRule::kPid;  // Kp 0.1, Ki 0.01, Kd 0.01, alphas 0.95, I0 0.001
  LagrangeMultiplier multiplier(options);
  EXPECT_FALSE(multiplier.UsesCostValues());
  EXPECT_EQ(multiplier.lambda(), 0.0);
  // J = 45, d = 25 (e = 20): I = 0.001 + 0.2, P = 0.05 * 20 = 1, C = 0.05 * 45 = 2.25,
  // D = 2.25 - 0, lambda = 0.1 * 1 + 0.201 + 0.01 * 2.25.
  multiplier.Update(Cost(45.0, 25.0));
  EXPECT_NEAR(multiplier.pid_integral(), 0.201, 1e-12);
  EXPECT_NEAR(multiplier.pid_proportional(), 1.0, 1e-12);
  EXPECT_NEAR(multiplier.pid_smoothed_cost(), 2.25, 1e-12);
  EXPECT_NEAR(multiplier.pid_derivative(), 2.25, 1e-12);
  EXPECT_NEAR(multiplier.lambda(), 0.3235, 1e-12);
  // Again: I = 0.401, P = 0.95 + 1 = 1.95, C = 0.95 * 2.25 + 2.25 = 4.3875, D = 4.3875 - 0.
  multiplier.Update(Cost(45.0, 25.0));
  EXPECT_NEAR(multiplier.lambda(), 0.195 + 0.401 + 0.043875, 1e-12);
  // J = 5 (e = -20): I = 0.201, P = 0.95 * 1.95 - 1 = 0.8525, C = 0.95 * 4.3875 + 0.25,
  // D = C - 0 (the oldest kept value is still the initial 0).
  multiplier.Update(Cost(5.0, 25.0));
  const double c = 0.95 * 4.3875 + 0.25;
  EXPECT_NEAR(multiplier.pid_smoothed_cost(), c, 1e-12);
  EXPECT_NEAR(multiplier.lambda(), 0.08525 + 0.201 + 0.01 * c, 1e-12);
  // Satisfied for long: the integral stays at 0 (never negative), the derivative only counts
  // rises (0 while the smoothed cost falls), lambda falls to 0.
  for (int k = 0; k < 200; ++k) {
    multiplier.Update(Cost(0.0, 25.0));
    EXPECT_GE(multiplier.pid_integral(), 0.0);
    EXPECT_GE(multiplier.lambda(), 0.0);
  }
  EXPECT_EQ(multiplier.pid_integral(), 0.0);
  EXPECT_EQ(multiplier.pid_derivative(), 0.0);
  EXPECT_EQ(multiplier.lambda(), 0.0);
  // Violated for long: capped.
  for (int k = 0; k < 100; ++k) multiplier.Update(Cost(1000.0, 25.0));
  EXPECT_EQ(multiplier.lambda(), 5.0);
  EXPECT_GT(multiplier.uncapped_lambda(), 5.0);
}

TEST(Pid, DerivativeLooksBackDDelayUpdates) {
  MultiplierOptions options;
  options.rule = MultiplierRule::kPid;
  options.d_delay = 2;
  options.d_ema_alpha = 0.0;  // C = J exactly
  LagrangeMultiplier multiplier(options);
  multiplier.Update(Cost(10.0, 100.0));  // history {0}: D = 10; history -> {0, 10}
  EXPECT_NEAR(multiplier.pid_derivative(), 10.0, 1e-12);
  multiplier.Update(Cost(30.0, 100.0));  // D = 30 - 0; history -> {10, 30}
  EXPECT_NEAR(multiplier.pid_derivative(), 30.0, 1e-12);
  multiplier.Update(Cost(35.0, 100.0));  // D = 35 - 10
  EXPECT_NEAR(multiplier.pid_derivative(), 25.0, 1e-12);
}

TEST(LagrangeMultiplier, WriteReadRoundTripEveryRule) {
  for (const MultiplierRule rule :
       {MultiplierRule::kGradientAscent, MultiplierRule::kSoftplusAdam, MultiplierRule::kPid}) {
    MultiplierOptions options;
    options.rule = rule;
    LagrangeMultiplier a(options);
    const std::vector<float> values(10, 3.0f);
    MultiplierInputs inputs = Cost(40.0, 25.0);
    inputs.cost_values = values;
    for (int k = 0; k < 5; ++k) a.Update(inputs);
    std::stringstream stream;
    a.Write(stream);
    LagrangeMultiplier b(options);
    b.Read(stream);
    for (int k = 0; k < 5; ++k) {
      a.Update(inputs);
      b.Update(inputs);
      EXPECT_EQ(a.lambda(), b.lambda()) << MultiplierRuleName(rule);
    }
    MultiplierOptions other = options;
    other.rule =
        rule == MultiplierRule::kPid ? MultiplierRule::kGradientAscent : MultiplierRule::kPid;
    LagrangeMultiplier c(other);
    std::stringstream again;
    a.Write(again);
    EXPECT_THROW(c.Read(again), InputError);
  }
}

TEST(LagrangeMultiplier, BadOptionsAreInputErrors) {
  MultiplierOptions options;
  options.cap = -1.0;
  EXPECT_THROW(LagrangeMultiplier{options}, InputError);
  options = MultiplierOptions();
  options.p_ema_alpha = 1.0;
  EXPECT_THROW(LagrangeMultiplier{options}, InputError);
  EXPECT_THROW(ParseMultiplierRule("pi"), InputError);
  EXPECT_EQ(ParseMultiplierRule("pid"), MultiplierRule::kPid);
}

}  // namespace
}  // namespace rlsf::policy
