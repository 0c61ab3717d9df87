// rlsf theory [--check NAME]... [--seed S] [--json] [--details] [--out report.md|report.json]
//
// Runs the theory checks (theory_checks/registry.h: the paper's propositions verified
// numerically) and prints a table, or with --json a list of the reports. --out also writes the
// whole account, Markdown (or JSON when the name ends in .json), atomically. The exit status is
// 1 when a check that must hold fails; the noise check is a measurement and never counts.

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/json_util.h"
#include "core/error.h"
#include "core/io.h"
#include "theory_checks/registry.h"

namespace rlsf::apps {
namespace {

using nlohmann::json;
using theory_checks::CheckPart;
using theory_checks::CheckReport;
using theory_checks::FormatNumber;
using theory_checks::RelationSymbol;
using theory_checks::ReportTable;

struct TheoryFlags {
  std::vector<std::string> checks;  // empty: all
  std::uint64_t seed = 0;
  bool json = false;
  bool details = false;
  std::string out;
};

json PartJson(const CheckPart& part) {
  return {{"name", part.name},
          {"measured", Number(part.measured)},
          {"relation", RelationSymbol(part.relation)},
          {"bound", Number(part.bound)},
          {"tolerance", Number(part.tolerance)},
          {"passed", part.passed}};
}

json TableJson(const ReportTable& table) {
  json rows = json::array();
  for (const std::vector<double>& row : table.rows) {
    json cells = json::array();
    for (const double value : row) cells.push_back(Number(value));
    rows.push_back(cells);
  }
  json out = {{"title", table.title}, {"columns", table.columns}, {"rows", rows}};
  if (!table.row_labels.empty()) {
    out["label_column"] = table.label_column;
    out["row_labels"] = table.row_labels;
  }
  return out;
}

json ReportJson(const CheckReport& report) {
  json parts = json::array(), tables = json::array(), values = json::object();
  for (const CheckPart& part : report.parts) parts.push_back(PartJson(part));
  for (const ReportTable& table : report.tables) tables.push_back(TableJson(table));
  for (const auto& [key, value] : report.values) values[key] = Number(value);
  return {{"name", report.name},
          {"statement", report.statement},
          {"must_hold", report.must_hold},
          {"passed", report.passed},
          {"measured", Number(report.measured)},
          {"relation", RelationSymbol(report.relation)},
          {"bound", Number(report.bound)},
          {"tolerance", Number(report.tolerance)},
          {"details", report.details},
          {"parts", parts},
          {"values", values},
          {"tables", tables},
          {"seed", report.seed},
          {"wall_seconds", report.wall_seconds}};
}

std::string Verdict(const CheckReport& report) {
  if (report.must_hold) return report.passed ? "pass" : "FAIL";
  return report.passed ? "held" : "broken";  // a measurement: did the guarantee survive?
}

// The summary table: one line a check.
std::string SummaryTable(const std::vector<CheckReport>& reports) {
  std::string out =
      fmt::format("{:<22} {:<9} {:<7} {:>12} {:>2} {:>10} {:>10} {:>8}\n", "check", "must hold",
                  "result", "measured", "", "bound", "tolerance", "seconds");
  for (const CheckReport& r : reports) {
    out += fmt::format("{:<22} {:<9} {:<7} {:>12} {:>2} {:>10} {:>10} {:>8.2f}\n", r.name,
                       r.must_hold ? "yes" : "no", Verdict(r), FormatNumber(r.measured),
                       RelationSymbol(r.relation), FormatNumber(r.bound),
                       FormatNumber(r.tolerance, 3), r.wall_seconds);
  }
  return out;
}

std::string Footer(const std::vector<CheckReport>& reports) {
  int must = 0, passed = 0;
  std::string measurements;
  for (const CheckReport& r : reports) {
    if (r.must_hold) {
      ++must;
      passed += r.passed;
    } else {
      measurements += fmt::format(
          "{} is a measurement of where the guarantees stop (result 'broken' = c* >= c failed "
          "somewhere, as expected); it does not affect the exit status.\n",
          r.name);
    }
  }
  return fmt::format("{} of {} must-hold checks passed.\n", passed, must) + measurements;
}

std::string Markdown(const std::vector<CheckReport>& reports, std::uint64_t seed) {
  std::string out = fmt::format("# rlsf theory (seed {})\n\n", seed);
  out += "| check | must hold | result | measured | | bound | tolerance | seconds |\n";
  out += "|---|---|---|---|---|---|---|---|\n";
  for (const CheckReport& r : reports) {
    out += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {:.2f} |\n", r.name,
                       r.must_hold ? "yes" : "no", Verdict(r), FormatNumber(r.measured),
                       RelationSymbol(r.relation), FormatNumber(r.bound),
                       FormatNumber(r.tolerance, 3), r.wall_seconds);
  }
  out += "\n" + Footer(reports);
  for (const CheckReport& r : reports) {
    out += fmt::format("\n## {}\n\n{}\n\n```\n", r.name, r.statement);
    out += r.FullText();
    out += "```\n";
  }
  return out;
}

int RunTheory(const TheoryFlags& flags) {
  std::vector<const theory_checks::CheckInfo*> selected;
  if (flags.checks.empty()) {
    for (const theory_checks::CheckInfo& check : theory_checks::Checks()) {
      selected.push_back(&check);
    }
  } else {
    for (const std::string& name : flags.checks) {
      selected.push_back(&theory_checks::FindCheck(name, "--check"));
    }
  }
  std::vector<CheckReport> reports;
  for (const theory_checks::CheckInfo* check : selected) {
    reports.push_back(theory_checks::RunCheck(*check, flags.seed));
  }
  json list = json::array();
  for (const CheckReport& report : reports) list.push_back(ReportJson(report));
  if (flags.json) {
    std::cout << list.dump(2) << "\n";
  } else {
    std::cout << SummaryTable(reports) << Footer(reports);
    if (flags.details) {
      for (const CheckReport& r : reports) {
        std::cout << "\n== " << r.name << ": " << r.statement << "\n" << r.FullText();
      }
    }
  }
  if (!flags.out.empty()) {
    const bool as_json = flags.out.size() >= 5 && flags.out.ends_with(".json");
    WriteFileAtomically(flags.out, [&](std::ostream& stream) {
      stream << (as_json ? list.dump(2) + "\n" : Markdown(reports, flags.seed));
    });
  }
  int failed = 0;
  for (const CheckReport& report : reports) failed += report.must_hold && !report.passed;
  return failed == 0 ? 0 : 1;
}

}  // namespace

void AddTheoryCommands(CLI::App& app, Action& action) {
  auto flags = std::make_shared<TheoryFlags>();
  CLI::App* theory =
      app.add_subcommand("theory", "Check the paper's propositions numerically (theory_checks/)");
  theory->add_option("--check", flags->checks,
                     "Run only this check (repeatable): " + JoinNames(theory_checks::CheckNames()));
  theory->add_option("--seed", flags->seed, "Seed of every random draw (default 0)");
  theory->add_flag("--json", flags->json, "Print the reports as a JSON list");
  theory->add_flag("--details", flags->details, "Print each check's explanation and tables");
  theory->add_option("--out", flags->out,
                     "Also write the full report: Markdown, or JSON if the name ends in .json");
  theory->callback([&action, flags] { action = [flags] { return RunTheory(*flags); }; });
}

}  // namespace rlsf::apps
