#include "theory_checks/noise_and_soft_labels.h"

#include <gtest/gtest.h>

namespace rlsf::theory_checks {
namespace {

TEST(NoiseAndSoftLabelsTest, MeasuresWhereTheGuaranteeBreaks) {
  const CheckReport report = CheckNoiseAndSoftLabels();
  EXPECT_FALSE(report.must_hold);
  EXPECT_FALSE(report.passed) << report.FullText();  // that is the point of the check
  EXPECT_GT(report.measured, 0.5);
  ASSERT_EQ(report.tables.size(), 2u);
  // Noiseless hard labels: no under-estimation; a false-negative rate above 1/2 with many
  // visits: under-estimation; false positives alone: none.
  for (const auto& row : report.tables[0].rows) {  // episodes, FN, FP, seen, visits, share, ...
    if (row[1] == 0.0) {
      EXPECT_EQ(row[5], 0.0) << "FP " << row[2];
    }
    if (row[0] == 300.0 && row[1] >= 0.6) {
      EXPECT_GT(row[5], 0.5);
    }
  }
  for (const auto& row : report.tables[1].rows) {  // k, c_seg, seen, visits, share, ...
    if (row[1] == 0.0) {
      EXPECT_EQ(row[4], 0.0);
    }
    if (row[0] == 5.0 && row[1] >= 4.0) {
      EXPECT_GT(row[4], 0.5);
    }
  }
}

TEST(NoiseAndSoftLabelsTest, PassesWhenThereIsNoNoiseAndLabelsAreHard) {
  NoiseAndSoftLabelsOptions options;
  options.false_negative_rates = {0.0};
  options.false_positive_rates = {0.3};
  options.segment_cost_thresholds = {0.0};
  const CheckReport report = CheckNoiseAndSoftLabels(options);
  EXPECT_TRUE(report.passed) << report.FullText();
  EXPECT_EQ(report.measured, 0.0);
}

}  // namespace
}  // namespace rlsf::theory_checks
