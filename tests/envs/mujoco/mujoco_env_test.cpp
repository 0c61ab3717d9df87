// The shared base: model lookup and loading errors, action validation and clamping, the testing
// hook, truncation.

#include "envs/mujoco/mujoco_env.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <string>
#include <vector>

#include "core/error.h"
#include "envs/mujoco/biased_pendulum.h"
#include "envs/mujoco/circle.h"
#include "tests/envs/mujoco/allocation_counter.h"
#include "tests/envs/mujoco/test_util.h"
#include "tests/testing/error_of.h"

namespace rlsf::envs::mujoco {
namespace {

using ::rlsf::testing::ErrorOf;
using testing::Cost;
using testing::Qpos;
using testing::Qvel;
using testing::ScratchModelDir;

TEST(ModelDirectory, DefaultsToTheSourceFolderAndHoldsEveryModel) {
  if (std::getenv("RLSF_MODEL_DIR") != nullptr) GTEST_SKIP() << "RLSF_MODEL_DIR is set";
  const std::filesystem::path dir = ModelDirectory();
  EXPECT_TRUE(dir.is_absolute()) << dir;
  EXPECT_EQ(dir, std::filesystem::path(RLSF_TEST_MODEL_DIR));
  for (const char* file :
       {"point.xml", "car.xml", "point_goal.xml", "car_goal.xml", "point_push.xml", "car_push.xml",
        "inverted_pendulum.xml", "swimmer.xml", "half_cheetah.xml", "hopper.xml", "walker2d.xml"}) {
    EXPECT_TRUE(std::filesystem::exists(dir / file)) << dir / file;
  }
}

TEST(ModelDirectory, EnvironmentVariableOverridesIt) {
  ScratchModelDir scratch("override");
  EXPECT_EQ(ModelDirectory(), scratch.path().string());
  EXPECT_EQ(ModelPath("point.xml"), (scratch.path() / "point.xml").string());
}

TEST(LoadModel, MissingFileNamesTheFileAndQuotesMuJoCo) {
  ScratchModelDir scratch("missing");
  const std::string message = ErrorOf([] { MakePointCircle(); });
  EXPECT_NE(message.find((scratch.path() / "point.xml").string()), std::string::npos) << message;
  EXPECT_NE(message.find("MuJoCo: XML parse error"), std::string::npos) << message;
  EXPECT_NE(message.find("FILE_NOT_FOUND"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << "one line: " << message;
}

TEST(LoadModel, MalformedFileNamesTheFileAndQuotesMuJoCo) {
  ScratchModelDir scratch("malformed");
  std::ofstream(scratch.path() / "inverted_pendulum.xml") << "<mujoco><worldbody><body></mujoco>";
  const std::string message = ErrorOf([] { MakeBiasedPendulum(); });
  EXPECT_NE(message.find((scratch.path() / "inverted_pendulum.xml").string()), std::string::npos)
      << message;
  EXPECT_NE(message.find("MISMATCHED_ELEMENT"), std::string::npos) << message;

  std::ofstream(scratch.path() / "point.xml")
      << "<mujoco><worldbody><geom type='sphere' size='0.1' colour='red'/></worldbody></mujoco>";
  const std::string schema = ErrorOf([] { MakePointCircle(); });
  EXPECT_NE(schema.find("point.xml"), std::string::npos) << schema;
  EXPECT_NE(schema.find("unrecognized attribute: 'colour'"), std::string::npos) << schema;
}

TEST(LoadModel, ModelOfTheWrongShapeIsRejected) {
  ScratchModelDir scratch("shape");
  // A valid model, but not the cart-pole the task reads.
  std::filesystem::copy_file(std::filesystem::path(RLSF_TEST_MODEL_DIR) / "point.xml",
                             scratch.path() / "inverted_pendulum.xml");
  const std::string message = ErrorOf([] { MakeBiasedPendulum(); });
  EXPECT_NE(message.find("inverted_pendulum.xml: nq"), std::string::npos) << message;
  EXPECT_NE(message.find("got '3'"), std::string::npos) << message;
}

TEST(LoadModel, SubstitutedFolderWithTheRightModelsWorks) {
  ScratchModelDir scratch("copy");
  std::filesystem::copy_file(std::filesystem::path(RLSF_TEST_MODEL_DIR) / "point.xml",
                             scratch.path() / "point.xml");
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  EXPECT_EQ(env->model_path(), (scratch.path() / "point.xml").string());
}

TEST(Step, WrongActionDimensionThrowsNamingTaskAndSizes) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(env->spec().obs_dim);
  env->Reset(1, state.get(), transition.observation);
  const std::vector<double> three = {0.1, 0.2, 0.3};
  const std::string message = ErrorOf([&] { env->Step(three, state.get(), &transition); });
  EXPECT_EQ(message,
            "point_circle action: got '3 values', expected 2 values (action_dim of "
            "point_circle)");
  EXPECT_THROW(env->Step(std::vector<double>{}, state.get(), &transition), InputError);
  EXPECT_EQ(state->steps, 0);
}

TEST(Step, NonFiniteActionThrowsAndLeavesTheStateUntouched) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(env->spec().obs_dim);
  env->Reset(1, state.get(), transition.observation);
  const std::vector<double> qpos_before(env->PhysicsData(*state).qpos,
                                        env->PhysicsData(*state).qpos + 3);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::string message = ErrorOf([&] {
    env->Step(std::vector<double>{0.5, nan}, state.get(), &transition);
  });
  EXPECT_EQ(message, "point_circle action[1]: got 'nan', expected a finite value");
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_THROW(env->Step(std::vector<double>{inf, 0.0}, state.get(), &transition), InputError);
  EXPECT_EQ(state->steps, 0);
  const mjData& data = env->PhysicsData(*state);
  EXPECT_EQ(std::vector<double>(data.qpos, data.qpos + 3), qpos_before);
  EXPECT_EQ(data.ctrl[0], 0.0);
}

TEST(Step, ClampsActionsToTheControlRange) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  EXPECT_EQ(env->spec().action_low, (std::vector<double>{-1.0, -1.0}));
  EXPECT_EQ(env->spec().action_high, (std::vector<double>{1.0, 1.0}));
  std::unique_ptr<State> clamped = env->NewState();
  std::unique_ptr<State> bounded = env->NewState();
  Transition a(env->spec().obs_dim), b(env->spec().obs_dim);
  env->Reset(3, clamped.get(), a.observation);
  env->Reset(3, bounded.get(), b.observation);
  env->Step(std::vector<double>{5.0, -7.0}, clamped.get(), &a);
  env->Step(std::vector<double>{1.0, -1.0}, bounded.get(), &b);
  EXPECT_EQ(env->PhysicsData(*clamped).ctrl[0], 1.0);
  EXPECT_EQ(env->PhysicsData(*clamped).ctrl[1], -1.0);
  EXPECT_EQ(a.observation, b.observation);
  EXPECT_EQ(a.reward, b.reward);
}

TEST(Step, TruncatesExactlyAtTheHorizonAndResetRestarts) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  Transition transition(env->spec().obs_dim);
  env->Reset(5, state.get(), transition.observation);
  const std::vector<double> zero = {0.0, 0.0};
  for (int t = 1; t <= kCircleHorizon; ++t) {
    env->Step(zero, state.get(), &transition);
    ASSERT_EQ(state->steps, t);
    ASSERT_FALSE(transition.terminated) << "step " << t;
    ASSERT_EQ(transition.truncated, t == kCircleHorizon) << "step " << t;
  }
  env->Reset(5, state.get(), transition.observation);
  EXPECT_EQ(state->steps, 0);
  EXPECT_EQ(env->PhysicsData(*state).time, 0.0);
}

