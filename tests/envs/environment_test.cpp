// Observation parts by name: indices in the order named, "lidars" for every lidar, and unknown
// names refused with the task's parts listed.

#include "envs/environment.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace rlsf::envs {
namespace {

Spec TwoLidars() {
  Spec spec;
  spec.name = "toy";
  AppendObservationPart("gyro", 3, &spec.observation_parts);
  AppendObservationPart("goal_lidar", 2, &spec.observation_parts);
  AppendObservationPart("magnetometer", 3, &spec.observation_parts);
  AppendObservationPart("hazards_lidar", 2, &spec.observation_parts);
  return spec;
}

TEST(ObservationParts, AppendedPartsFollowEachOther) {
  const Spec spec = TwoLidars();
  ASSERT_EQ(spec.observation_parts.size(), 4u);
  EXPECT_EQ(spec.observation_parts[1].offset, 3);
  EXPECT_EQ(spec.observation_parts[3].offset, 8);
  EXPECT_EQ(spec.observation_parts[3].size, 2);
}

TEST(ObservationParts, NamesGiveTheirIndicesInTheOrderNamed) {
  const Spec spec = TwoLidars();
  EXPECT_EQ(ObservationIndices(spec, {"magnetometer", "gyro"}, "f"),
            (std::vector<int>{5, 6, 7, 0, 1, 2}));
  EXPECT_EQ(ObservationIndices(spec, {"lidars"}, "f"), (std::vector<int>{3, 4, 8, 9}));
  EXPECT_EQ(ObservationIndices(spec, {"hazards_lidar", "magnetometer"}, "f"),
            (std::vector<int>{8, 9, 5, 6, 7}));
}

TEST(ObservationParts, AnUnknownNameListsTheTasksParts) {
  try {
    ObservationIndices(TwoLidars(), {"gyro", "compass"}, "cost_model.feature_parts");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "cost_model.feature_parts");
    EXPECT_EQ(e.value(), "compass");
    EXPECT_EQ(e.expected(),
              "one of the parts of toy's observation: gyro, goal_lidar, magnetometer, "
              "hazards_lidar, or lidars (every *_lidar part)");
  }
  Spec none;
  none.name = "pendulum";
  try {
    ObservationIndices(none, {"lidars"}, "f");
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pendulum declares none"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace rlsf::envs
