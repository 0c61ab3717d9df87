#include "core/error.h"

#include <gtest/gtest.h>

namespace rlsf {
namespace {

TEST(InputErrorTest, MessageNamesFieldValueAndExpectation) {
  const InputError error("--episodes", "-3", "a positive integer");
  EXPECT_STREQ(error.what(), "--episodes: got '-3', expected a positive integer");
  EXPECT_EQ(error.field(), "--episodes");
  EXPECT_EQ(error.value(), "-3");
  EXPECT_EQ(error.expected(), "a positive integer");
}

TEST(InputErrorTest, FreeFormMessageIsKept) {
  const InputError error("data.csv:12: column 3: 'abc' is not a number");
  EXPECT_STREQ(error.what(), "data.csv:12: column 3: 'abc' is not a number");
  EXPECT_TRUE(error.field().empty());
}

TEST(NearestNameTest, SuggestsTheClosestKnownName) {
  const std::vector<std::string> known = {"learning_rate", "minibatch_size", "seed"};
  EXPECT_EQ(NearestName("learnig_rate", known), "learning_rate");
  EXPECT_EQ(NearestName("sed", known), "seed");
  EXPECT_EQ(NearestName("anything", {}), "");
}

TEST(JoinNamesTest, JoinsWithSeparator) {
  EXPECT_EQ(JoinNames({"a", "b", "c"}), "a, b, c");
  EXPECT_EQ(JoinNames({"a", "b"}, "|"), "a|b");
  EXPECT_EQ(JoinNames({}), "");
}

}  // namespace
}  // namespace rlsf
