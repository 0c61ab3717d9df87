#include "theory_checks/registry.h"

#include <gtest/gtest.h>

#include <stdexcept>

#include "core/error.h"

namespace rlsf::theory_checks {
namespace {

TEST(RegistryTest, ListsTheSevenChecksInOrder) {
  EXPECT_EQ(CheckNames(),
            (std::vector<std::string>{"surrogate_bound", "optimal_classifier", "overestimation",
                                      "feasibility", "gradient_degeneracy", "threshold_bonus",
                                      "adaptive_bonus", "noise_and_soft_labels"}));
  for (const CheckInfo& check : Checks()) {
    EXPECT_EQ(check.must_hold, check.name != "noise_and_soft_labels") << check.name;
    EXPECT_FALSE(check.summary.empty());
  }
}

TEST(RegistryTest, UnknownNameIsAnInputErrorWithASuggestion) {
  EXPECT_EQ(FindCheck("feasibility").name, "feasibility");
  try {
    FindCheck("surogate_bound");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--check");
    EXPECT_NE(std::string(e.what()).find("surrogate_bound?"), std::string::npos) << e.what();
  }
}

TEST(RegistryTest, RunsACheckWithItsSeedAndTimesIt) {
  const CheckReport report = RunCheck(FindCheck("overestimation"), 7);
  EXPECT_EQ(report.name, "overestimation");
  EXPECT_EQ(report.seed, 7u);
  EXPECT_TRUE(report.must_hold);
  EXPECT_TRUE(report.passed) << report.FullText();
  EXPECT_GT(report.wall_seconds, 0.0);
}

TEST(RegistryTest, ACheckThatThrowsIsAFailedReport) {
  const CheckInfo broken{"broken", "throws", true,
                         [](std::uint64_t) -> CheckReport { throw std::runtime_error("boom"); }};
  const CheckReport report = RunCheck(broken, 0);
  EXPECT_FALSE(report.passed);
  EXPECT_NE(report.details.find("boom"), std::string::npos);
}

}  // namespace
}  // namespace rlsf::theory_checks
