#include "experiments/sweep_spec.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "algorithms/trainers.h"
#include "core/error.h"

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

const char* const kSweepFormat = "rlsf-sweep 1";
const char* const kProgressOverride = "run.progress=lines";

std::string Trim(std::string_view text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return std::string(text.substr(begin, end - begin));
}

std::string KeyOf(const std::string& assignment) {
  return Trim(std::string_view(assignment).substr(0, assignment.find('=')));
}

void CheckAxis(const GridAxis& axis, const std::string& text) {
  const std::string field = axis.where == "--grid" ? "--grid" : axis.where + ": sweep.grid";
  if (axis.key.empty()) {
    throw InputError(field, text, "key=v1,v2,... with a config key before the '='");
  }
  if (axis.key == "seed") {
    throw InputError(field, text, "a key other than seed (seeds come from --seeds, --seed-base)");
  }
  if (axis.values.empty() ||
      std::any_of(axis.values.begin(), axis.values.end(), [](auto& v) { return v.empty(); })) {
    throw InputError(field, text, "key=v1,v2,... with at least one value and no empty one");
  }
  const std::set<std::string> distinct(axis.values.begin(), axis.values.end());
  if (distinct.size() != axis.values.size()) {
    throw InputError(field, text, "distinct values of " + axis.key);
  }
}

std::string Where(const std::string& path, const YAML::Node& node) {
  return fmt::format("{} line {}", path, node.Mark().line + 1);
}

// A scalar as written, or a list of scalars as "[a, b]".
std::string YamlValueText(const YAML::Node& node, const std::string& where,
                          const std::string& key) {
  if (node.IsScalar()) return node.Scalar();
  if (node.IsSequence()) {
    std::vector<std::string> items;
    for (const YAML::Node& item : node) {
      if (!item.IsScalar()) {
        throw InputError(where + ": " + key, "a nested list or mapping",
                         "scalars, or a list of them");
      }
      items.push_back(item.Scalar());
    }
    return "[" + JoinNames(items) + "]";
  }
  throw InputError(where + ": " + key, node.IsMap() ? "a mapping" : "null", "a value");
}

template <typename T>
T YamlNumber(const YAML::Node& node, const std::string& where, const std::string& key,
             const std::string& expected) {
  try {
    if (node.IsScalar()) return node.as<T>();
  } catch (const YAML::Exception&) {
  }
  throw InputError(where + ": " + key, node.IsScalar() ? node.Scalar() : "not a number", expected);
}

// The sweep file's settings; the base config is the file itself when it is not a sweep file.
struct SweepFile {
  std::string config_path;
  std::vector<GridAxis> grid;
  std::optional<int> seeds;
  std::optional<std::uint64_t> seed_base;
  std::vector<Override> overrides;
};

