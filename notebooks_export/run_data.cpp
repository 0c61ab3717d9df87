#include "notebooks_export/run_data.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/config.h"
#include "core/error.h"
#include "core/io.h"
#include "core/run_dir.h"

namespace rlsf::notebooks_export {
namespace {

namespace fs = std::filesystem;

const char kRunFiles[] = "a run folder (config.yaml, metrics.csv, summary.json)";

// Top-level config keys a sweep may vary; every other grid key is dotted (constraint.cost_limit).
bool IsGridKey(const std::string& column) {
  return column.find('.') != std::string::npos || column == "algorithm" || column == "preset" ||
         column == "threads";
}

std::string NormalisedPath(const std::string& path) {
  std::string normal = fs::path(path).lexically_normal().string();
  while (normal.size() > 1 && normal.back() == '/') normal.pop_back();
  return normal;
}

std::string FolderName(const std::string& normal_path) {
  const fs::path name = fs::path(normal_path).filename();
  if (!name.empty() && name != "." && name != "..") return name.string();
  std::error_code error;
  const fs::path absolute = fs::weakly_canonical(fs::absolute(normal_path), error);
  return error || absolute.filename().empty() ? normal_path : absolute.filename().string();
}

void RequireFolder(const std::string& path, const std::string& field) {
  std::error_code error;
  if (!fs::exists(path, error)) throw InputError(field, path, "an existing folder (not found)");
  if (!fs::is_directory(path, error)) throw InputError(field, path, "a folder, not a file");
}

std::optional<double> ParseNumber(const std::optional<std::string>& text) {
  if (!text) return std::nullopt;
  double value = 0.0;
  if (!ParseCell(*text, &value) || text->empty()) return std::nullopt;
  return value;
}

// results.csv quotes a cell that holds a comma, a quote or a newline ("runs/a=1,b=2/seed_1"), as
// RFC 4180 does: core's CsvReader (numbers and identifiers only) does not read those.
class QuotedCsvReader {
 public:
  explicit QuotedCsvReader(const std::string& path) : path_(path), stream_(path) {
    if (!stream_) throw InputError(path, "cannot be opened", "a readable file");
  }

  // The next non-empty record; false at the end of the file.
  bool Next() {
    std::string line;
    while (std::getline(stream_, line)) {
      line_number_ = ++lines_read_;
      if (!line.empty() && line.back() == '\r') line.pop_back();
      if (line.find_first_not_of(" \t") == std::string::npos) continue;
      cells_.assign(1, "");
      bool quoted = false;
      for (std::size_t i = 0;; ++i) {
        if (i == line.size()) {
          if (!quoted) break;
          // A quoted newline: the record goes on on the next line.
          if (!std::getline(stream_, line)) Fail("a quoted cell is not closed");
          ++lines_read_;
          if (!line.empty() && line.back() == '\r') line.pop_back();
          cells_.back() += '\n';
          i = static_cast<std::size_t>(-1);
          continue;
        }
        const char c = line[i];
        if (quoted) {
          if (c != '"') {
            cells_.back() += c;
          } else if (i + 1 < line.size() && line[i + 1] == '"') {
            cells_.back() += '"';
            ++i;
          } else {
            quoted = false;
          }
        } else if (c == '"') {
          quoted = true;
        } else if (c == ',') {
          cells_.emplace_back();
        } else {
          cells_.back() += c;
        }
      }
      return true;
    }
    return false;
  }

  const std::vector<std::string>& cells() const { return cells_; }
  int line_number() const { return line_number_; }
  void ExpectCells(std::size_t count) const {
    if (cells_.size() != count) {
      Fail("expected " + std::to_string(count) + " columns, found " +
           std::to_string(cells_.size()));
    }
  }
  // An InputError "path:line: column N (name): message", as CsvReader's.
  [[noreturn]] void Fail(const std::string& message, int column = -1,
                         std::string_view column_name = "") const {
    std::string where = path_ + ":" + std::to_string(line_number_);
    if (column >= 0) {
      where += ": column " + std::to_string(column + 1);
      if (!column_name.empty()) where += " (" + std::string(column_name) + ")";
    }
    throw InputError(where + ": " + message);
  }

