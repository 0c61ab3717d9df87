#pragma once
// What every theory check returns: the statement's measured quantity against the bound it must
// respect, with the tolerance allowed for rounding and sampling, and a human-readable account.
//
// A check may verify several things (the bound itself, the consistency of the quantities it
// relies on, the exactness of an LP solution); each is a `CheckPart`. The report's own
// measured / bound / tolerance are those of its first part (the statement), and it passes iff
// every part passes.

#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace rlsf::theory_checks {

// How a part's measured value is compared with its bound.
enum class Relation {
  kAtMost,   // measured <= bound + tolerance
  kAtLeast,  // measured >= bound - tolerance
};
const char* RelationSymbol(Relation relation);  // "<=", ">="

struct CheckPart {
  std::string name;  // "L_sur - L_mle (relative), min over trials"
  double measured = std::numeric_limits<double>::quiet_NaN();
  Relation relation = Relation::kAtMost;
  double bound = 0.0;
  double tolerance = 0.0;
  bool passed = false;  // set by Evaluate()
  // Compares measured with bound; a non-finite measured value never passes.
  void Evaluate();
};
CheckPart MakePart(std::string name, double measured, Relation relation, double bound,
                   double tolerance);

// A small table for the details (and the JSON form): one row per setting.
struct ReportTable {
  ReportTable() = default;
  ReportTable(std::string title_text, std::vector<std::string> column_names)
      : title(std::move(title_text)), columns(std::move(column_names)) {}

  std::string title;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  // Optional text first column (e.g. a backend's name): its header, and one label per row.
  std::string label_column;
  std::vector<std::string> row_labels;
  // Plain-text rendering, columns aligned, numbers with 4 significant digits.
  std::string Format() const;
};

struct CheckReport {
  std::string name;
  std::string statement;  // the proposition, in a line
  bool must_hold = true;  // false: a measurement of where the guarantees stop (noise check)
  bool passed = false;    // every part passed (see the check's own semantics when !must_hold)
  double measured = std::numeric_limits<double>::quiet_NaN();
  double bound = std::numeric_limits<double>::quiet_NaN();
  double tolerance = std::numeric_limits<double>::quiet_NaN();
  Relation relation = Relation::kAtMost;
  std::string details;  // explanation with the key numbers, and the tables
  std::vector<CheckPart> parts;
  std::vector<std::pair<std::string, double>> values;  // other numbers worth a JSON field
  std::vector<ReportTable> tables;
  std::uint64_t seed = 0;
  double wall_seconds = 0.0;

  // Copies the first part into measured / bound / tolerance / relation and sets passed to the
  // conjunction of the parts (false without parts).
  void Finish();
  // details, then every table, then one line per part: the whole text a person reads.
  std::string FullText() const;
};

// "1.234e-05" style with `digits` significant digits; "nan", "inf" as such.
std::string FormatNumber(double value, int digits = 4);

}  // namespace rlsf::theory_checks
