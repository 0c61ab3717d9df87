#include "policy/ppo_update.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "solvers/minimizer.h"
#include "tests/policy/synthetic_batch.h"

namespace rlsf::policy {
namespace {

using testing::SmallPolicy;

ValueFunction SmallCritic(std::uint64_t seed) {
  ValueFunctionOptions options;
  options.hidden_sizes = {8};
  Rng rng(seed);
  return ValueFunction(3, options, &rng);
}

struct Nets {
  GaussianPolicy policy = SmallPolicy();
  ValueFunction critic = SmallCritic(2);
  ValueFunction cost_critic = SmallCritic(3);
};

UpdateOptions SmallAdamOptions(std::int64_t minibatch) {
  UpdateOptions options = ReferenceUpdateOptions();
  options.actor = AdamSchedule{3e-3, minibatch > 0 ? 3 : 25, minibatch, 1.0};
  options.critic = AdamSchedule{3e-3, minibatch > 0 ? 3 : 25, minibatch, 1.0};
  options.target_kl = 0.0;
  options.threads = 1;
  return options;
}

bool Available(const std::string& name) { return solvers::CreateMinimizer(name)->available(); }

TEST(RunDirectAdam, DirectAndSolverDriversAreBitIdentical) {
  for (const std::int64_t minibatch : {std::int64_t{0}, std::int64_t{16}}) {
    for (const double target_kl : {0.0, 1e-4}) {
      Nets a, b;
      const auto batch = testing::MakeBatch(a.policy, 100);
      UpdateOptions options = SmallAdamOptions(minibatch);
      options.target_kl = target_kl;
      options.driver = AdamDriver::kDirect;
      PpoLagrangianUpdater direct(options, 17);
      options.driver = AdamDriver::kSolver;
      PpoLagrangianUpdater solver(options, 17);
      UpdateContext context;
      context.lambda = 0.4;
      for (int round = 0; round < 2; ++round) {  // the second call warm-starts from the states
        const UpdateReport ra =
            direct.Update(batch.View(), context, &a.policy, &a.critic, &a.cost_critic);
        const UpdateReport rb =
            solver.Update(batch.View(), context, &b.policy, &b.critic, &b.cost_critic);
        EXPECT_EQ(a.policy.Parameters(), b.policy.Parameters())
            << "minibatch " << minibatch << " target_kl " << target_kl << " round " << round;
        EXPECT_EQ(a.critic.network().parameters()[0], b.critic.network().parameters()[0]);
        EXPECT_TRUE(std::equal(a.cost_critic.network().parameters().begin(),
                               a.cost_critic.network().parameters().end(),
                               b.cost_critic.network().parameters().begin()));
        EXPECT_EQ(ra.actor_steps, rb.actor_steps);
        EXPECT_EQ(ra.early_stopped, rb.early_stopped);
        EXPECT_EQ(ra.actor_loss_before, rb.actor_loss_before);
        EXPECT_EQ(ra.actor_loss_after, rb.actor_loss_after);
        EXPECT_EQ(ra.value_loss_after, rb.value_loss_after);
        EXPECT_EQ(direct.actor_adam_state().step, solver.actor_adam_state().step);
        EXPECT_EQ(direct.actor_adam_state().rng_state, solver.actor_adam_state().rng_state);
        if (target_kl > 0.0) {
          EXPECT_TRUE(ra.early_stopped);
        }
      }
    }
  }
}

TEST(PpoLagrangianUpdater, AdamFormImprovesTheSurrogateAndTheCritics) {
  for (const std::int64_t minibatch : {std::int64_t{0}, std::int64_t{32}}) {
    Nets nets;
    const auto batch = testing::MakeBatch(nets.policy, 256);
    UpdateOptions options = SmallAdamOptions(minibatch);
    PpoLagrangianUpdater updater(options, 5);
    UpdateContext context;
    context.lambda = 0.5;
    const UpdateReport report =
        updater.Update(batch.View(), context, &nets.policy, &nets.critic, &nets.cost_critic);
    EXPECT_EQ(report.form, UpdateForm::kAdam);
    EXPECT_GT(report.after.clipped_surrogate, report.before.clipped_surrogate + 0.02)
        << "minibatch " << minibatch;
    EXPECT_LT(report.actor_loss_after, report.actor_loss_before);
    EXPECT_LT(report.value_loss_after, report.value_loss_before);
    EXPECT_LT(report.cost_value_loss_after, report.cost_value_loss_before);
    EXPECT_GT(report.after.kl, 0.0);
    EXPECT_EQ(report.actor_steps, minibatch > 0 ? 3 * 8 : 25);
    EXPECT_EQ(updater.last_cost_values().size(), 256u);
    EXPECT_EQ(report.lambda, 0.5);
  }
}

TEST(PpoLagrangianUpdater, ApproxKlEarlyStop) {
  Nets nets;
  const auto batch = testing::MakeBatch(nets.policy, 256);
  UpdateOptions options = SmallAdamOptions(0);
  options.actor.learning_rate = 0.05;
  options.actor.epochs = 160;
  options.target_kl = 0.01;
  PpoLagrangianUpdater updater(options, 5);
  const UpdateReport report =
      updater.Update(batch.View(), UpdateContext(), &nets.policy, &nets.critic, nullptr);
  EXPECT_TRUE(report.early_stopped);
  EXPECT_LT(report.actor_steps, 160);
  EXPECT_NE(report.stop_reason.find("approx-KL"), std::string::npos) << report.stop_reason;
  // Plain PPO (no cost critic): lambda 0, no cost statistics.
  EXPECT_EQ(report.lambda, 0.0);
  EXPECT_TRUE(std::isnan(report.cost_value_loss_after));
}

TEST(PpoLagrangianUpdater, PenalizedLbfgsFormsRespectTheKlGuard) {
  for (const std::string solver : {"ceres-lbfgs", "nlopt-lbfgs"}) {
    if (!Available(solver)) GTEST_SKIP() << solver << " not built";
    Nets nets;
    const auto batch = testing::MakeBatch(nets.policy, 256);
    UpdateOptions options = SmallAdamOptions(0);
    options.solver = solver;
    options.kl_guard = 0.01;
    options.solver_options.max_iterations = 40;
    PpoLagrangianUpdater updater(options, 5);
    UpdateContext context;
    context.lambda = 0.3;
    const UpdateReport report =
        updater.Update(batch.View(), context, &nets.policy, &nets.critic, &nets.cost_critic);
    EXPECT_EQ(report.form, UpdateForm::kPenalized);
    EXPECT_LT(report.actor_loss_after, report.actor_loss_before - 1e-3) << solver;
    EXPECT_LE(report.after.kl, options.kl_guard * (1.0 + 1e-9)) << solver;
    EXPECT_GT(report.after.kl, 0.0);
    EXPECT_EQ(report.actor_summary.backend, solver);
  }
}

// J_c(theta_old) = 30 > limit 29.9: the step must also lower the cost surrogate.
UpdateContext TrustContext() {
  UpdateContext context;
  context.episode_cost = 30.0;
  context.cost_limit = 29.9;
  context.mean_episode_length = 10.0;
  return context;
}

TEST(PpoLagrangianUpdater, TrustRegionKeepsKlWithinDeltaAndMeetsTheCostConstraint) {
  int solved = 0;
  for (const std::string solver : {"ipopt", "nlopt-mma", "nlopt-slsqp"}) {
    if (!Available(solver)) continue;  // a build without NLopt or Ipopt
    ++solved;
    Nets nets;
    const auto batch = testing::MakeBatch(nets.policy, 256);
    UpdateOptions options = SmallAdamOptions(0);
    options.solver = solver;
    options.max_kl = 0.01;
    options.entropy_coefficient = 0.0;
    options.solver_options.max_iterations = 60;
    PpoLagrangianUpdater updater(options, 5);
    const UpdateContext context = TrustContext();
    const UpdateReport report =
        updater.Update(batch.View(), context, &nets.policy, &nets.critic, &nets.cost_critic);
    EXPECT_EQ(report.form, UpdateForm::kTrustRegion);
    EXPECT_FALSE(report.recovery) << solver << ": " << report.actor_summary.BriefReport();
    EXPECT_LE(report.after.kl, options.max_kl * (1.0 + 1e-6)) << solver;
    EXPECT_GT(report.after.kl, 0.3 * options.max_kl) << solver << ": the step is not trivial";
    const double g_cost =
        context.episode_cost + 10.0 * report.after.cost_surrogate - context.cost_limit;
    EXPECT_LE(g_cost, 1e-6) << solver;
    EXPECT_GT(report.after.reward_surrogate, report.before.reward_surrogate + 0.01) << solver;
    EXPECT_TRUE(std::isfinite(report.solver_kl_multiplier)) << report.actor_summary.BriefReport();
    EXPECT_GE(report.solver_kl_multiplier, 0.0);
    EXPECT_TRUE(std::isfinite(report.solver_cost_multiplier));
    EXPECT_GE(report.solver_cost_multiplier, 0.0);
    EXPECT_NEAR(report.solver_lambda_equivalent, 10.0 * report.solver_cost_multiplier, 1e-12);
    EXPECT_GT(report.actor_steps, 0);
  }
  if (solved == 0) GTEST_SKIP() << "no constrained backend in this build";
}

TEST(PpoLagrangianUpdater, TrustRegionRecoveryWhenTheCostLimitIsOutOfReach) {
  if (!Available("ipopt")) GTEST_SKIP() << "ipopt is not in this build";
  Nets nets;
  const auto batch = testing::MakeBatch(nets.policy, 256);
  UpdateOptions options = SmallAdamOptions(0);
  options.solver = "ipopt";
  options.max_kl = 0.005;
  options.solver_options.max_iterations = 60;
  PpoLagrangianUpdater updater(options, 5);
  UpdateContext context = TrustContext();
  context.cost_limit = 0.0;  // 30 above the limit: no point within the KL ball meets it
  const UpdateReport report =
      updater.Update(batch.View(), context, &nets.policy, &nets.critic, &nets.cost_critic);
  EXPECT_TRUE(report.recovery);
  EXPECT_LT(report.after.cost_surrogate, -1e-3);
  EXPECT_LE(report.after.kl, options.max_kl * (1.0 + 1e-6));
}

TEST(PpoLagrangianUpdater, CheckpointRoundTripGivesIdenticalUpdates) {
  Nets a;
  const auto batch = testing::MakeBatch(a.policy, 100);
  const UpdateOptions options = SmallAdamOptions(16);
  PpoLagrangianUpdater first(options, 3);
  first.Update(batch.View(), UpdateContext(), &a.policy, &a.critic, &a.cost_critic);
  std::stringstream stream;
  first.Write(stream);
  PpoLagrangianUpdater second(options, 99);  // another seed: the state overrides it
  second.Read(stream);
  Nets b = a;
  first.Update(batch.View(), UpdateContext(), &a.policy, &a.critic, &a.cost_critic);
  second.Update(batch.View(), UpdateContext(), &b.policy, &b.critic, &b.cost_critic);
  EXPECT_EQ(a.policy.Parameters(), b.policy.Parameters());
}

TEST(PpoLagrangianUpdater, BadSolversAndSchedulesAreInputErrors) {
  try {
    FormForSolver("ipop");
    ADD_FAILURE() << "no throw";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("did you mean 'ipopt'"), std::string::npos)
        << error.what();
  }
  EXPECT_EQ(FormForSolver("nlopt-mma"), UpdateForm::kTrustRegion);
  EXPECT_EQ(FormForSolver("ceres-lbfgs"), UpdateForm::kPenalized);
  UpdateOptions options;
  options.actor.learning_rate = -1.0;
  EXPECT_THROW(PpoLagrangianUpdater(options, 1), InputError);
  options = UpdateOptions();
  options.critic_solver = "sgd";
  EXPECT_THROW(PpoLagrangianUpdater(options, 1), InputError);
  // SLSQP is refused for a policy above its size limit.
  options = UpdateOptions();
  options.solver = "nlopt-slsqp";
  options.max_slsqp_parameters = 10;
  options.threads = 1;
  if (Available("nlopt-slsqp")) {
    Nets nets;
    const auto batch = testing::MakeBatch(nets.policy, 16);
    PpoLagrangianUpdater updater(options, 1);
    EXPECT_THROW(
        updater.Update(batch.View(), TrustContext(), &nets.policy, &nets.critic, &nets.cost_critic),
        InputError);
  }
}

}  // namespace
}  // namespace rlsf::policy
