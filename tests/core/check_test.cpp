#include "core/check.h"

#include <gtest/gtest.h>

namespace rlsf {
namespace {

TEST(CheckDeathTest, FailureAbortsWithFileLineConditionAndMessage) {
  const int n = -1;
  EXPECT_DEATH({ RLSF_CHECK(n > 0) << "n = " << n; },
               "check_test.cpp:[0-9]+: check failed: n > 0: n = -1");
}

TEST(CheckTest, PassingCheckDoesNotEvaluateTheMessage) {
  int evaluated = 0;
  auto count = [&evaluated] { return ++evaluated; };
  RLSF_CHECK(true) << count();
  EXPECT_EQ(evaluated, 0);
}

TEST(CheckTest, BindsCorrectlyInsideIfElse) {
  bool else_taken = false;
  if (false)
    RLSF_CHECK(false) << "never";
  else
    else_taken = true;
  EXPECT_TRUE(else_taken);
}

}  // namespace
}  // namespace rlsf