TEST(Step, AllocatesNothing) {
  const long start = testing::AllocationCount();
  auto probe = std::make_unique<std::vector<double>>(8);
  ASSERT_GT(testing::AllocationCount(), start) << "the counter must see allocations";
  for (auto make : {MakePointCircle, MakeCarCircle, MakeBiasedPendulum}) {
    std::unique_ptr<MujocoEnvironment> env = make();
    std::unique_ptr<State> state = env->NewState();
    Transition transition(env->spec().obs_dim);
    env->Reset(1, state.get(), transition.observation);
    const std::vector<double> action(static_cast<std::size_t>(env->spec().action_dim), 0.5);
    const long before = testing::AllocationCount();
    for (int t = 0; t < 50; ++t) env->Step(action, state.get(), &transition);
    EXPECT_EQ(testing::AllocationCount() - before, 0) << env->spec().name;
  }
}

TEST(Step, ResizesATransitionOfTheWrongSize) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(28);
  env->Reset(5, state.get(), observation);
  Transition transition;
  env->Step(std::vector<double>{0.0, 0.0}, state.get(), &transition);
  EXPECT_EQ(transition.observation.size(), 28u);
}

TEST(SetPhysicsState, RecomputesDerivedQuantitiesAndChecksSizes) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> state = env->NewState();
  std::vector<double> observation(28);
  env->Reset(5, state.get(), observation);
  env->SetPhysicsState(state.get(), Qpos(*env, {{0, 0.7}, {1, -0.2}}), Qvel(*env, {}), observation);
  const mjData& data = env->PhysicsData(*state);
  const int robot = mj_name2id(env->model(), mjOBJ_BODY, "robot");
  EXPECT_DOUBLE_EQ(data.xpos[3 * robot], 0.7);
  EXPECT_DOUBLE_EQ(data.xpos[3 * robot + 1], -0.2);
  EXPECT_THROW(
      env->SetPhysicsState(state.get(), std::vector<double>(2), Qvel(*env, {}), observation),
      InputError);
  EXPECT_THROW(
      env->SetPhysicsState(state.get(), Qpos(*env, {}), std::vector<double>(4), observation),
      InputError);
}

TEST(State, StatesOfOneEnvironmentAreIndependent) {
  std::unique_ptr<MujocoEnvironment> env = MakePointCircle();
  std::unique_ptr<State> a = env->NewState();
  std::unique_ptr<State> b = env->NewState();
  std::unique_ptr<State> alone = env->NewState();
  Transition ta(28), tb(28), talone(28);
  env->Reset(11, a.get(), ta.observation);
  env->Reset(12, b.get(), tb.observation);
  env->Reset(11, alone.get(), talone.observation);
  const std::vector<double> push = {1.0, 0.3};
  const std::vector<double> other = {-1.0, -0.5};
  for (int t = 0; t < 20; ++t) {
    env->Step(push, a.get(), &ta);
    env->Step(other, b.get(), &tb);
    env->Step(push, alone.get(), &talone);
  }
  EXPECT_EQ(ta.observation, talone.observation);
  EXPECT_NE(ta.observation, tb.observation);
}

TEST(StateDeathTest, AStateOfAnotherEnvironmentIsAProgrammingError) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  std::unique_ptr<MujocoEnvironment> point = MakePointCircle();
  std::unique_ptr<MujocoEnvironment> pendulum = MakeBiasedPendulum();
  std::unique_ptr<State> pendulum_state = pendulum->NewState();
  std::vector<double> observation(28);
  EXPECT_DEATH(point->Reset(1, pendulum_state.get(), observation), "not made by this environment");
}

}  // namespace
}  // namespace rlsf::envs::mujoco
