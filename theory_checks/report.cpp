#include "theory_checks/report.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace rlsf::theory_checks {

const char* RelationSymbol(Relation relation) {
  return relation == Relation::kAtMost ? "<=" : ">=";
}

void CheckPart::Evaluate() {
  if (!std::isfinite(measured)) {
    passed = false;
  } else if (relation == Relation::kAtMost) {
    passed = measured <= bound + tolerance;
  } else {
    passed = measured >= bound - tolerance;
  }
}

CheckPart MakePart(std::string name, double measured, Relation relation, double bound,
                   double tolerance) {
  CheckPart part;
  part.name = std::move(name);
  part.measured = measured;
  part.relation = relation;
  part.bound = bound;
  part.tolerance = tolerance;
  part.Evaluate();
  return part;
}

std::string FormatNumber(double value, int digits) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  if (value == 0.0) return "0";
  const double magnitude = std::abs(value);
  if (magnitude >= 1e-3 && magnitude < 1e6) {
    // Fixed notation with `digits` significant digits, trailing zeros dropped.
    const int decimals =
        std::max(0, digits - 1 - static_cast<int>(std::floor(std::log10(magnitude))));
    std::string text = fmt::format("{:.{}f}", value, decimals);
    if (text.find('.') != std::string::npos) {
      while (text.back() == '0') text.pop_back();
      if (text.back() == '.') text.pop_back();
    }
    return text;
  }
  return fmt::format("{:.{}e}", value, std::max(digits - 1, 0));
}

std::string ReportTable::Format() const {
  const bool labelled = !row_labels.empty();
  std::vector<std::vector<std::string>> cells;
  cells.push_back({});
  if (labelled) cells.back().push_back(label_column);
  cells.back().insert(cells.back().end(), columns.begin(), columns.end());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    std::vector<std::string> line;
    if (labelled) line.push_back(i < row_labels.size() ? row_labels[i] : "");
    for (const double value : rows[i]) line.push_back(FormatNumber(value));
    cells.push_back(std::move(line));
  }
  std::vector<std::size_t> widths(cells.front().size(), 0);
  for (const auto& line : cells) {
    for (std::size_t j = 0; j < line.size() && j < widths.size(); ++j) {
      widths[j] = std::max(widths[j], line[j].size());
    }
  }
  std::string out = title + "\n";
  for (const auto& line : cells) {
    out += "  ";
    for (std::size_t j = 0; j < line.size() && j < widths.size(); ++j) {
      out += fmt::format("{:>{}}", line[j], widths[j]);
      out += j + 1 < line.size() ? "  " : "";
    }
    out += "\n";
  }
  return out;
}

void CheckReport::Finish() {
  passed = !parts.empty();
  for (const CheckPart& part : parts) passed = passed && part.passed;
  if (!parts.empty()) {
    measured = parts.front().measured;
    bound = parts.front().bound;
    tolerance = parts.front().tolerance;
    relation = parts.front().relation;
  }
}

std::string CheckReport::FullText() const {
  std::string out = details;
  if (!out.empty() && out.back() != '\n') out += "\n";
  for (const ReportTable& table : tables) out += table.Format();
  for (const CheckPart& part : parts) {
    out += fmt::format("  [{}] {}: {} {} {} (tolerance {})\n", part.passed ? "pass" : "FAIL",
                       part.name, FormatNumber(part.measured, 6), RelationSymbol(part.relation),
                       FormatNumber(part.bound, 6), FormatNumber(part.tolerance, 3));
  }
  return out;
}

}  // namespace rlsf::theory_checks
