// rlsf sweep --config FILE.yaml [--grid key=v1,v2 ...] [--seeds N] [--seed-base S] [--jobs J]
//            --out DIR [--set key=value ...] [--dry-run] [--mpi]
//
// A grid of `rlsf train` runs. Every combination of the grid's values times every seed (S ..
// S+N-1, default 1 .. N) is a run of its own, trained by a child process of this same binary
// (`rlsf train --config FILE --set ... --out RUN`), at most J at a time. With --mpi (a build
// with -DRLSF_WITH_MPI=ON, under mpirun or srun) run i goes to rank i % R, each rank J at a
// time; every rank must see DIR at the same path (a shared filesystem on a cluster).
//
// FILE may be a sweep file, whose only top-level key is `sweep:`
//   sweep:
//     config: ../configs/pendulum_constrained_ppo_lag.yaml   # relative to the sweep file
//     grid: {update.clip_ratio: [0.1, 0.2], policy.hidden_sizes: [[16, 16], [32, 32]]}
//     seeds: 3
//     seed_base: 1
//     set: [run.iterations=50, env.num_envs=4]                # or a mapping {key: value}
// --grid replaces the file's values of that key (or adds the key), --seeds / --seed-base replace
// the file's, --set comes after the file's set.
//
// DIR:
//   sweep.json                        the config, grid, seeds and overrides, and the runs: a
//                                     rerun with anything else is refused
//   runs/<key>=<value>,.../seed_<s>/  the run folder of `rlsf train` (config.yaml, metrics.csv,
//                                     summary.json, checkpoints/)
//   runs/<key>=<value>,.../seed_<s>.log  its stdout and stderr (beside the run folder, which
//                                     `rlsf train` wants new), one header line a launch
//   results.csv, results.md           every run, and the means over seeds; rewritten from the run
//                                     folders at the end of every invocation
//   .sweep.lock                       held by the sweep and the runs it started
//
// Rerunning the same command resumes the sweep: a run whose summary.json says "finished": true
// is kept, a run with a checkpoint continues bit for bit (`rlsf train --out RUN --resume`), any
// other run folder is removed and the run starts again. Every cell's configuration is resolved
// in-process before anything is written, so that a bad key or value fails at once. SIGINT or
// SIGTERM stops the runs in progress (each writes a checkpoint), writes the results and exits 130;
// a failed run is reported with its log and the others go on (exit status 1 at the end).

#include <fcntl.h>
#include <fmt/format.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "algorithms/trainers.h"
#include "apps/commands.h"
#include "core/config.h"
#include "core/error.h"
#include "core/io.h"
#include "core/run_dir.h"
#include "core/timer.h"

#ifdef RLSF_HAVE_MPI
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

extern char** environ;

