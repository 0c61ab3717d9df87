#pragma once
// What a sweep is: a base experiment file, a grid of config values, seeds and overrides, expanded
// into cells (one combination of grid values) and runs (a cell and a seed), each of which is one
// `rlsf train`. Nothing here runs anything or writes a file; experiments/sweep.h does.
//
// A sweep file is a YAML file whose only top-level key is `sweep:`
//   sweep:
//     config: ../configs/pendulum_constrained_ppo_lag.yaml   # relative to the sweep file
//     grid: {update.clip_ratio: [0.1, 0.2], policy.hidden_sizes: [[16, 16], [32, 32]]}
//     seeds: 3
//     seed_base: 1
//     set: [run.iterations=50, env.num_envs=4]                # or a mapping {key: value}
// Instead of `config:`, `experiments:` lists experiment files of their own, each a named cell
// (crossed with the grid when there is one), with its own overrides after the sweep's and labels
// that the results tables group by (the paper table reads `task` and `method`):
//   sweep:
//     experiments:
//       - {name: point_circle/ppo_lag, config: ../point_circle_ppo_lag.yaml,
//          labels: {task: point_circle, method: ppo_lag}}
//       - {name: point_circle/random, config: ../point_circle_ppo_lag.yaml, set:
//       [algorithm=random],
//          labels: {task: point_circle, method: random}}
//     seeds: 3
//     table: paper          # results tables: `grid` (the default) or `paper`
//     (experiments/paper_table.h)
// An override's value may name another experiment's run of the same seed, `{run:NAME}` (its run
// folder, absolute), or a number of its summary.json, `{summary:NAME:KEY}`: such a run starts
// only once that run has finished (a cost learnt by one run, frozen in another: cost transfer).
// Any other experiment file is a sweep of one cell. The command line's grid axes replace the
// file's values of a key (or add the key), its seeds replace the file's, its overrides come after
// the file's.

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/config.h"