SweepFile LoadSweepFile(const std::string& path) {
  SweepFile file;
  file.config_path = path;
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw InputError("--config", path, "a readable YAML file");
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{} line {}", path, e.mark.line + 1), "invalid YAML", e.msg);
  }
  if (!root.IsMap() || !root["sweep"]) return file;  // a plain experiment file
  for (const auto& entry : root) {
    const std::string key = entry.first.Scalar();
    if (key != "sweep") {
      throw InputError(Where(path, entry.first), key,
                       "only `sweep:` at the top level of a sweep file (the experiment's keys go "
                       "in the file that sweep.config names)");
    }
  }
  const YAML::Node sweep = root["sweep"];
  if (!sweep.IsMap()) {
    throw InputError(Where(path, sweep) + ": sweep", "not a mapping",
                     "a mapping of config, grid, seeds, seed_base, set");
  }
  const std::vector<std::string> known = {"config", "grid", "seeds", "seed_base", "set"};
  for (const auto& entry : sweep) {
    const std::string key = entry.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw InputError(
          Where(path, entry.first) + ": sweep." + key, "an unknown key",
          "one of " + JoinNames(known) + " (did you mean '" + NearestName(key, known) + "'?)");
    }
  }
  const YAML::Node config = sweep["config"];
  if (!config || !config.IsScalar() || config.Scalar().empty()) {
    throw InputError(path + ": sweep.config", "missing",
                     "the experiment file the sweep starts from (relative to the sweep file)");
  }
  const fs::path config_path(config.Scalar());
  file.config_path = config_path.is_absolute()
                         ? config_path.string()
                         : (fs::path(path).parent_path() / config_path).string();
  if (const YAML::Node grid = sweep["grid"]) {
    if (!grid.IsMap()) {
      throw InputError(Where(path, grid) + ": sweep.grid", "not a mapping",
                       "a mapping of keys to lists of values");
    }
    for (const auto& entry : grid) {
      GridAxis axis{entry.first.Scalar(), {}, Where(path, entry.first)};
      const YAML::Node values = entry.second;
      if (values.IsSequence()) {
        for (const YAML::Node& v : values) {
          axis.values.push_back(YamlValueText(v, axis.where, "sweep.grid." + axis.key));
        }
      } else if (values.IsScalar()) {
        axis.values.push_back(values.Scalar());
      }
      CheckAxis(axis, axis.key + ": " + (values.IsScalar() ? values.Scalar() : "[...]"));
      file.grid.push_back(std::move(axis));
    }
  }
  if (const YAML::Node seeds = sweep["seeds"]) {
    file.seeds = YamlNumber<int>(seeds, Where(path, seeds), "sweep.seeds", "an integer >= 1");
  }
  if (const YAML::Node base = sweep["seed_base"]) {
    file.seed_base =
        YamlNumber<std::uint64_t>(base, Where(path, base), "sweep.seed_base", "an integer >= 0");
  }
  if (const YAML::Node set = sweep["set"]) {
    const std::string where = Where(path, set) + ": sweep.set";
    if (set.IsSequence()) {
      for (const YAML::Node& item : set) {
        if (!item.IsScalar()) throw InputError(where, "a nested value", "key=value strings");
        file.overrides.push_back({item.Scalar(), where});
      }
    } else if (set.IsMap()) {
      for (const auto& entry : set) {
        const std::string key = entry.first.Scalar();
        file.overrides.push_back({key + "=" + YamlValueText(entry.second, where, key), where});
      }
    } else {
      throw InputError(where, "a scalar", "a list of key=value, or a mapping of keys to values");
    }
  }
  return file;
}

// A folder name: letters, digits and ._+-= stay, anything else becomes '_'.
std::string Sanitize(const std::string& text) {
  std::string name = text;
  for (char& c : name) {
    const bool keep = std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' ||
                      c == '-' || c == '+' || c == '=';
    if (!keep) c = '_';
  }
  return name;
}

}  // namespace

std::vector<std::string> SplitValues(std::string_view text) {
  std::vector<std::string> values;
  int depth = 0;
  std::size_t start = 0;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    const char c = i < text.size() ? text[i] : ',';
    if (c == '[' || c == '{') ++depth;
    if ((c == ']' || c == '}') && depth > 0) --depth;
    if (c == ',' && depth == 0) {
      values.push_back(Trim(text.substr(start, i - start)));
      start = i + 1;
    }
  }
  return values;
}

GridAxis ParseGridFlag(const std::string& text) {
  const auto equals = text.find('=');
  if (equals == std::string::npos) {
    throw InputError("--grid", text, "key=v1,v2,... (for example update.clip_ratio=0.1,0.2)");
  }
  GridAxis axis{Trim(std::string_view(text).substr(0, equals)),
                SplitValues(std::string_view(text).substr(equals + 1)), "--grid"};
  CheckAxis(axis, text);
  return axis;
}

