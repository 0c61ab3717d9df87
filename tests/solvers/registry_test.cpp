#include <gtest/gtest.h>

#include "core/error.h"
#include "solvers/example_problems.h"
#include "solvers/internal/backend.h"
#include "solvers/minimizer.h"

namespace rlsf::solvers {
namespace {

TEST(RegistryTest, ListsTheSixBackendsInOrder) {
  EXPECT_EQ(BackendNames(), (std::vector<std::string>{"ceres-lbfgs", "nlopt-lbfgs", "nlopt-slsqp",
                                                      "nlopt-mma", "ipopt", "adam"}));
  for (const BackendInfo& info : ListBackends()) {
    EXPECT_FALSE(info.notes.empty()) << info.name;
    EXPECT_EQ(info.available, info.unavailable_reason.empty()) << info.name;
  }
}

#if RLSF_EXPECT_ALL_BACKENDS
TEST(RegistryTest, EveryBackendIsBuiltInTheDefaultConfiguration) {
  for (const BackendInfo& info : ListBackends()) EXPECT_TRUE(info.available) << info.name;
}
#endif

TEST(RegistryTest, CapabilitiesAreWhatTheBackendsTake) {
  std::map<std::string, Capabilities> by_name;
  for (const BackendInfo& info : ListBackends()) by_name[info.name] = info.capabilities;
  EXPECT_FALSE(by_name["ceres-lbfgs"].bounds);
  EXPECT_FALSE(by_name["ceres-lbfgs"].inequality_constraints);
  EXPECT_TRUE(by_name["nlopt-lbfgs"].bounds);
  EXPECT_FALSE(by_name["nlopt-lbfgs"].inequality_constraints);
  EXPECT_TRUE(by_name["nlopt-slsqp"].equality_constraints);
  EXPECT_TRUE(by_name["nlopt-mma"].inequality_constraints);
  EXPECT_FALSE(by_name["nlopt-mma"].equality_constraints);
  EXPECT_TRUE(by_name["ipopt"].equality_constraints);
  EXPECT_TRUE(by_name["adam"].stochastic);
  EXPECT_FALSE(by_name["adam"].deterministic);
}

TEST(RegistryTest, UnknownNameListsTheKnownOnes) {
  try {
    CreateMinimizer("ceres-bfgs");
    FAIL() << "expected an InputError";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("ceres-bfgs"), std::string::npos) << message;
    for (const std::string& name : BackendNames()) {
      EXPECT_NE(message.find(name), std::string::npos) << message;
    }
  }
}

std::string MinimizeError(const std::string& backend, const ExampleProblem& example) {
  Eigen::VectorXd x = example.start;
  Summary summary;
  try {
    CreateMinimizer(backend)->Minimize(Options(), *example.problem, &x, &summary);
  } catch (const InputError& error) {
    EXPECT_EQ(summary.termination, TerminationType::kNotRun);
    return error.what();
  }
  return "";
}

TEST(RegistryTest, MissingCapabilityNamesBackendAndProblem) {
  const std::vector<std::pair<std::string, ExampleProblem>> cases = {
      {"ceres-lbfgs", Hs71()},
      {"nlopt-mma", Hs71()},
      {"nlopt-lbfgs", NloptTutorial()},
      {"adam", QpInequality()},
      {"ceres-lbfgs", RosenbrockBoxed(3)}};
  for (const auto& [backend, example] : cases) {
    SCOPED_TRACE(backend + " on " + example.name);
    if (!CreateMinimizer(backend)->available()) continue;
    const std::string message = MinimizeError(backend, example);
    ASSERT_FALSE(message.empty());
    EXPECT_NE(message.find(backend), std::string::npos) << message;
    EXPECT_NE(message.find(example.name), std::string::npos) << message;
  }
  if (CreateMinimizer("nlopt-mma")->available()) {
    EXPECT_NE(MinimizeError("nlopt-mma", Hs71()).find("equality constraints"), std::string::npos);
  }
}

TEST(RegistryTest, WrongStartingPointSizeIsAnInputError) {
  const ExampleProblem example = Rosenbrock(3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(2);
  Summary summary;
  EXPECT_THROW(CreateMinimizer("adam")->Minimize(Options(), *example.problem, &x, &summary),
               InputError);
}

TEST(RegistryTest, StandInForALeftOutLibraryRefusesWithTheReason) {
  const auto stand_in = internal::MakeUnavailable(
      {"nlopt-slsqp", Capabilities{true, true, true, false, true}, "notes"},
      "this build has RLSF_WITH_NLOPT=OFF (reconfigure with -DRLSF_WITH_NLOPT=ON)");
  EXPECT_FALSE(stand_in->available());
  EXPECT_TRUE(stand_in->capabilities().equality_constraints);
  const ExampleProblem example = Hs71();
  Eigen::VectorXd x = example.start;
  Summary summary;
  try {
    stand_in->Minimize(Options(), *example.problem, &x, &summary);
    FAIL() << "expected an InputError";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("nlopt-slsqp"), std::string::npos) << message;
    EXPECT_NE(message.find("RLSF_WITH_NLOPT=OFF"), std::string::npos) << message;
  }
  EXPECT_EQ(x, example.start);
}

}  // namespace
}  // namespace rlsf::solvers
