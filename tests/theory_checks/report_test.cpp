#include "theory_checks/report.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rlsf::theory_checks {
namespace {

TEST(ReportTest, PartsCompareWithTheirTolerance) {
  EXPECT_TRUE(MakePart("a", 1e-7, Relation::kAtMost, 0.0, 1e-6).passed);
  EXPECT_FALSE(MakePart("a", 2e-6, Relation::kAtMost, 0.0, 1e-6).passed);
  EXPECT_TRUE(MakePart("b", -1e-13, Relation::kAtLeast, 0.0, 1e-12).passed);
  EXPECT_FALSE(MakePart("b", -1e-11, Relation::kAtLeast, 0.0, 1e-12).passed);
  // A measurement that did not produce a number never passes.
  EXPECT_FALSE(MakePart("c", NAN, Relation::kAtMost, 0.0, 1.0).passed);
  EXPECT_FALSE(MakePart("c", INFINITY, Relation::kAtMost, 0.0, 1.0).passed);
  EXPECT_FALSE(MakePart("c", -INFINITY, Relation::kAtLeast, 0.0, 1.0).passed);
}

TEST(ReportTest, FinishTakesTheFirstPartAndRequiresAll) {
  CheckReport report;
  report.Finish();
  EXPECT_FALSE(report.passed);  // no parts: nothing verified
  report.parts.push_back(MakePart("first", 0.5, Relation::kAtMost, 1.0, 0.0));
  report.parts.push_back(MakePart("second", 3.0, Relation::kAtLeast, 2.0, 0.0));
  report.Finish();
  EXPECT_TRUE(report.passed);
  EXPECT_EQ(report.measured, 0.5);
  EXPECT_EQ(report.bound, 1.0);
  EXPECT_EQ(report.relation, Relation::kAtMost);
  report.parts.push_back(MakePart("third", 3.0, Relation::kAtMost, 2.0, 0.0));
  report.Finish();
  EXPECT_FALSE(report.passed);
  EXPECT_NE(report.FullText().find("[FAIL] third"), std::string::npos);
}

TEST(ReportTest, FormatsNumbersAndTables) {
  EXPECT_EQ(FormatNumber(0.0), "0");
  EXPECT_EQ(FormatNumber(1.5), "1.5");
  EXPECT_EQ(FormatNumber(1234.5678), "1235");
  EXPECT_EQ(FormatNumber(1.5e-7), "1.500e-07");
  EXPECT_EQ(FormatNumber(NAN), "nan");
  EXPECT_EQ(FormatNumber(-INFINITY), "-inf");
  ReportTable table("t", {"x", "y"});
  table.label_column = "name";
  table.rows = {{1.0, 2.0}, {3.0, 0.25}};
  table.row_labels = {"a", "bb"};
  const std::string text = table.Format();
  EXPECT_NE(text.find("name"), std::string::npos);
  EXPECT_NE(text.find("bb"), std::string::npos);
  EXPECT_NE(text.find("0.25"), std::string::npos);
}

}  // namespace
}  // namespace rlsf::theory_checks