 private:
  std::string path_;
  std::ifstream stream_;
  std::vector<std::string> cells_;
  int line_number_ = 0;
  int lines_read_ = 0;
};

// The grid keys rlsf sweep records in sweep.json ({"grid": [{"key": ...}, ...]}); none when the
// file is absent or has no such list (results.csv's columns then tell).
std::vector<std::string> DeclaredGridKeys(const std::string& path) {
  std::vector<std::string> keys;
  std::error_code error;
  if (!fs::is_regular_file(path, error)) return keys;
  try {
    const nlohmann::json json = nlohmann::json::parse(ReadTextFile(path));
    for (const nlohmann::json& axis : json.at("grid")) keys.push_back(axis.at("key"));
  } catch (const std::exception&) {
    keys.clear();
  }
  return keys;
}

RunConfig ReadConfig(const std::string& path) {
  config::Source source;
  source.AddYamlFile(path);
  RunConfig run_config;
  run_config.algorithm = source.FindScalar("algorithm").value_or("");
  run_config.env_name = source.FindScalar("env.name").value_or("");
  run_config.seed = source.FindScalar("seed").value_or("");
  run_config.cost_limit = ParseNumber(source.FindScalar("constraint.cost_limit")).value_or(kNaN);
  run_config.threshold_bonus = ParseNumber(source.FindScalar("constraint.threshold_bonus"));
  run_config.classifier_solver = source.FindScalar("classifier.solver").value_or("");
  run_config.update_solver = source.FindScalar("update.solver").value_or("");
  for (const config::Assignment& a : source.assignments()) {
    if (a.key == "seed") continue;
    run_config.identity_without_seed += a.key + "=" + a.value.Text() + "\n";
  }
  return run_config;
}

// The header must name each column once; `required` must be among them.
template <typename Reader>
void CheckHeader(const Reader& reader, const std::vector<std::string>& required) {
  std::set<std::string_view> seen;
  for (std::size_t c = 0; c < reader.cells().size(); ++c) {
    const std::string_view name = reader.cells()[c];
    if (name.empty()) reader.Fail("an empty column name", static_cast<int>(c));
    if (!seen.insert(name).second) {
      reader.Fail("column name '" + std::string(name) + "' given twice", static_cast<int>(c));
    }
  }
  for (const std::string& name : required) {
    if (!seen.contains(name)) {
      std::vector<std::string> found;
      for (const auto& cell : reader.cells()) found.emplace_back(cell);
      reader.Fail("the header has no " + name + " column (found " + JoinNames(found, ",") + ")");
    }
  }
}

Table ReadMetrics(const std::string& path, bool* torn_last_row) {
  CsvReader reader(path);
  if (!reader.Next()) {
    throw InputError(path, "an empty file", "a header line (iteration,env_steps,...) and rows");
  }
  CheckHeader(reader, {"env_steps"});
  Table table;
  for (const std::string_view name : reader.cells()) table.columns.emplace_back(name);
  table.values.resize(table.columns.size());
  // A crash loses at most the row being written: a short last line is skipped, any other is bad.
  std::optional<int> short_line;
  while (reader.Next()) {
    if (short_line) {
      throw InputError(path + ":" + std::to_string(*short_line) + ": expected " +
                       std::to_string(table.columns.size()) + " columns, found fewer");
    }
    if (reader.cells().size() < table.columns.size()) {
      short_line = reader.line_number();
      continue;
    }
    reader.ExpectCells(table.columns.size());
    for (std::size_t c = 0; c < table.columns.size(); ++c) {
      double value = 0.0;
      if (!ParseCell(reader.cells()[c], &value)) {
        reader.Fail("'" + std::string(reader.cells()[c]) + "' is not a number", static_cast<int>(c),
                    table.columns[c]);
      }
      table.values[c].push_back(value);
    }
  }
  *torn_last_row = short_line.has_value();
  return table;
}

RunSummary ReadSummary(const std::string& path) {
  RunSummary summary;
  std::error_code error;
  if (!fs::exists(path, error)) return summary;
  VerifyFileChecksum(path, {kRunSummaryFormat});
  nlohmann::json json;
  try {
    json = nlohmann::json::parse(ReadTextFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, std::string("invalid JSON (") + e.what() + ")", "a JSON object");
  }
  if (!json.is_object()) throw InputError(path, json.type_name(), "a JSON object");
  summary.present = true;
  for (const auto& [key, value] : json.items()) {
    if (value.is_boolean()) {
      if (key == "finished") summary.finished = value.get<bool>();
      summary.numbers.emplace_back(key, value.get<bool>() ? 1.0 : 0.0);
    } else if (value.is_number()) {
      summary.numbers.emplace_back(key, value.get<double>());
    } else if (value.is_null()) {
      summary.numbers.emplace_back(key, kNaN);
    }
  }
  return summary;
}

}  // namespace

const std::vector<double>* Table::Find(std::string_view name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  return it == columns.end() ? nullptr : &values[static_cast<std::size_t>(it - columns.begin())];
}

std::optional<double> RunSummary::Find(std::string_view name) const {
  for (const auto& [key, value] : numbers) {
    if (key == name) return value;
  }
  return std::nullopt;
}

double RunData::Final(std::string_view key) const {
  if (const std::optional<double> value = summary.Find(key); value && !std::isnan(*value)) {
    return *value;
  }
  const std::vector<double>* column = metrics.Find(key);
  return column == nullptr || column->empty() ? kNaN : column->back();
}

std::optional<std::size_t> SweepData::GridKeyIndex(std::string_view key) const {
  const auto it = std::find(grid_keys.begin(), grid_keys.end(), key);
  if (it == grid_keys.end()) return std::nullopt;
  return static_cast<std::size_t>(it - grid_keys.begin());
}

std::optional<std::size_t> SweepData::ValueIndex(std::string_view column) const {
  const auto it = std::find(value_columns.begin(), value_columns.end(), column);
  if (it == value_columns.end()) return std::nullopt;
  return static_cast<std::size_t>(it - value_columns.begin());
}

std::vector<GridCell> GroupByCell(const SweepData& sweep) {
  std::vector<GridCell> cells;
  std::map<std::vector<std::string>, std::size_t> index;
  for (std::size_t r = 0; r < sweep.rows.size(); ++r) {
    const SweepRow& row = sweep.rows[r];
    const auto [it, added] = index.emplace(row.grid_values, cells.size());
    if (added) cells.push_back(GridCell{row.grid_values, {}, 0});
    GridCell& cell = cells[it->second];
    if (row.ok()) {
      cell.ok_rows.push_back(r);
    } else {
      ++cell.not_ok;
    }
  }
  return cells;
}

Stats Summarize(const std::vector<double>& values) {
  Stats stats;
  double sum = 0.0;
  for (const double v : values) {
    if (!std::isfinite(v)) continue;
    sum += v;
    ++stats.count;
  }
  if (stats.count == 0) return stats;
  stats.mean = sum / stats.count;
  if (stats.count < 2) return stats;
  double squares = 0.0;
  for (const double v : values) {
    if (std::isfinite(v)) squares += (v - stats.mean) * (v - stats.mean);
  }
  stats.std = std::sqrt(squares / (stats.count - 1));
  return stats;
}

bool ParseCell(std::string_view cell, double* value) {
  if (cell.empty()) {
    *value = kNaN;
    return true;
  }
  if (cell == "true" || cell == "false") {
    *value = cell == "true" ? 1.0 : 0.0;
    return true;
  }
  // from_chars takes no leading '+'; it reads "nan", "-nan", "inf", "-inf".
  if (cell.front() == '+') cell.remove_prefix(1);
  const char* end = cell.data() + cell.size();
  const auto [pointer, error] = std::from_chars(cell.data(), end, *value);
  return error == std::errc() && pointer == end;
}

FolderKind Classify(const std::string& path) {
  std::error_code error;
  if (!fs::is_directory(path, error)) return FolderKind::kMissing;
  if (fs::exists(fs::path(path) / "results.csv", error)) return FolderKind::kSweep;
  if (fs::exists(fs::path(path) / "config.yaml", error) ||
      fs::exists(fs::path(path) / "metrics.csv", error)) {
    return FolderKind::kRun;
  }
  return FolderKind::kNeither;
}

RunData ReadRun(const std::string& path, const std::string& field) {
  RequireFolder(path, field);
  RunData run;
  run.path = NormalisedPath(path);
  run.name = FolderName(run.path);
  const fs::path folder(run.path);
  for (const char* file : {"config.yaml", "metrics.csv"}) {
    std::error_code error;
    if (!fs::is_regular_file(folder / file, error)) {
      throw InputError(field, path, std::string(kRunFiles) + ": " + file + " is missing");
    }
  }
  run.config = ReadConfig((folder / "config.yaml").string());
  run.metrics = ReadMetrics((folder / "metrics.csv").string(), &run.torn_last_row);
  run.summary = ReadSummary((folder / "summary.json").string());
  return run;
}

SweepData ReadSweep(const std::string& path, const std::string& field) {
  RequireFolder(path, field);
  SweepData sweep;
  sweep.path = NormalisedPath(path);
  sweep.name = FolderName(sweep.path);
  const fs::path folder(sweep.path);
  const std::string results = (folder / "results.csv").string();
  std::error_code error;
  if (!fs::is_regular_file(results, error)) {
    throw InputError(field, path, "a sweep folder (results.csv and runs/): results.csv is missing");
  }
  QuotedCsvReader reader(results);
  if (!reader.Next()) {
    throw InputError(results, "an empty file", "a header line run,status,seed,<grid keys>,...");
  }
  CheckHeader(reader, {});
  const std::vector<std::string> header = reader.cells();
  const std::vector<std::string> leading = {"run", "status", "seed"};
  if (header.size() < leading.size() ||
      !std::equal(leading.begin(), leading.end(), header.begin())) {
    reader.Fail("the header starts with '" + JoinNames(header, ",") +
                "', expected run,status,seed,<grid keys>,<summary keys>");
  }
  std::size_t c = leading.size();
  const std::vector<std::string> declared = DeclaredGridKeys((folder / "sweep.json").string());
  const bool declared_fits =
      !declared.empty() && header.size() >= c + declared.size() &&
      std::equal(declared.begin(), declared.end(), header.begin() + static_cast<std::ptrdiff_t>(c));
  if (declared_fits) {
    sweep.grid_keys = declared;
    c += declared.size();
  }
  for (; !declared_fits && c < header.size() && IsGridKey(header[c]); ++c) {
    sweep.grid_keys.push_back(header[c]);
  }
  for (; c < header.size(); ++c) {
    if (IsGridKey(header[c])) {
      reader.Fail("grid key '" + header[c] + "' after the summary keys", static_cast<int>(c));
    }
    sweep.value_columns.push_back(header[c]);
  }
  const std::size_t first_value = leading.size() + sweep.grid_keys.size();
  while (reader.Next()) {
    reader.ExpectCells(header.size());
    SweepRow row;
    row.line = reader.line_number();
    row.run = std::string(reader.cells()[0]);
    row.status = std::string(reader.cells()[1]);
    row.seed = std::string(reader.cells()[2]);
    if (row.status != "ok" && row.status != "failed" && row.status != "incomplete") {
      reader.Fail("status '" + row.status + "', expected ok, failed or incomplete", 1, "status");
    }
    if (row.run.empty()) reader.Fail("an empty run folder", 0, "run");
    for (std::size_t g = 0; g < sweep.grid_keys.size(); ++g) {
      row.grid_values.emplace_back(reader.cells()[leading.size() + g]);
    }
    for (std::size_t v = 0; v < sweep.value_columns.size(); ++v) {
      double value = kNaN;
      const std::string& cell = reader.cells()[first_value + v];
      if (!ParseCell(cell, &value)) {
        if (row.ok()) {
          reader.Fail("'" + cell + "' is not a number", static_cast<int>(first_value + v),
                      sweep.value_columns[v]);
        }
        value = kNaN;  // a failed or incomplete run's cells may hold anything
      }
      row.values.push_back(value);
    }
    sweep.rows.push_back(std::move(row));
  }
  for (std::size_t r = 0; r < sweep.rows.size(); ++r) {
    const SweepRow& row = sweep.rows[r];
    if (!row.ok()) continue;
    const std::string run_path = (folder / row.run).string();
    if (Classify(run_path) != FolderKind::kRun) {
      throw InputError(results + ":" + std::to_string(row.line) + ": column 1 (run)", row.run,
                       std::string(kRunFiles) + " at " + run_path);
    }
    sweep.runs.push_back(ReadRun(run_path, results + ":" + std::to_string(row.line)));
    sweep.run_row.push_back(r);
  }
  return sweep;
}

}  // namespace rlsf::notebooks_export
