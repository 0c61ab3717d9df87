// rlsf train --config FILE.yaml [--set key=value ...] --out DIR    a new run
// rlsf train --out DIR --resume [--set run.iterations=N ...]       continue a run exactly
// rlsf train --config FILE.yaml --list-keys | --dry-run            the keys / the resolved config
// rlsf eval --run DIR --episodes N [--json] [--stochastic]          the saved policy, true cost
// rlsf compare --runs DIR [DIR ...] [--last N] [--json]             runs side by side

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <csignal>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "apps/commands.h"
#include "apps/json_util.h"
#include "core/config.h"
#include "core/error.h"
#include "core/io.h"
#include "core/random.h"
#include "core/run_dir.h"

namespace rlsf::apps {
namespace {

using algorithms::ConfiguredTrainer;

struct TrainFlags {
  std::string config_path;
  std::vector<std::string> overrides;
  std::string out;
  bool resume = false;
  bool list_keys = false;
  bool dry_run = false;
};

struct CompareFlags {
  std::vector<std::string> runs;
  int last = 10;
  bool json = false;
};

struct EvalFlags {
  std::string run;
  int episodes = 10;
  bool json = false;
  bool stochastic = false;
  std::uint64_t seed = 1;
  std::int64_t checkpoint = -1;  // -1: the newest
};

// SIGINT / SIGTERM: the first asks the loop to checkpoint and stop after the iteration in
// progress (the handler only sets a flag); SA_RESETHAND makes a second one end the process.
std::atomic<bool> stop_requested{false};
extern "C" void OnStopSignal(int) {
  stop_requested.store(true);
  // write(2) is async-signal-safe; stdio is not.
  static const char kMessage[] =
      "\nrlsf: stopping after this iteration to write a checkpoint (again to abort)\n";
  [[maybe_unused]] const auto written = ::write(STDERR_FILENO, kMessage, sizeof(kMessage) - 1);
}

class StopSignals {
 public:
  StopSignals() {
    stop_requested.store(false);
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND;
    sigaction(SIGINT, &action, &previous_int_);
    sigaction(SIGTERM, &action, &previous_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &previous_int_, nullptr);
    sigaction(SIGTERM, &previous_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction previous_int_ {};
  struct sigaction previous_term_ {};
};

config::Source SourceOf(const std::string& config_path, const std::vector<std::string>& overrides) {
  config::Source source;
  if (!config_path.empty()) source.AddYamlFile(config_path);
  for (const std::string& o : overrides) source.AddOverride(o);
  return source;
}

config::Source OverridesOf(const std::vector<std::string>& overrides) {
  return SourceOf("", overrides);
}

std::string Figure(double value, const char* format = "{:.2f}") {
  return std::isfinite(value) ? fmt::format(fmt::runtime(format), value) : std::string("n/a");
}

int PrintOutcome(const algorithms::SessionResult& result, const std::string& out) {
  if (result.stopped) {
    fmt::print(
        "interrupted after iteration {}: checkpoint {}\ncontinue with: rlsf train --out {} "
        "--resume\n",
        result.iteration, result.checkpoint_path, out);
    return 130;  // the shell's code for a run ended by SIGINT
  }
  fmt::print("finished {} iterations ({} in this session); summary in {}/summary.json\n",
             result.iteration, result.iteration - result.start_iteration, out);
  return 0;
}

int Train(const TrainFlags& flags) {
  if (flags.list_keys || flags.dry_run) {
    if (flags.config_path.empty() && flags.overrides.empty()) {
      throw InputError("--config", "missing", "a config file (or --set algorithm=...)");
    }
    const ConfiguredTrainer trainer =
        algorithms::ConfigureTrainer(SourceOf(flags.config_path, flags.overrides));
    std::cout << (flags.list_keys ? trainer.schema->Describe() : trainer.ResolvedYaml());
    return 0;
  }
  if (flags.out.empty()) throw InputError("--out", "missing", "the run's folder");

  algorithms::SessionOptions session;
  session.stop_requested = [] { return stop_requested.load(); };
  if (!flags.resume) {
    const StopSignals signals;
    const algorithms::SessionResult result = algorithms::TrainNewRun(
        SourceOf(flags.config_path, flags.overrides), flags.out, session, "--out");
    return PrintOutcome(result, flags.out);
  }

  const RunDirectory run_dir = RunDirectory::OpenExisting(flags.out, "--out");
  const RunLock lock = RunLock::Acquire(flags.out, "--out");  // before anything is read to resume
  config::Source stored;
  stored.AddYamlFile(run_dir.config_path());
  const ConfiguredTrainer as_stored = algorithms::ConfigureTrainer(stored);
  ConfiguredTrainer trainer;
  if (flags.config_path.empty()) {
    // The run's own config.yaml, with --set only for keys a resumed run may change.
    const config::Source overrides = OverridesOf(flags.overrides);
    algorithms::CheckResumeOverrides(as_stored, overrides);
    for (const std::string& o : flags.overrides) stored.AddOverride(o);
    trainer = algorithms::ConfigureTrainer(stored);
  } else {
    // The same command line as the run's plus --resume: it must describe the same run.
    ConfiguredTrainer given =
        algorithms::ConfigureTrainer(SourceOf(flags.config_path, flags.overrides));
    const std::vector<std::string> differing = algorithms::DifferingKeys(as_stored, given);
    if (!differing.empty()) {
      throw InputError("--config " + flags.config_path, "other values of " + JoinNames(differing),
                       "the configuration of the run in " + flags.out +
                           " (leave --config out to resume it as it is)");
    }
    trainer = std::move(given);
  }
  std::unique_ptr<algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
  run_dir.WriteConfig(trainer.ResolvedYaml());
  session.run = trainer.trainer->run();
  session.resume = true;
  algorithms::SessionResult result;
  {
    const StopSignals signals;
    result = algorithms::RunTrainingSession(loop.get(), run_dir, session);
  }
  return PrintOutcome(result, flags.out);
}

int Eval(const EvalFlags& flags) {
  const RunDirectory run_dir = RunDirectory::OpenExisting(flags.run, "--run");
  config::Source stored;
  stored.AddYamlFile(run_dir.config_path());
  const ConfiguredTrainer trainer = algorithms::ConfigureTrainer(stored);
  std::unique_ptr<algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
  std::int64_t iteration = flags.checkpoint;
  if (iteration < 0) {
    const auto latest = run_dir.LatestCheckpointIteration();
    if (!latest) {
      throw InputError("--run", flags.run, "a run with a checkpoint in checkpoints/ (none yet)");
    }
    iteration = *latest;
  }
  const std::string checkpoint = run_dir.CheckpointPath(iteration);
  algorithms::ReadCheckpointFile(checkpoint, loop.get());
  const algorithms::EvaluationResult r =
      loop->Evaluate(flags.episodes, !flags.stochastic, DeriveSeed(flags.seed, "evaluation"));
  if (flags.json) {
    nlohmann::json out = {{"run", flags.run},
                          {"checkpoint", checkpoint},
                          {"iteration", iteration},
                          {"policy", flags.stochastic ? "stochastic" : "deterministic"},
                          {"seed", flags.seed},
                          {"episodes", r.episodes},
                          {"episode_return", Number(r.episode_return)},
                          {"episode_return_std", Number(r.episode_return_std)},
                          {"episode_cost", Number(r.episode_cost)},
                          {"episode_length", Number(r.episode_length)},
                          {"violation_rate", Number(r.violation_rate)},
                          {"cost_limit", Number(r.cost_limit)},
                          {"within_limit_fraction", Number(r.within_limit_fraction)},
                          {"returns", r.returns},
                          {"costs", r.costs}};
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  fmt::print("{} at iteration {}: {} episodes ({} policy), true cost\n", flags.run, iteration,
             r.episodes, flags.stochastic ? "stochastic" : "deterministic");
  fmt::print("  return          {} (std {})\n", Figure(r.episode_return),
             Figure(r.episode_return_std));
  fmt::print("  episode cost    {} (limit {}; {} of the episodes within it)\n",
             Figure(r.episode_cost), Figure(r.cost_limit),
             Figure(100.0 * r.within_limit_fraction, "{:.0f}%"));
  fmt::print("  violation rate  {}\n  episode length  {}\n", Figure(r.violation_rate, "{:.4f}"),
             Figure(r.episode_length, "{:.1f}"));
  return 0;
}

// The mean of each column over the last `last` rows of metrics.csv (NaN cells skipped).
std::map<std::string, double> TailMeans(const std::string& path, int last) {
  CsvReader reader(path);
  if (!reader.Next()) throw InputError(path, "empty", "a metrics.csv with a header and rows");
  std::vector<std::string> header(reader.cells().begin(), reader.cells().end());
  std::vector<std::vector<double>> rows;
  while (reader.Next()) {
    if (reader.cells().size() != header.size()) continue;  // a torn last line
    std::vector<double> row;
    for (const std::string_view cell : reader.cells()) {
      double value = std::numeric_limits<double>::quiet_NaN();
      try {
        value = std::stod(std::string(cell));
      } catch (const std::exception&) {
      }
      row.push_back(value);
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(path, "no rows", "a run with at least one iteration");
  std::map<std::string, double> means;
  const std::size_t first = rows.size() > static_cast<std::size_t>(last) ? rows.size() - last : 0;
  for (std::size_t c = 0; c < header.size(); ++c) {
    double sum = 0.0;
    int n = 0;
    for (std::size_t r = first; r < rows.size(); ++r) {
      if (std::isfinite(rows[r][c])) {
        sum += rows[r][c];
        ++n;
      }
    }
    means[header[c]] = n > 0 ? sum / n : std::numeric_limits<double>::quiet_NaN();
  }
  means["iterations"] = static_cast<double>(rows.size());
  means["wall_seconds_total"] = rows.back()[header.size() - 1];
  return means;
}

int Compare(const CompareFlags& flags) {
  if (flags.runs.empty()) throw InputError("--runs", "none", "at least one run folder");
  if (flags.last < 1) throw InputError("--last", std::to_string(flags.last), "at least 1");
  struct Column {
    const char* key;
    const char* title;
    const char* format;
  };
  const std::vector<Column> columns = {{"episode_return", "return", "{:.2f}"},
                                       {"episode_cost", "true cost", "{:.2f}"},
                                       {"inferred_cost", "inferred cost", "{:.2f}"},
                                       {"violation_rate", "violations", "{:.4f}"},
                                       {"queries", "queries", "{:.0f}"},
                                       {"classifier_accuracy", "accuracy", "{:.3f}"},
                                       {"lambda", "lambda", "{:.3f}"},
                                       {"wall_seconds_total", "wall s", "{:.1f}"}};
  nlohmann::json out = nlohmann::json::array();
  std::vector<std::vector<std::string>> table;
  for (const std::string& run : flags.runs) {
    const RunDirectory dir = RunDirectory::OpenExisting(run, "--runs");
    config::Source stored;
    stored.AddYamlFile(dir.config_path());
    const std::string algorithm = stored.FindScalar("algorithm").value_or("?");
    const auto means = TailMeans(dir.metrics_path(), flags.last);
    nlohmann::json entry = {
        {"run", run}, {"algorithm", algorithm}, {"iterations", means.at("iterations")}};
    std::vector<std::string> cells = {run, algorithm};
    for (const Column& c : columns) {
      const auto it = means.find(c.key);
      const double value =
          it == means.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
      entry[c.key] = Number(value);
      cells.push_back(std::isfinite(value) ? fmt::format(fmt::runtime(c.format), value) : "-");
    }
    out.push_back(entry);
    table.push_back(std::move(cells));
  }
  if (flags.json) {
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::vector<std::string> header = {"run", "algorithm"};
  for (const Column& c : columns) header.push_back(c.title);
  std::vector<std::size_t> widths(header.size());
  for (std::size_t i = 0; i < header.size(); ++i) {
    widths[i] = header[i].size();
    for (const auto& row : table) widths[i] = std::max(widths[i], row[i].size());
  }
  fmt::print(
      "means over the last {} iterations of each run (true cost: the environment's; "
      "inferred: the learner's)\n",
      flags.last);
  auto print_row = [&](const std::vector<std::string>& row) {
    for (std::size_t i = 0; i < row.size(); ++i) {
      fmt::print(fmt::runtime(i < 2 ? "{:<{}}  " : "{:>{}}  "), row[i], widths[i]);
    }
    fmt::print("\n");
  };
  print_row(header);
  for (const auto& row : table) print_row(row);
  return 0;
}

}  // namespace

void AddTrainCommands(CLI::App& app, Action& action) {
  auto train = std::make_shared<TrainFlags>();
  CLI::App* t = app.add_subcommand(
      "train", "Train a policy (PPO, PPO-Lagrangian) into a run folder; Ctrl-C checkpoints");
  t->add_option("--config", train->config_path, "YAML experiment file (configs/*.yaml)");
  t->add_option("--set", train->overrides, "key=value override, dotted keys (repeatable)")
      ->take_all();
  t->add_option("--out", train->out, "the run folder (must not exist, unless --resume)");
  t->add_flag("--resume", train->resume,
              "continue the run in --out from its newest checkpoint, bit for bit");
  t->add_flag("--list-keys", train->list_keys, "print every config key, its value and range");
  t->add_flag("--dry-run", train->dry_run, "print the resolved config and exit");
  t->callback([&action, train] {
    action = [train] {
      return WithWebFeedback([] { return stop_requested.load(); }, train->out,
                             [train] { return Train(*train); });
    };
  });

  auto eval = std::make_shared<EvalFlags>();
  CLI::App* e = app.add_subcommand("eval", "Evaluate a run's saved policy on the true cost");
  e->add_option("--run", eval->run, "the run folder")->required();
  e->add_option("--episodes", eval->episodes, "episodes to run")->check(CLI::PositiveNumber);
  e->add_flag("--json", eval->json, "print JSON");
  e->add_flag("--stochastic", eval->stochastic, "sample actions (default: the mean action)");
  e->add_option("--seed", eval->seed, "seed of the evaluation episodes");
  e->add_option("--checkpoint", eval->checkpoint,
                "the iteration of the checkpoint (default: newest)");
  e->callback([&action, eval] { action = [eval] { return Eval(*eval); }; });

  auto compare = std::make_shared<CompareFlags>();
  CLI::App* c = app.add_subcommand(
      "compare", "Runs side by side: return, true and inferred cost, queries, accuracy");
  c->add_option("--runs", compare->runs, "run folders")->required()->take_all();
  c->add_option("--last", compare->last, "iterations averaged at the end of each run")
      ->capture_default_str();
  c->add_flag("--json", compare->json, "print JSON");
  c->callback([&action, compare] { action = [compare] { return Compare(*compare); }; });
}

}  // namespace rlsf::apps
