#include "experiments/sweep_file.h"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "core/error.h"

namespace rlsf::experiments {
namespace {

namespace fs = std::filesystem;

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

// `file` relative to the folder of `sweep_path` (unless absolute).
std::string RelativeTo(const std::string& sweep_path, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? p.string() : (fs::path(sweep_path).parent_path() / p).string();
}

// A `set:` list of key=value strings or a mapping of keys to values.
std::vector<Override> LoadOverrides(const YAML::Node& set, const std::string& where) {
  std::vector<Override> overrides;
  if (set.IsSequence()) {
    for (const YAML::Node& item : set) {
      if (!item.IsScalar()) throw InputError(where, "a nested value", "key=value strings");
      overrides.push_back({item.Scalar(), where});
    }
  } else if (set.IsMap()) {
    for (const auto& entry : set) {
      const std::string key = entry.first.Scalar();
      overrides.push_back({key + "=" + YamlValueText(entry.second, where, key), where});
    }
  } else {
    throw InputError(where, "a scalar", "a list of key=value, or a mapping of keys to values");
  }
  return overrides;
}

// A folder path of letters, digits, ._+-= and '/' between non-empty parts.
bool ValidName(const std::string& name) {
  if (name.empty() || name.front() == '/' || name.back() == '/' ||
      name.find("//") != std::string::npos || name.find("..") != std::string::npos) {
    return false;
  }
  return std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ||
           c == '+' || c == '=' || c == '/';
  });
}

std::vector<Experiment> LoadExperiments(const std::string& path, const YAML::Node& list) {
  const std::string field = Where(path, list) + ": sweep.experiments";
  if (!list.IsSequence() || list.size() == 0) {
    throw InputError(field, "not a list", "a list of {name, config, set, labels}");
  }
  std::vector<Experiment> experiments;
  std::set<std::string> names;
  for (const YAML::Node& item : list) {
    const std::string where = Where(path, item) + ": sweep.experiments";
    if (!item.IsMap()) throw InputError(where, "not a mapping", "{name, config, set, labels}");
    for (const auto& entry : item) {
      const std::string key = entry.first.Scalar();
      const std::vector<std::string> known = {"name", "config", "set", "labels"};
      if (std::find(known.begin(), known.end(), key) == known.end()) {
        throw InputError(
            where + "." + key, "an unknown key",
            "one of " + JoinNames(known) + " (did you mean '" + NearestName(key, known) + "'?)");
      }
    }
    Experiment e;
    e.name = item["name"] && item["name"].IsScalar() ? item["name"].Scalar() : "";
    if (!ValidName(e.name)) {
      throw InputError(where + ".name", e.name.empty() ? "missing" : e.name,
                       "a folder path of letters, digits, ._+-= and / (point_circle/rlsf)");
    }
    if (!names.insert(e.name).second) {
      throw InputError(where + ".name", e.name, "a name no other experiment of the sweep has");
    }
    if (!item["config"] || !item["config"].IsScalar() || item["config"].Scalar().empty()) {
      throw InputError(where + ".config", "missing",
                       "the experiment file of " + e.name + " (relative to the sweep file)");
    }
    e.config_path = RelativeTo(path, item["config"].Scalar());
    if (const YAML::Node set = item["set"]) e.overrides = LoadOverrides(set, where + ".set");
    if (const YAML::Node labels = item["labels"]) {
      if (!labels.IsMap()) throw InputError(where + ".labels", "not a mapping", "{key: value}");
      for (const auto& entry : labels) {
        e.labels.emplace_back(entry.first.Scalar(),
                              YamlValueText(entry.second, where + ".labels", entry.first.Scalar()));
      }
    }
    experiments.push_back(std::move(e));
  }
  return experiments;
}

// {run:NAME} and {summary:NAME:KEY} in `text`: (begin, end, name, key) of each.
}  // namespace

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
  const std::vector<std::string> known = {"config",    "experiments", "grid", "seeds",
                                          "seed_base", "set",         "table"};
  for (const auto& entry : sweep) {
    const std::string key = entry.first.Scalar();
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw InputError(
          Where(path, entry.first) + ": sweep." + key, "an unknown key",
          "one of " + JoinNames(known) + " (did you mean '" + NearestName(key, known) + "'?)");
    }
  }
  const YAML::Node config = sweep["config"];
  const YAML::Node experiments = sweep["experiments"];
  if (config && experiments) {
    throw InputError(Where(path, experiments) + ": sweep.experiments", "given with sweep.config",
                     "one of the two: a config (with a grid), or a list of experiments");
  }
  if (experiments) {
    file.config_path.clear();
    file.experiments = LoadExperiments(path, experiments);
  } else {
    if (!config || !config.IsScalar() || config.Scalar().empty()) {
      throw InputError(path + ": sweep.config", "missing",
                       "the experiment file the sweep starts from (relative to the sweep file), "
                       "or sweep.experiments");
    }
    file.config_path = RelativeTo(path, config.Scalar());
  }
  if (const YAML::Node table = sweep["table"]) {
    file.table = table.IsScalar() ? table.Scalar() : "";
    if (file.table != "grid" && file.table != "paper") {
      throw InputError(Where(path, table) + ": sweep.table", file.table,
                       "grid (one row a cell) or paper (rows task, columns method: "
                       "experiments with labels task and method)");
    }
  }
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
    file.overrides = LoadOverrides(set, Where(path, set) + ": sweep.set");
  }
  return file;
}

}  // namespace rlsf::experiments
