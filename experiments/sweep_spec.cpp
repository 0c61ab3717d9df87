#include "experiments/sweep_spec.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "algorithms/trainers.h"
#include "core/error.h"
#include "experiments/sweep_file.h"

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

struct Reference {
  std::size_t begin, end;
  std::string name, key;  // key empty for {run:NAME}
};
std::vector<Reference> FindReferences(const std::string& text) {
  std::vector<Reference> found;
  for (std::size_t at = text.find('{'); at != std::string::npos; at = text.find('{', at + 1)) {
    const std::size_t close = text.find('}', at);
    if (close == std::string::npos) break;
    const std::string inner = text.substr(at + 1, close - at - 1);
    if (inner.rfind("run:", 0) == 0) {
      found.push_back({at, close + 1, inner.substr(4), ""});
    } else if (inner.rfind("summary:", 0) == 0) {
      const std::string rest = inner.substr(8);
      const std::size_t colon = rest.rfind(':');
      if (colon != std::string::npos) {
        found.push_back({at, close + 1, rest.substr(0, colon), rest.substr(colon + 1)});
      }
    }
  }
  return found;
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

// Every {run:NAME} / {summary:NAME:KEY} names an experiment of the sweep, and no experiment
// depends on itself through them.
void CheckReferences(const SweepSpec& spec) {
  std::vector<std::vector<std::size_t>> needs(spec.experiments.size());
  for (std::size_t i = 0; i < spec.experiments.size(); ++i) {
    for (const Override& o : spec.experiments[i].overrides) {
      for (const Reference& r : FindReferences(o.assignment)) {
        const auto found = std::find_if(spec.experiments.begin(), spec.experiments.end(),
                                        [&](const Experiment& e) { return e.name == r.name; });
        if (found == spec.experiments.end()) {
          throw InputError(
              o.where, o.assignment,
              "a reference to an experiment of the sweep ('" + r.name + "' is none of them)");
        }
        needs[i].push_back(static_cast<std::size_t>(found - spec.experiments.begin()));
      }
    }
  }
  // Depth-first search for a cycle: 0 unvisited, 1 on the path, 2 done.
  std::vector<int> mark(needs.size(), 0);
  const std::function<void(std::size_t)> visit = [&](std::size_t i) {
    mark[i] = 1;
    for (const std::size_t j : needs[i]) {
      if (mark[j] == 1) {
        throw InputError(
            "sweep.experiments " + spec.experiments[i].name,
            "refers to " + spec.experiments[j].name,
            "references without a cycle (" + spec.experiments[j].name + " needs it back)");
      }
      if (mark[j] == 0) visit(j);
    }
    mark[i] = 2;
  };
  for (std::size_t i = 0; i < needs.size(); ++i) {
    if (mark[i] == 0) visit(i);
  }
}

// table: paper needs every experiment labelled with its task and method.
void CheckPaperLabels(const SweepSpec& spec) {
  if (spec.experiments.empty()) {
    throw InputError(spec.source_path + ": sweep.table", "paper",
                     "a sweep of experiments (sweep.experiments) labelled task and method");
  }
  for (const Experiment& e : spec.experiments) {
    for (const char* key : {"task", "method"}) {
      const bool has = std::any_of(e.labels.begin(), e.labels.end(),
                                   [&](const auto& label) { return label.first == key; });
      if (!has) {
        throw InputError("sweep.experiments " + e.name + ".labels", "no " + std::string(key),
                         "labels task and method (the paper table's rows and columns)");
      }
    }
  }
}

}  // namespace

const std::string& CellConfigPath(const SweepSpec& spec, const Cell& cell) {
  return spec.experiments.empty() ? spec.config_path
                                  : spec.experiments[cell.experiment].config_path;
}

const Experiment* CellExperiment(const SweepSpec& spec, const Cell& cell) {
  return spec.experiments.empty() ? nullptr : &spec.experiments[cell.experiment];
}

std::vector<std::string> CellNeeds(const SweepSpec& spec, const Cell& cell) {
  std::vector<std::string> names;
  if (const Experiment* e = CellExperiment(spec, cell)) {
    for (const Override& o : e->overrides) {
      for (const Reference& r : FindReferences(o.assignment)) {
        if (std::find(names.begin(), names.end(), r.name) == names.end()) names.push_back(r.name);
      }
    }
  }
  return names;
}

std::size_t ReferencedCell(const SweepSpec& spec, const std::vector<Cell>& cells, const Cell& cell,
                           const std::string& name) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const Experiment* e = CellExperiment(spec, cells[i]);
    if (e != nullptr && e->name == name && cells[i].value_index == cell.value_index) return i;
  }
  throw InputError("sweep reference", name, "the name of an experiment of the sweep");
}