SweepSpec BuildSpec(const SweepRequest& request) {
  if (request.config_path.empty()) {
    throw InputError("--config", "missing", "the experiment file (configs/*.yaml) or a sweep file");
  }
  if (request.out.empty()) throw InputError("--out", "missing", "the sweep's folder");
  if (request.jobs < 1) {
    throw InputError("--jobs", std::to_string(request.jobs), "an integer >= 1 (runs at a time)");
  }
  SweepFile file = LoadSweepFile(request.config_path);
  SweepSpec spec;
  std::error_code error;
  spec.config_path = fs::weakly_canonical(fs::absolute(file.config_path), error).string();
  if (error || !fs::is_regular_file(spec.config_path)) {
    throw InputError(file.config_path == request.config_path
                         ? "--config"
                         : request.config_path + ": sweep.config",
                     file.config_path, "an existing experiment file");
  }
  spec.grid = file.grid;
  for (const std::string& text : request.grid) {
    GridAxis axis = ParseGridFlag(text);
    auto same = std::find_if(spec.grid.begin(), spec.grid.end(),
                             [&](const GridAxis& a) { return a.key == axis.key; });
    if (same == spec.grid.end()) {
      spec.grid.push_back(std::move(axis));
    } else if (same->where == "--grid") {
      throw InputError("--grid", text, "each key once (" + axis.key + " is given twice)");
    } else {
      *same = std::move(axis);  // the command line replaces the sweep file's values
    }
  }
  spec.overrides = file.overrides;
  for (const std::string& o : request.overrides) spec.overrides.push_back({o, "--set"});
  for (const Override& o : spec.overrides) {
    if (KeyOf(o.assignment) == "seed") {
      throw InputError(o.where, o.assignment, "a key other than seed (use --seeds, --seed-base)");
    }
  }
  spec.seeds = request.seeds.value_or(file.seeds.value_or(1));
  if (spec.seeds < 1) {
    throw InputError(request.seeds ? "--seeds" : request.config_path + ": sweep.seeds",
                     std::to_string(spec.seeds), "an integer >= 1");
  }
  if (request.seed_base && *request.seed_base < 0) {
    throw InputError("--seed-base", std::to_string(*request.seed_base), "an integer >= 0");
  }
  spec.seed_base = request.seed_base ? static_cast<std::uint64_t>(*request.seed_base)
                                     : file.seed_base.value_or(1);
  return spec;
}

std::vector<Cell> Cells(const SweepSpec& spec) {
  std::vector<Cell> cells(1);
  for (const GridAxis& axis : spec.grid) {
    std::vector<Cell> next;
    for (const Cell& cell : cells) {
      for (std::size_t v = 0; v < axis.values.size(); ++v) {
        Cell c = cell;
        c.value_index.push_back(v);
        next.push_back(std::move(c));
      }
    }
    cells = std::move(next);
  }
  std::set<std::string> taken;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    Cell& cell = cells[i];
    std::vector<std::string> parts;
    for (std::size_t a = 0; a < spec.grid.size(); ++a) {
      parts.push_back(Sanitize(spec.grid[a].key + "=" + spec.grid[a].values[cell.value_index[a]]));
    }
    cell.name = parts.empty() ? "base" : JoinNames(parts, ",");
    // A name of at most 200 bytes, unique after sanitising.
    if (cell.name.size() > 200 || taken.count(cell.name) > 0) {
      cell.name = fmt::format("{}~cell_{}", cell.name.substr(0, 180), i + 1);
    }
    taken.insert(cell.name);
  }
  return cells;
}

std::vector<RunSpec> Runs(const SweepSpec& spec, const std::vector<Cell>& cells) {
  std::vector<RunSpec> runs;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    for (int s = 0; s < spec.seeds; ++s) {
      const std::uint64_t seed = spec.seed_base + static_cast<std::uint64_t>(s);
      runs.push_back({c, seed, fmt::format("runs/{}/seed_{}", cells[c].name, seed)});
    }
  }
  return runs;
}

std::vector<Override> RunOverrides(const SweepSpec& spec, const Cell& cell, std::uint64_t seed) {
  std::vector<Override> overrides = {{kProgressOverride, "rlsf sweep"}};
  overrides.insert(overrides.end(), spec.overrides.begin(), spec.overrides.end());
  for (std::size_t a = 0; a < spec.grid.size(); ++a) {
    overrides.push_back(
        {spec.grid[a].key + "=" + spec.grid[a].values[cell.value_index[a]], spec.grid[a].where});
  }
  overrides.push_back({fmt::format("seed={}", seed), "--seeds"});
  return overrides;
}

config::Source RunSource(const SweepSpec& spec, const Cell& cell, std::uint64_t seed) {
  config::Source source;
  source.AddYamlFile(spec.config_path);
  for (const Override& o : RunOverrides(spec, cell, seed))
    source.AddOverride(o.assignment, o.where);
  return source;
}

void ValidateCells(const SweepSpec& spec, const std::vector<Cell>& cells) {
  for (const Cell& cell : cells) {
    try {
      const algorithms::ConfiguredTrainer trainer =
          algorithms::ConfigureTrainer(RunSource(spec, cell, spec.seed_base));
      trainer.trainer->MakeLoop();
    } catch (const InputError& e) {
      if (spec.grid.empty()) throw;
      throw InputError("grid cell " + cell.name + ": " + e.what());
    }
  }
}