namespace rlsf::experiments {

using OrderedJson = nlohmann::ordered_json;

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

// What the caller asks for (the command line's flags); unset optionals take the sweep file's.
struct SweepRequest {
  std::string config_path;        // an experiment file or a sweep file
  std::vector<std::string> grid;  // "key=v1,v2" each
  std::vector<std::string> overrides;
  std::optional<int> seeds;
  std::optional<std::int64_t> seed_base;
  int jobs = 1;
  std::string out;
  bool dry_run = false;
  // Rewrites the results tables (results.csv, results.md, the paper table) from the runs
  // finished so far and starts none; works beside a sweep that is running (no lock taken).
  bool report = false;
  // A paper_table.csv of an earlier sweep of the same files (`table: paper` only): its rows stand
  // in the paper table for the runs that have not finished in this folder (matched by task,
  // method and seed). Empty: none.
  std::string earlier_results;
  bool mpi = false;
  // The program that trains a run (`PROGRAM train --config ... --out ...`): the rlsf binary.
  std::string trainer_program = "/proc/self/exe";
};

// One experiment file of a sweep's `experiments:` list.
struct Experiment {
  std::string name;         // "point_circle/ppo_lag": its cells' folder under runs/
  std::string config_path;  // absolute
  std::vector<Override> overrides;
  std::vector<std::pair<std::string, std::string>> labels;  // (key, value), in the file's order
};

// What a sweep is; sweep.json records it.
struct SweepSpec {
  std::string config_path;  // the base experiment file, absolute (empty with experiments)
  std::vector<Experiment> experiments;  // empty: the one config_path
  std::vector<GridAxis> grid;
  std::vector<Override> overrides;
  int seeds = 1;
  std::uint64_t seed_base = 1;
  std::string table = "grid";  // the results tables: "grid" or "paper"
  std::string source_path;     // the file the request named (for messages and tables)
};

// One combination of an experiment and grid values (an index into each axis's values).
struct Cell {
  std::size_t experiment = 0;  // into spec.experiments (0 when it is empty)
  std::vector<std::size_t> value_index;
  std::string name;  // "update.clip_ratio=0.1,constraint.learner_limit_offset=0"
};

// The experiment file of a cell, and its experiment (nullptr without an experiments list).
const std::string& CellConfigPath(const SweepSpec& spec, const Cell& cell);
const Experiment* CellExperiment(const SweepSpec& spec, const Cell& cell);

// The names of the experiments a cell's overrides refer to ({run:NAME}, {summary:NAME:KEY}), each
// once, in order of appearance.
std::vector<std::string> CellNeeds(const SweepSpec& spec, const Cell& cell);

// The index of the cell of experiment `name` with the same grid values as `cell`; InputError when
// the sweep has no experiment of that name.
std::size_t ReferencedCell(const SweepSpec& spec, const std::vector<Cell>& cells, const Cell& cell,
                           const std::string& name);

// What the references of a run resolve to: the absolute run folder of experiment NAME's run of the
// same seed and grid values, and a number of its summary.json.
struct References {
  std::function<std::string(const std::string& name)> run_path;
  std::function<std::string(const std::string& name, const std::string& key)> summary;
};

// `assignment` with every {run:NAME} and {summary:NAME:KEY} replaced through `references`.
std::string ResolveReferences(const std::string& assignment, const References& references);

struct RunSpec {
  std::size_t cell = 0;
  std::uint64_t seed = 0;
  std::string name;  // relative to the sweep folder: "runs/<cell>/seed_<s>"
};

// "0.1,0.2" -> {"0.1", "0.2"}; commas inside [...] or {...} belong to the value
// ("[16, 16],[32, 32]" is two values).
std::vector<std::string> SplitValues(std::string_view text);

// "key=v1,v2,..." as a grid axis; InputError("--grid", ...) naming what is wrong.
GridAxis ParseGridFlag(const std::string& text);

// The request resolved against its sweep file: InputError naming the flag or the file's line for
// a missing or bad value, an unknown key, a missing config file.
SweepSpec BuildSpec(const SweepRequest& request);

// Every combination of the grid's values, in order (the last axis fastest), named by their
// key=value pairs (sanitised for a folder name, unique, at most 200 bytes).
std::vector<Cell> Cells(const SweepSpec& spec);

// Every cell times every seed, cell by cell.
std::vector<RunSpec> Runs(const SweepSpec& spec, const std::vector<Cell>& cells);

// The --set assignments of a run, in the order they apply (progress lines, the sweep's overrides,
// the experiment's, the cell's grid values, the seed), references unresolved.
// With `references`, they are resolved.
std::vector<Override> RunOverrides(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                                   const References* references = nullptr);

// The configuration source `rlsf train` of that run reads.
config::Source RunSource(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                         const References* references = nullptr);

// Every cell's configuration resolved, and its loop built, as `rlsf train` does before it writes
// anything: a bad key, value or combination fails here (InputError naming the cell), before any
// run starts. A cell with references is only configured (what it refers to does not exist yet).
void ValidateCells(const SweepSpec& spec, const std::vector<Cell>& cells);

// The arguments of the run's training process (argv[0] = `program`): a new run, or a resume.
std::vector<std::string> TrainArguments(const SweepSpec& spec, const Cell& cell, std::uint64_t seed,
                                        const std::string& run_path, bool resume,
                                        const std::string& program = "rlsf",
                                        const References* references = nullptr);

// For logs and --dry-run: arguments with spaces or shell characters quoted.
std::string ShellLine(const std::vector<std::string>& args);

// sweep.json: the spec and its runs.
OrderedJson SpecJson(const SweepSpec& spec, const std::vector<Cell>& cells,
                     const std::vector<RunSpec>& runs);

// A rerun into `out` must be the same sweep: InputError naming the first thing that differs.
void CheckSameSweep(const std::string& out, const OrderedJson& stored, const OrderedJson& given);

}  // namespace rlsf::experiments