namespace rlsf::apps {
namespace {

namespace fs = std::filesystem;
using OrderedJson = nlohmann::ordered_json;

struct SweepFlags {
  std::string config_path;
  std::vector<std::string> grid;  // key=v1,v2
  std::vector<std::string> overrides;
  int seeds = 1;  // when not given: the sweep file's, else 1
  std::int64_t seed_base = 1;
  bool seeds_given = false, seed_base_given = false;
  int jobs = 1;
  std::string out;
  bool dry_run = false;
  bool mpi = false;
};

// One key of the grid and its values (YAML text, as given).
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
  std::string where;  // "--grid", "sweep.yaml line 4"
};

struct Override {
  std::string assignment;  // key=value
  std::string where;
};

// What a sweep is; sweep.json records it.
struct SweepSpec {
  std::string config_path;  // the base experiment file, absolute
  std::vector<GridAxis> grid;
  std::vector<Override> overrides;
  int seeds = 1;
  std::uint64_t seed_base = 1;
};

// One combination of grid values (an index into each axis's values).
struct Cell {
  std::vector<std::size_t> value_index;
  std::string name;  // "update.clip_ratio=0.1,constraint.learner_limit_offset=0"
};

struct RunSpec {
  std::size_t cell = 0;
  std::uint64_t seed = 0;
  std::string name;  // relative to DIR: "runs/<cell>/seed_<s>"
};

enum class RunState { kDone, kResume, kRestart, kNew };
// Outcomes of this invocation; ranks combine them with a maximum, so the order matters.
enum Outcome : int { kNotRun = 0, kOk = 1, kInterrupted = 2, kFailed = 3 };

const char* const kSweepFormat = "rlsf-sweep 1";
const char* const kProgressOverride = "run.progress=lines";
const char* const kLogHeader = "== ";  // starts the line the sweep writes into a log at a launch
// Figures of results.md beyond the three every run reports, when some run has them.
const std::vector<std::string> kTableMetrics = {"episode_return", "episode_cost", "violation_rate"};
const std::vector<std::string> kOptionalTableMetrics = {"inferred_cost", "queries",
                                                        "classifier_accuracy", "wall_seconds"};

// ---- Signals: the first SIGINT / SIGTERM stops the sweep cleanly, a second ends it.

std::atomic<bool> sweep_stop_requested{false};
extern "C" void OnSweepStopSignal(int) {
  sweep_stop_requested.store(true);
  static const char kMessage[] =
      "\nrlsf sweep: stopping the runs in progress (each writes a checkpoint; again to abort)\n";
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
}

class SweepStopSignals {
 public:
  SweepStopSignals() {
    sweep_stop_requested.store(false);
    struct sigaction action {};
    action.sa_handler = OnSweepStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~SweepStopSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  SweepStopSignals(const SweepStopSignals&) = delete;
  SweepStopSignals& operator=(const SweepStopSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

// ---- Ranks: one process, or the MPI ranks of `mpirun -n R rlsf sweep ... --mpi`.

class Ranks {
 public:
  explicit Ranks(bool mpi) : mpi_(mpi) {
#ifdef RLSF_HAVE_MPI
    if (mpi_) {
      MPI_Init(nullptr, nullptr);
      MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
      MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
#else
    if (mpi_) {
      throw InputError("--mpi", "given",
                       "a build with MPI: configure with -DRLSF_WITH_MPI=ON (Debian: "
                       "libopenmpi-dev, which scripts/install-deps.sh installs)");
    }
#endif
  }
  ~Ranks() {
#ifdef RLSF_HAVE_MPI
    if (mpi_) MPI_Finalize();
#endif
  }
  Ranks(const Ranks&) = delete;
  Ranks& operator=(const Ranks&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool root() const { return rank_ == 0; }
  // Elementwise maximum over the ranks, on every rank.
  void MaxInPlace(std::vector<int>* values) const {
#ifdef RLSF_HAVE_MPI
    if (mpi_ && !values->empty()) {
      MPI_Allreduce(MPI_IN_PLACE, values->data(), static_cast<int>(values->size()), MPI_INT,
                    MPI_MAX, MPI_COMM_WORLD);
    }
#else
    (void)values;
#endif
  }
  // Rank 0's value, on every rank.
  int Broadcast(int value) const {
#ifdef RLSF_HAVE_MPI
    if (mpi_) MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
    return value;
  }
  // "sweep: " or "sweep[rank 1/2]: "
  std::string Prefix() const {
    return mpi_ ? fmt::format("sweep[rank {}/{}]: ", rank_, size_) : std::string("sweep: ");
  }

 private:
  bool mpi_ = false;
  int rank_ = 0;
  int size_ = 1;
};

// ---- Parsing the grid, the sweep file and the flags.

std::string Trim(std::string_view text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return std::string(text.substr(begin, end - begin));
}

std::string KeyOf(const std::string& assignment) {
  return Trim(std::string_view(assignment).substr(0, assignment.find('=')));
}

// "0.1,0.2" -> {"0.1", "0.2"}; commas inside [...] or {...} belong to the value
// ("[16, 16],[32, 32]" is two values).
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

SweepSpec BuildSpec(const SweepFlags& flags) {
  if (flags.config_path.empty()) {
    throw InputError("--config", "missing", "the experiment file (configs/*.yaml) or a sweep file");
  }
  if (flags.out.empty()) throw InputError("--out", "missing", "the sweep's folder");
  if (flags.jobs < 1) {
    throw InputError("--jobs", std::to_string(flags.jobs), "an integer >= 1 (runs at a time)");
  }
  SweepFile file = LoadSweepFile(flags.config_path);
  SweepSpec spec;
  std::error_code error;
  spec.config_path = fs::weakly_canonical(fs::absolute(file.config_path), error).string();
  if (error || !fs::is_regular_file(spec.config_path)) {
    throw InputError(
        file.config_path == flags.config_path ? "--config" : flags.config_path + ": sweep.config",
        file.config_path, "an existing experiment file");
  }
  spec.grid = file.grid;
  for (const std::string& text : flags.grid) {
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
  for (const std::string& o : flags.overrides) spec.overrides.push_back({o, "--set"});
  for (const Override& o : spec.overrides) {
    if (KeyOf(o.assignment) == "seed") {
      throw InputError(o.where, o.assignment, "a key other than seed (use --seeds, --seed-base)");
    }
  }
  spec.seeds = flags.seeds_given ? flags.seeds : file.seeds.value_or(1);
  if (spec.seeds < 1) {
    throw InputError(flags.seeds_given ? "--seeds" : flags.config_path + ": sweep.seeds",
                     std::to_string(spec.seeds), "an integer >= 1");
  }
  if (flags.seed_base_given && flags.seed_base < 0) {
    throw InputError("--seed-base", std::to_string(flags.seed_base), "an integer >= 0");
  }
  spec.seed_base = flags.seed_base_given ? static_cast<std::uint64_t>(flags.seed_base)
                                         : file.seed_base.value_or(1);
  return spec;
}

// ---- Cells and runs.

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

// The --set assignments of a run, in the order they apply (the child gets the same ones).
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

// Every cell's configuration resolved, and its loop built, as `rlsf train` does before it writes
// anything: a bad key, value or combination fails here, before any run starts.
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
                                        const std::string& run_path, bool resume) {
  if (resume) return {"rlsf", "train", "--out", run_path, "--resume"};
  std::vector<std::string> args = {"rlsf", "train", "--config", spec.config_path};
  for (const Override& o : RunOverrides(spec, cell, seed)) {
    args.push_back("--set");
    args.push_back(o.assignment);
  }
  args.push_back("--out");
  args.push_back(run_path);
  return args;
}

// For logs and --dry-run: arguments with spaces or shell characters quoted.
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

// ---- The sweep folder.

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

// A rerun must be the same sweep: InputError naming the first thing that differs.
void CheckSameSweep(const std::string& out, OrderedJson stored, OrderedJson given) {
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

OrderedJson ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "unreadable", "a JSON file");
  try {
    return OrderedJson::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "invalid JSON", std::string("JSON (") + e.what() + ")");
  }
}

// summary.json of a finished run, or nothing (absent, unfinished, unreadable).
std::optional<OrderedJson> FinishedSummary(const std::string& run_path) {
  const std::string path = run_path + "/summary.json";
  std::error_code error;
  if (!fs::exists(path, error)) return std::nullopt;
  try {
    OrderedJson summary = ReadJsonFile(path);
    if (summary.is_object() && summary.value("finished", false) == true) return summary;
  } catch (const InputError&) {
  }
  return std::nullopt;
}

RunState Classify(const std::string& run_path) {
  std::error_code error;
  if (!fs::exists(run_path, error)) return RunState::kNew;
  if (FinishedSummary(run_path)) return RunState::kDone;
  if (fs::is_directory(run_path, error) && fs::exists(run_path + "/config.yaml", error)) {
    const RunDirectory run = RunDirectory::OpenExisting(run_path, "run");
    if (run.LatestCheckpointIteration()) return RunState::kResume;
  }
  return RunState::kRestart;
}

const char* StateName(RunState state) {
  switch (state) {
    case RunState::kDone:
      return "done";
    case RunState::kResume:
      return "resume";
    case RunState::kRestart:
      return "restart";
    case RunState::kNew:
      return "new";
  }
  return "?";
}

// The configuration a run folder holds must be the one this sweep would give it (the base config
// file may have changed since the sweep started).
void CheckRunConfig(const SweepSpec& spec, const Cell& cell, const RunSpec& run,
                    const std::string& run_path) {
  std::error_code error;
  if (!fs::exists(run_path + "/config.yaml", error)) return;
  config::Source stored_source;
  stored_source.AddYamlFile(run_path + "/config.yaml");
  const algorithms::ConfiguredTrainer stored = algorithms::ConfigureTrainer(stored_source);
  const algorithms::ConfiguredTrainer given =
      algorithms::ConfigureTrainer(RunSource(spec, cell, run.seed));
  if (stored.ResolvedYaml() == given.ResolvedYaml()) return;
  const std::vector<std::string> differing = algorithms::DifferingKeys(stored, given);
  throw InputError(run_path + "/config.yaml",
                   differing.empty() ? std::string("other values of keys a resumed run may change")
                                     : "other values of " + JoinNames(differing),
                   "the configuration this sweep gives the run (did " + spec.config_path +
                       " change since the sweep started?); choose another --out");
}

// Held by the sweep and inherited by the runs it starts (no close-on-exec), so that a second
// sweep into the same folder is refused while either is still at work.
class SweepLock {
 public:
  explicit SweepLock(const std::string& out) {
    const std::string path = out + "/.sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
    if (fd_ < 0) {
      throw InputError("--out", out,
                       "a folder this user can write (" + path + ": " + std::strerror(errno) + ")");
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw InputError("--out", out,
                       "a sweep folder no other sweep is using: another rlsf sweep, or a run it "
                       "started, holds " +
                           path + "; wait for it to end or stop it");
    }
  }
  ~SweepLock() { ::close(fd_); }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

// ---- Running: child processes of this binary.

std::string NowText() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::tm local{};
  localtime_r(&now, &local);
  std::strftime(text, sizeof(text), "%Y-%m-%d %H:%M:%S", &local);
  return text;
}

// `/proc/self/exe args...` with stdin from /dev/null and stdout, stderr appended to `log_path`;
// SIGINT and SIGTERM at their default actions (train installs its own handlers).
pid_t Spawn(const std::vector<std::string>& args, const std::string& log_path) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, log_path.c_str(),
                                   O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&files, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults, none;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigemptyset(&none);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setsigmask(&attributes, &none);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int status = posix_spawn(&pid, "/proc/self/exe", &files, &attributes, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  posix_spawnattr_destroy(&attributes);
  if (status != 0) {
    throw std::runtime_error(
        fmt::format("cannot start {}: {}", ShellLine(args), std::strerror(status)));
  }
  return pid;
}

std::string SelfPath() {
  std::error_code error;
  const fs::path path = fs::read_symlink("/proc/self/exe", error);
  return error ? std::string("rlsf") : path.string();
}

// The last `count` non-empty lines a run wrote into its log (not the sweep's header lines).
std::vector<std::string> LastLines(const std::string& path, std::size_t count) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!Trim(line).empty() && line.rfind(kLogHeader, 0) != 0) lines.push_back(line);
  }
  if (lines.size() > count) lines.erase(lines.begin(), lines.end() - static_cast<long>(count));
  return lines;
}

struct RunContext {
  const SweepSpec* spec = nullptr;
  const std::vector<Cell>* cells = nullptr;
  const std::vector<RunSpec>* runs = nullptr;
  std::string out;
  int jobs = 1;
};

// Runs its share of the runs at most `jobs` at a time, one child process each, and reports every
// start and end on stderr.
class Scheduler {
 public:
  Scheduler(const RunContext& context, const Ranks& ranks)
      : context_(context),
        runs_(*context.runs),
        prefix_(ranks.Prefix()),
        outcomes_(runs_.size(), kNotRun) {}