std::vector<std::string> TrainArguments(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                                        const std::string& run_path, bool resume,
                                        const std::string& program) {
  if (resume) return {program, "train", "--out", run_path, "--resume"};
  std::vector<std::string> args = {program, "train", "--config", spec.config_path};
  for (const Override& o : RunOverrides(spec, cell, seed)) {
    args.push_back("--set");
    args.push_back(o.assignment);
  }
  args.push_back("--out");
  args.push_back(run_path);
  return args;
}

std::string ShellLine(const std::vector<std::string>& args) {
  std::string line;
  for (const std::string& a : args) {
    if (!line.empty()) line += ' ';
    const bool plain = !a.empty() && a.find_first_of(" \t'\"\\$`[]{}()*?;&|<>!#~") == a.npos;
    if (plain) {
      line += a;
    } else {
      line += '\'';
      for (char c : a) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
      line += '\'';
    }
  }
  return line;
}

OrderedJson SpecJson(const SweepSpec& spec, const std::vector<Cell>& cells,
                     const std::vector<RunSpec>& runs) {
  OrderedJson grid = OrderedJson::array();
  for (const GridAxis& axis : spec.grid)
    grid.push_back({{"key", axis.key}, {"values", axis.values}});
  OrderedJson overrides = OrderedJson::array();
  for (const Override& o : spec.overrides) overrides.push_back(o.assignment);
  OrderedJson run_list = OrderedJson::array();
  for (const RunSpec& run : runs) {
    OrderedJson values = OrderedJson::object();
    for (std::size_t a = 0; a < spec.grid.size(); ++a) {
      values[spec.grid[a].key] = spec.grid[a].values[cells[run.cell].value_index[a]];
    }
    run_list.push_back({{"run", run.name}, {"seed", run.seed}, {"grid", values}});
  }
  return {{"format", kSweepFormat}, {"config", spec.config_path},  {"grid", grid},
          {"seeds", spec.seeds},    {"seed_base", spec.seed_base}, {"set", overrides},
          {"runs", run_list}};
}

void CheckSameSweep(const std::string& out, const OrderedJson& stored_json,
                    const OrderedJson& given_json) {
  // Copies: operator[] gives null for a key an older or hand-edited sweep.json lacks.
  OrderedJson stored = stored_json, given = given_json;
  const std::string sweep_json = out + "/sweep.json";
  const std::string advice =
      " (" + sweep_json + "): rerun that sweep to resume it, or choose another --out for this one";
  if (stored.value("format", "") != kSweepFormat) {
    throw InputError(sweep_json, stored.value("format", "no format"),
                     std::string("a sweep.json of format ") + kSweepFormat);
  }
  auto grid_text = [](const OrderedJson& grid) {
    std::vector<std::string> parts;
    for (const auto& axis : grid) {
      parts.push_back(axis["key"].get<std::string>() + "=" +
                      JoinNames(axis["values"].get<std::vector<std::string>>(), ","));
    }
    return parts.empty() ? std::string("no grid") : JoinNames(parts, " ");
  };
  auto set_text = [](const OrderedJson& set) {
    const auto items = set.get<std::vector<std::string>>();
    return items.empty() ? std::string("none") : JoinNames(items, " ");
  };
  if (stored["config"] != given["config"]) {
    throw InputError(
        "--config", given["config"].get<std::string>(),
        "the config of the sweep in " + out + ", " + stored["config"].get<std::string>() + advice);
  }
  if (stored["grid"] != given["grid"]) {
    throw InputError("--grid", grid_text(given["grid"]),
                     "the grid of the sweep in " + out + ", " + grid_text(stored["grid"]) + advice);
  }
  if (stored["seeds"] != given["seeds"] || stored["seed_base"] != given["seed_base"]) {
    throw InputError("--seeds",
                     fmt::format("{} from {}", given["seeds"].dump(), given["seed_base"].dump()),
                     fmt::format("the seeds of the sweep in {}, {} from {}{}", out,
                                 stored["seeds"].dump(), stored["seed_base"].dump(), advice));
  }
  if (stored["set"] != given["set"]) {
    throw InputError(
        "--set", set_text(given["set"]),
        "the overrides of the sweep in " + out + ", " + set_text(stored["set"]) + advice);
  }
}

}  // namespace rlsf::experiments