std::string ResolveReferences(const std::string& assignment, const References& references) {
  std::string resolved;
  std::size_t at = 0;
  for (const Reference& r : FindReferences(assignment)) {
    resolved += assignment.substr(at, r.begin - at);
    resolved += r.key.empty() ? references.run_path(r.name) : references.summary(r.name, r.key);
    at = r.end;
  }
  return resolved + assignment.substr(at);
}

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
  spec.source_path = request.config_path;
  spec.table = file.table;
  const auto existing = [&](const std::string& path, const std::string& field) {
    std::error_code error;
    const std::string canonical = fs::weakly_canonical(fs::absolute(path), error).string();
    if (error || !fs::is_regular_file(canonical)) {
      throw InputError(field, path, "an existing experiment file");
    }
    return canonical;
  };
  if (file.experiments.empty()) {
    spec.config_path = existing(file.config_path, file.config_path == request.config_path
                                                      ? "--config"
                                                      : request.config_path + ": sweep.config");
  } else {
    spec.experiments = file.experiments;
    for (Experiment& e : spec.experiments) {
      e.config_path = existing(e.config_path,
                               request.config_path + ": sweep.experiments " + e.name + ".config");
    }
    CheckReferences(spec);
  }
  if (spec.table == "paper") CheckPaperLabels(spec);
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
  std::vector<Cell> cells;
  for (std::size_t e = 0; e < std::max<std::size_t>(1, spec.experiments.size()); ++e) {
    cells.push_back(Cell{e, {}, ""});
  }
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
    const Experiment* experiment = CellExperiment(spec, cell);
    if (experiment == nullptr) {
      cell.name = parts.empty() ? "base" : JoinNames(parts, ",");
    } else {
      cell.name = experiment->name + (parts.empty() ? "" : "/" + JoinNames(parts, ","));
    }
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

std::vector<Override> RunOverrides(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                                   const References* references) {
  std::vector<Override> overrides = {{kProgressOverride, "rlsf sweep"}};
  overrides.insert(overrides.end(), spec.overrides.begin(), spec.overrides.end());
  if (const Experiment* e = CellExperiment(spec, cell)) {
    for (const Override& o : e->overrides) {
      overrides.push_back(
          {references ? ResolveReferences(o.assignment, *references) : o.assignment, o.where});
    }
  }
  for (std::size_t a = 0; a < spec.grid.size(); ++a) {
    overrides.push_back(
        {spec.grid[a].key + "=" + spec.grid[a].values[cell.value_index[a]], spec.grid[a].where});
  }
  overrides.push_back({fmt::format("seed={}", seed), "--seeds"});
  return overrides;
}

config::Source RunSource(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                         const References* references) {
  config::Source source;
  source.AddYamlFile(CellConfigPath(spec, cell));
  for (const Override& o : RunOverrides(spec, cell, seed, references)) {
    source.AddOverride(o.assignment, o.where);
  }
  return source;
}

void ValidateCells(const SweepSpec& spec, const std::vector<Cell>& cells) {
  // What references stand for until their runs exist: a path, a number (a `{...}` left in a
  // value would read as a YAML mapping).
  References placeholders;
  placeholders.run_path = [](const std::string& name) { return "/sweep/runs/" + name; };
  placeholders.summary = [](const std::string&, const std::string&) { return std::string("1"); };
  for (const Cell& cell : cells) {
    try {
      const algorithms::ConfiguredTrainer trainer =
          algorithms::ConfigureTrainer(RunSource(spec, cell, spec.seed_base, &placeholders));
      if (CellNeeds(spec, cell).empty()) trainer.trainer->MakeLoop();
    } catch (const InputError& e) {
      if (spec.grid.empty() && spec.experiments.empty()) throw;
      throw InputError((spec.experiments.empty() ? "grid cell " : "experiment ") + cell.name +
                       ": " + e.what());
    }
  }
}

std::vector<std::string> TrainArguments(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                                        const std::string& run_path, bool resume,
                                        const std::string& program, const References* references) {
  if (resume) return {program, "train", "--out", run_path, "--resume"};
  std::vector<std::string> args = {program, "train", "--config", CellConfigPath(spec, cell)};
  for (const Override& o : RunOverrides(spec, cell, seed, references)) {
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

// The experiments as sweep.json records them (sweeps of one config have none, as before).
OrderedJson ExperimentsJson(const SweepSpec& spec) {
  OrderedJson list = OrderedJson::array();
  for (const Experiment& e : spec.experiments) {
    OrderedJson set = OrderedJson::array();
    for (const Override& o : e.overrides) set.push_back(o.assignment);
    OrderedJson labels = OrderedJson::object();
    for (const auto& [key, value] : e.labels) labels[key] = value;
    list.push_back({{"name", e.name}, {"config", e.config_path}, {"set", set}, {"labels", labels}});
  }
  return list;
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
  OrderedJson json = {{"format", kSweepFormat}, {"config", spec.config_path},  {"grid", grid},
                      {"seeds", spec.seeds},    {"seed_base", spec.seed_base}, {"set", overrides}};
  if (!spec.experiments.empty()) json["experiments"] = ExperimentsJson(spec);
  if (spec.table != "grid") json["table"] = spec.table;
  json["runs"] = run_list;
  return json;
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
  if (stored["experiments"] != given["experiments"] || stored["table"] != given["table"]) {
    throw InputError("--config",
                     given["config"].is_string() && !given["config"].get<std::string>().empty()
                         ? given["config"].get<std::string>()
                         : std::string("a sweep file"),
                     "the experiments and table of the sweep in " + out + advice);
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