  // Runs `mine` (indices into the runs); returns the outcomes by run index.
  std::vector<int> Run(const std::vector<std::size_t>& mine) {
    total_ = mine.size();
    std::size_t next = 0;
    while (next < mine.size() || !running_.empty()) {
      if (sweep_stop_requested.load() && !forwarded_) {
        // Each run writes a checkpoint and exits 130; the runs not started stay as they are.
        for (const Running& r : running_) ::kill(r.pid, SIGTERM);
        forwarded_ = true;
      }
      if (forwarded_) next = mine.size();
      while (running_.size() < static_cast<std::size_t>(context_.jobs) && next < mine.size()) {
        Start(mine[next++]);
      }
      if (!ReapFinished() && !running_.empty()) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
    return outcomes_;
  }

 private:
  struct Running {
    std::size_t run;
    pid_t pid;
    Stopwatch clock;
  };

  std::string Counts() const {
    return fmt::format("[{}/{} done, {} running, {} failed]", finished_, total_, running_.size(),
                       failed_);
  }
  std::string RunPath(std::size_t r) const { return context_.out + "/" + runs_[r].name; }

  // A run that cannot be started (a folder that cannot be removed or created, no process) fails
  // alone; the others go on.
  void Start(std::size_t r) {
    try {
      Launch(r);
    } catch (const std::exception& e) {
      Fail(r, e.what());
    }
  }

  void Launch(std::size_t r) {
    const RunSpec& run = runs_[r];
    const std::string run_path = RunPath(r);
    const RunState state = Classify(run_path);
    std::string what = "new run";
    if (state == RunState::kRestart) {
      fs::remove_all(run_path);
      what = "restart: no checkpoint to resume from";
    } else if (state == RunState::kResume) {
      what = fmt::format("resume from iteration {}",
                         *RunDirectory::OpenExisting(run_path, "run").LatestCheckpointIteration());
    }
    fs::create_directories(fs::path(run_path).parent_path());
    const std::vector<std::string> args =
        TrainArguments(*context_.spec, (*context_.cells)[run.cell], run.seed, run_path,
                       state == RunState::kResume);
    {
      std::ofstream log(run_path + ".log", std::ios::app);
      std::vector<std::string> shown = args;
      shown[0] = SelfPath();
      log << kLogHeader << NowText() << " rlsf sweep: " << what << ": " << ShellLine(shown) << "\n";
    }
    running_.push_back({r, Spawn(args, run_path + ".log"), Stopwatch()});
    fmt::print(stderr, "{}started {} ({}) {}\n", prefix_, run.name, what, Counts());
  }

  // True when some run ended.
  bool ReapFinished() {
    bool reaped = false;
    for (std::size_t i = 0; i < running_.size();) {
      int status = 0;
      const pid_t pid = ::waitpid(running_[i].pid, &status, WNOHANG);
      if (pid == 0 || (pid < 0 && errno == EINTR)) {
        ++i;
        continue;
      }
      const Running done = running_[i];
      running_.erase(running_.begin() + static_cast<long>(i));
      if (pid < 0) {
        Fail(done.run, std::string("lost track of its process: ") + std::strerror(errno));
      } else {
        Ended(done, status);
      }
      reaped = true;
    }
    return reaped;
  }

  void Ended(const Running& done, int status) {
    const RunSpec& run = runs_[done.run];
    const bool exited = WIFEXITED(status);
    const int code = exited ? WEXITSTATUS(status) : -1;
    if (exited && code == 0 && FinishedSummary(RunPath(done.run))) {
      outcomes_[done.run] = kOk;
      ++finished_;
      fmt::print(stderr, "{}finished {}: ok in {:.1f} s {}\n", prefix_, run.name,
                 done.clock.ElapsedSeconds(), Counts());
      return;
    }
    const std::string how =
        exited ? fmt::format("exit status {}", code) : fmt::format("signal {}", WTERMSIG(status));
    if ((forwarded_ || sweep_stop_requested.load()) && (code == 130 || !exited)) {
      outcomes_[done.run] = kInterrupted;
      fmt::print(stderr, "{}stopped {} ({}) {}\n", prefix_, run.name, how, Counts());
      return;
    }
    Fail(done.run, how);
  }

  void Fail(std::size_t r, const std::string& how) {
    outcomes_[r] = kFailed;
    ++finished_;
    ++failed_;
    const std::string log = RunPath(r) + ".log";
    std::string report = fmt::format("{}FAILED {} ({}) {}\n  log: {}, last lines:\n", prefix_,
                                     runs_[r].name, how, Counts(), log);
    for (const std::string& line : LastLines(log, 5)) report += "    " + line + "\n";
    fmt::print(stderr, "{}", report);
  }

  const RunContext& context_;
  const std::vector<RunSpec>& runs_;
  const std::string prefix_;
  std::vector<int> outcomes_;
  std::vector<Running> running_;
  std::size_t total_ = 0, finished_ = 0, failed_ = 0;
  bool forwarded_ = false;
};

// ---- Results: results.csv and results.md from the run folders.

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

struct ResultCounts {
  int ok = 0, failed = 0, incomplete = 0;
  std::vector<std::string> failed_runs;
};

ResultCounts WriteResults(const RunContext& context, const std::vector<int>& outcomes) {
  const SweepSpec& spec = *context.spec;
  const std::vector<RunSpec>& runs = *context.runs;
  const std::vector<Cell>& cells = *context.cells;
  ResultCounts counts;
  std::vector<std::optional<OrderedJson>> summaries;
  std::vector<std::string> statuses;
  std::vector<std::string> columns = {"run", "status", "seed"};
  for (const GridAxis& axis : spec.grid) columns.push_back(axis.key);
  const std::size_t fixed_columns = columns.size();
  for (std::size_t r = 0; r < runs.size(); ++r) {
    summaries.push_back(FinishedSummary(context.out + "/" + runs[r].name));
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
               "Config `{}`, seeds {} to {}; mean ± std (sample) over the seeds that "
               "finished; n: finished seeds of all. `rlsf sweep` writes this file and "
               "results.csv (one row a run).\n\n",
               spec.config_path, spec.seed_base,
               spec.seed_base + static_cast<std::uint64_t>(spec.seeds) - 1);
    std::vector<std::string> header;
    for (const GridAxis& axis : spec.grid) header.push_back(MarkdownCell(axis.key));
    header.push_back("n");
    header.insert(header.end(), metrics.begin(), metrics.end());
    out << "| " << JoinNames(header, " | ") << " |\n|";
    for (std::size_t i = 0; i < header.size(); ++i) out << (i < spec.grid.size() ? "---|" : "--:|");
    out << "\n";
    for (std::size_t c = 0; c < cells.size(); ++c) {
      std::vector<std::string> row;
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
  return counts;
}

// ---- The command.

struct Prepared {
  SweepSpec spec;
  std::vector<Cell> cells;
  std::vector<RunSpec> runs;
  std::vector<RunState> states;  // on rank 0
};

// Everything that can refuse the sweep, before anything is written; then (not for --dry-run) the
// folder, its lock and sweep.json.
void Prepare(const SweepFlags& flags, bool root, Prepared* p, std::optional<SweepLock>* lock) {
  p->spec = BuildSpec(flags);
  p->cells = Cells(p->spec);
  p->runs = Runs(p->spec, p->cells);
  ValidateCells(p->spec, p->cells);
  if (!root) return;
  const std::string& out = flags.out;
  const OrderedJson given = SpecJson(p->spec, p->cells, p->runs);
  std::error_code error;
  const bool exists = fs::exists(out, error);
  if (exists && !fs::is_directory(out, error)) {
    throw InputError("--out", out, "a folder for the sweep (it is a file)");
  }
  const bool resumed = exists && fs::exists(out + "/sweep.json", error);
  if (exists && !resumed && !fs::is_empty(out, error)) {
    throw InputError("--out", out,
                     "a new folder, or the folder of this sweep (with sweep.json); it holds other "
                     "files (nothing was changed)");
  }
  if (resumed) {
    try {
      CheckSameSweep(out, ReadJsonFile(out + "/sweep.json"), given);
    } catch (const nlohmann::json::exception& e) {
      throw InputError(out + "/sweep.json", "unexpected content",
                       std::string("the file rlsf sweep wrote (") + e.what() + ")");
    }
  }
  if (!flags.dry_run) {
    if (!exists) {
      fs::create_directories(out, error);
      if (error)
        throw InputError("--out", out, "a folder that can be created (" + error.message() + ")");
    }
    lock->emplace(out);
  }
  for (const RunSpec& run : p->runs) {
    CheckRunConfig(p->spec, p->cells[run.cell], run, out + "/" + run.name);
    p->states.push_back(Classify(out + "/" + run.name));
  }
  if (!flags.dry_run && !resumed) {
    WriteFileAtomically(out + "/sweep.json", [&](std::ostream& o) { o << given.dump(2) << "\n"; });
  }
}

void PrintPlan(const Prepared& p, const SweepFlags& flags) {
  for (std::size_t r = 0; r < p.runs.size(); ++r) {
    const RunSpec& run = p.runs[r];
    const std::string run_path = flags.out + "/" + run.name;
    std::string command;
    if (p.states[r] != RunState::kDone) {
      command = ShellLine(TrainArguments(p.spec, p.cells[run.cell], run.seed, run_path,
                                         p.states[r] == RunState::kResume));
    }
    fmt::print("{}  {}  {}\n", run.name, StateName(p.states[r]), command);
  }
}

int Sweep(const SweepFlags& flags) {
  const Ranks ranks(flags.mpi);
  Prepared p;
  std::optional<SweepLock> lock;
  // A refusal on any rank stops every rank; each rank with an error reports it unless rank 0
  // reports one too (the same one, as a rule: every rank resolves the same files).
  std::exception_ptr refusal;
  try {
    Prepare(flags, ranks.root(), &p, &lock);
  } catch (const std::exception&) {
    refusal = std::current_exception();
  }
  std::vector<int> refused(static_cast<std::size_t>(ranks.size()), 0);
  refused[static_cast<std::size_t>(ranks.rank())] = refusal ? 1 : 0;
  ranks.MaxInPlace(&refused);
  if (std::find(refused.begin(), refused.end(), 1) != refused.end()) {
    if (refusal && (ranks.root() || refused[0] == 0)) std::rethrow_exception(refusal);
    return 2;
  }
  if (flags.dry_run) {
    if (ranks.root()) PrintPlan(p, flags);
    return 0;
  }

  const SweepStopSignals signals;
  std::signal(SIGCHLD, SIG_DFL);  // an inherited SIG_IGN would reap the runs before waitpid
  RunContext context{&p.spec, &p.cells, &p.runs, flags.out, flags.jobs};
  if (ranks.root()) {
    const auto count = [&](RunState s) { return std::count(p.states.begin(), p.states.end(), s); };
    fmt::print(stderr,
               "sweep: {} runs ({} cells x {} seeds) in {}: {} finished already, {} to resume, {} "
               "to restart, {} new; {} at a time{}\n",
               p.runs.size(), p.cells.size(), p.spec.seeds, flags.out, count(RunState::kDone),
               count(RunState::kResume), count(RunState::kRestart), count(RunState::kNew),
               flags.jobs,
               ranks.size() > 1 ? fmt::format(" on each of {} ranks", ranks.size()) : "");
  }
  std::vector<int> outcomes(p.runs.size(), kNotRun);
  int interrupted = 0;
  try {
    // Run i belongs to rank i % R; the runs finished already are skipped.
    std::vector<std::size_t> mine;
    for (std::size_t r = 0; r < p.runs.size(); ++r) {
      if (static_cast<int>(r % static_cast<std::size_t>(ranks.size())) != ranks.rank()) continue;
      if (Classify(flags.out + "/" + p.runs[r].name) != RunState::kDone) mine.push_back(r);
    }
    outcomes = Scheduler(context, ranks).Run(mine);
  } catch (const std::exception& e) {
    // Never leave the other ranks waiting below: this rank's unfinished runs count as failed.
    fmt::print(stderr, "{}failed: {}\n", ranks.Prefix(), e.what());
    for (std::size_t r = 0; r < p.runs.size(); ++r) {
      if (outcomes[r] == kNotRun &&
          static_cast<int>(r % static_cast<std::size_t>(ranks.size())) == ranks.rank()) {
        outcomes[r] = kFailed;
      }
    }
  }
  interrupted = sweep_stop_requested.load() ? 1 : 0;
  outcomes.push_back(interrupted);
  ranks.MaxInPlace(&outcomes);
  interrupted = outcomes.back();
  outcomes.pop_back();

  int code = 0;
  if (ranks.root()) {
    try {
      const ResultCounts counts = WriteResults(context, outcomes);
      fmt::print(
          "sweep: {} runs: {} ok, {} failed, {} incomplete; results in {}/results.csv and "
          "{}/results.md\n",
          p.runs.size(), counts.ok, counts.failed, counts.incomplete, flags.out, flags.out);
      for (const std::string& run : counts.failed_runs) {
        fmt::print(stderr, "sweep: failed: {}/{} (log {}/{}.log)\n", flags.out, run, flags.out,
                   run);
      }
      if (interrupted) {
        fmt::print(stderr, "sweep: interrupted; rerun the same command to continue\n");
        code = 130;
      } else if (counts.failed > 0 || counts.incomplete > 0) {
        code = 1;
      }
    } catch (const std::exception& e) {
      fmt::print(stderr, "rlsf: failed: writing the results: {}\n", e.what());
      code = 1;
    }
  }
  return ranks.Broadcast(code);
}

}  // namespace

void AddSweepCommands(CLI::App& app, Action& action) {
  auto flags = std::make_shared<SweepFlags>();
  CLI::App* s = app.add_subcommand(
      "sweep", "Train a grid of configs x seeds, J runs at a time (resumable; --mpi on a cluster)");
  s->add_option("--config", flags->config_path,
                "YAML experiment file, or a sweep file (top-level `sweep:` mapping)");
  s->add_option("--grid", flags->grid,
                "key=v1,v2,... one grid axis (repeatable; [a, b] is one list value)")
      ->take_all();
  s->add_option("--seeds", flags->seeds, "seeds per grid cell (default 1, or the sweep file's)");
  s->add_option("--seed-base", flags->seed_base, "the first seed (default 1)");
  s->add_option("--jobs", flags->jobs, "runs at a time (on each MPI rank)");
  s->add_option("--out", flags->out, "the sweep's folder (rerun the same command to resume)");
  s->add_option("--set", flags->overrides, "key=value override for every run (repeatable)")
      ->take_all();
  s->add_flag("--dry-run", flags->dry_run, "validate and list the runs, write nothing");
  s->add_flag("--mpi", flags->mpi, "share the runs among MPI ranks (mpirun / srun)");
  s->callback([&action, flags, s] {
    flags->seeds_given = s->count("--seeds") > 0;
    flags->seed_base_given = s->count("--seed-base") > 0;
    action = [flags] { return Sweep(*flags); };
  });
}

}  // namespace rlsf::apps
