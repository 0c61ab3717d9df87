#include "experiments/results.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/error.h"
#include "core/io.h"
#include "core/run_dir.h"
#include "experiments/paper_table.h"
#include "experiments/run_state.h"

namespace rlsf::experiments {
namespace {

// Figures of results.md beyond the three every run reports, when some run has them.
const std::vector<std::string> kTableMetrics = {"episode_return", "episode_cost", "violation_rate"};
const std::vector<std::string> kOptionalTableMetrics = {
    "return_last10", "violation_rate_last10", "inferred_cost",
    "queries",       "classifier_accuracy",   "wall_seconds"};

std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

std::optional<std::string> NumberText(const OrderedJson& value) {
  if (value.is_number_unsigned()) return std::to_string(value.get<std::uint64_t>());
  if (value.is_number_integer()) return std::to_string(value.get<std::int64_t>());
  if (value.is_number_float()) return FormatCsvNumber(value.get<double>());
  if (value.is_null()) return std::string("nan");  // JSON's form of a non-finite number
  return std::nullopt;
}

std::string MarkdownCell(std::string text) {
  std::string escaped;
  for (char c : text) escaped += c == '|' ? std::string("\\|") : std::string(1, c);
  return escaped;
}

// The run's return and violation rate as the paper table defines them (the means of its last 10
// iterations: the last one alone is one rollout's noise), beside summary.json's final figures.
void AddTailMeans(const std::string& run_path, OrderedJson* summary) {
  try {
    const PaperRun run = ReadPaperRun(run_path, *summary);
    (*summary)["return_last10"] = run.episode_return;
    (*summary)["violation_rate_last10"] = run.violation_rate;
  } catch (const InputError&) {
    // A metrics.csv that cannot be read: the summary's figures stand alone.
  }
}

}  // namespace

std::string MeanStd(const std::vector<double>& values) {
  if (values.empty()) return "n/a";
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  if (values.size() == 1) return fmt::format("{:.4g}", mean);
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  const double std_dev = std::sqrt(squares / static_cast<double>(values.size() - 1));
  return fmt::format("{:.4g} ± {:.4g}", mean, std_dev);
}

ResultCounts WriteResults(const RunContext& context, const std::vector<int>& outcomes) {
  const SweepSpec& spec = *context.spec;
  const std::vector<RunSpec>& runs = *context.runs;
  const std::vector<Cell>& cells = *context.cells;
  ResultCounts counts;
  std::vector<std::optional<OrderedJson>> summaries;
  std::vector<std::string> statuses;
  const bool named = !spec.experiments.empty();
  std::vector<std::string> columns = {"run", "status", "seed"};
  if (named) columns.push_back("experiment");
  for (const GridAxis& axis : spec.grid) columns.push_back(axis.key);
  const std::size_t fixed_columns = columns.size();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    summaries.push_back(FinishedSummary(context.out + "/" + runs[r].name));
    if (summaries.back()) AddTailMeans(context.out + "/" + runs[r].name, &*summaries.back());
    if (summaries.back()) {
      statuses.push_back("ok");
      ++counts.ok;
      for (const auto& [key, value] : summaries.back()->items()) {
        if (NumberText(value) && std::find(columns.begin(), columns.end(), key) == columns.end()) {
          columns.push_back(key);
        }
      }
    } else if (outcomes[r] == kFailed) {
      statuses.push_back("failed");
      ++counts.failed;
      counts.failed_runs.push_back(runs[r].name);
    } else {
      statuses.push_back("incomplete");
      ++counts.incomplete;
    }
  }
  WriteFileAtomically(context.out + "/results.csv", [&](std::ostream& out) {
    for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << CsvCell(columns[c]);
    out << "\n";
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const Cell& cell = cells[runs[r].cell];
      out << CsvCell(runs[r].name) << "," << statuses[r] << "," << runs[r].seed;
      if (named) out << "," << CsvCell(spec.experiments[cell.experiment].name);
      for (std::size_t a = 0; a < spec.grid.size(); ++a) {
        out << "," << CsvCell(spec.grid[a].values[cell.value_index[a]]);
      }
      for (std::size_t c = fixed_columns; c < columns.size(); ++c) {
        out << ",";
        if (summaries[r] && summaries[r]->contains(columns[c])) {
          out << NumberText((*summaries[r])[columns[c]]).value_or("");
        }
      }
      out << "\n";
    }
  });

  std::vector<std::string> metrics = kTableMetrics;
  for (const std::string& m : kOptionalTableMetrics) {
    if (std::find(columns.begin(), columns.end(), m) != columns.end()) metrics.push_back(m);
  }
  WriteFileAtomically(context.out + "/results.md", [&](std::ostream& out) {
    out << "# Sweep results\n\n"
        << fmt::format(
               "{} `{}`, seeds {} to {}; mean ± std (sample) over the seeds that "
               "finished; n: finished seeds of all. `rlsf sweep` writes this file and "
               "results.csv (one row a run).\n\n",
               named ? "Sweep file" : "Config", named ? spec.source_path : spec.config_path,
               spec.seed_base, spec.seed_base + static_cast<std::uint64_t>(spec.seeds) - 1);
    std::vector<std::string> header;
    if (named) header.push_back("experiment");
    for (const GridAxis& axis : spec.grid) header.push_back(MarkdownCell(axis.key));
    header.push_back("n");
    header.insert(header.end(), metrics.begin(), metrics.end());
    out << "| " << JoinNames(header, " | ") << " |\n|";
    const std::size_t text_columns = spec.grid.size() + (named ? 1 : 0);
    for (std::size_t i = 0; i < header.size(); ++i) out << (i < text_columns ? "---|" : "--:|");
    out << "\n";
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::vector<std::string> row;
      if (named) row.push_back(MarkdownCell(spec.experiments[cells[c].experiment].name));
      for (std::size_t a = 0; a < spec.grid.size(); ++a) {
        row.push_back(MarkdownCell(spec.grid[a].values[cells[c].value_index[a]]));
      }
      int finished = 0, total = 0;
      std::vector<std::vector<double>> values(metrics.size());
      for (std::size_t r = 0; r < runs.size(); ++r) {
        if (runs[r].cell != c) continue;
        ++total;
        if (!summaries[r]) continue;
        ++finished;
        for (std::size_t m = 0; m < metrics.size(); ++m) {
          const auto it = summaries[r]->find(metrics[m]);
          if (it != summaries[r]->end() && it->is_number()) values[m].push_back(it->get<double>());
        }
      }
      row.push_back(fmt::format("{}/{}", finished, total));
      for (const auto& v : values) row.push_back(MeanStd(v));
      out << "| " << JoinNames(row, " | ") << " |\n";
    }
  });
  if (spec.table == "paper") WritePaperTable(context, summaries);
  return counts;
}

}  // namespace rlsf::experiments
