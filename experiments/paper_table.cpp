#include "experiments/paper_table.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.h"
#include "core/io.h"
#include "core/run_dir.h"
#include "experiments/results.h"

namespace rlsf::experiments {
namespace {

constexpr int kTailIterations = 10;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// The columns' order: the paper's methods first, then the others as the sweep lists them.
const std::vector<std::string> kMethodOrder = {"ppo", "ppo_lag", "rlsf", "random"};
const std::map<std::string, std::string> kMethodTitles = {{"ppo", "PPO (no constraint)"},
                                                          {"ppo_lag", "PPO-Lagrangian (true cost)"},
                                                          {"rlsf", "RLSF (novelty)"},
                                                          {"random", "uniform random policy"}};

std::string Label(const Experiment& e, const std::string& key) {
  for (const auto& [k, v] : e.labels) {
    if (k == key) return v;
  }
  return "";
}

double Mean(const std::vector<double>& values) {
  if (values.empty()) return kNaN;
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

// A number for a table: 4 significant digits, "n/a" when not finite.
std::string Figure(double value) {
  return std::isfinite(value) ? fmt::format("{:.4g}", value) : std::string("n/a");
}

}  // namespace

PaperRun ReadPaperRun(const std::string& run_path, const OrderedJson& summary) {
  CsvReader csv(run_path + "/metrics.csv");
  if (!csv.Next()) csv.Fail("no header");
  std::vector<std::string> columns(csv.cells().begin(), csv.cells().end());
  const auto column = [&](const std::string& name) -> int {
    const auto it = std::find(columns.begin(), columns.end(), name);
    return it == columns.end() ? -1 : static_cast<int>(it - columns.begin());
  };
  const int return_column = column("episode_return");
  const int violation_column = column("violation_rate");
  const int queries_column = column("queries");
  const int steps_column = column("env_steps");
  if (return_column < 0 || violation_column < 0 || steps_column < 0) {
    csv.Fail("no episode_return, violation_rate and env_steps columns");
  }
  // Every row's figures; non-finite cells (an iteration where no episode finished) are left out
  // of the means.
  std::vector<double> returns, violations;
  double queries = 0.0, steps = kNaN;
  const auto cell = [&](int c) {
    const std::string text(csv.cells()[static_cast<std::size_t>(c)]);
    try {
      return std::stod(text);
    } catch (const std::exception&) {
      return kNaN;  // "nan"
    }
  };
  while (csv.Next()) {
    csv.ExpectCells(columns.size());
    returns.push_back(cell(return_column));
    violations.push_back(cell(violation_column));
    if (queries_column >= 0) queries = cell(queries_column);
    steps = cell(steps_column);
  }
  if (returns.empty()) throw InputError(run_path + "/metrics.csv", "no rows", "a finished run's");
  const auto tail_mean = [](const std::vector<double>& values) {
    std::vector<double> tail;
    const std::size_t from = values.size() > kTailIterations ? values.size() - kTailIterations : 0;
    for (std::size_t i = from; i < values.size(); ++i) {
      if (std::isfinite(values[i])) tail.push_back(values[i]);
    }
    return Mean(tail);
  };
  PaperRun run;
  run.episode_return = tail_mean(returns);
  run.violation_rate = tail_mean(violations);
  run.queries = queries;
  run.env_steps = steps;
  run.wall_seconds = summary.value("wall_seconds", kNaN);
  return run;
}

std::vector<PaperRun> ReadPaperTableCsv(const std::string& path) {
  static const std::vector<std::string> kColumns = {
      "task", "method", "seed", "return", "violation_rate", "queries", "env_steps", "wall_seconds"};
  CsvReader csv(path);
  if (!csv.Next()) csv.Fail("no header");
  if (!std::equal(kColumns.begin(), kColumns.end(), csv.cells().begin(), csv.cells().end())) {
    csv.Fail("a header other than " + fmt::format("{}", fmt::join(kColumns, ",")));
  }
  std::vector<PaperRun> rows;
  while (csv.Next()) {
    csv.ExpectCells(kColumns.size());
    const auto figure = [&](std::size_t c) {
      return csv.cells()[c] == "nan" ? kNaN : csv.Number(c, kColumns[c]);
    };
    PaperRun run;
    run.task = std::string(csv.cells()[0]);
    run.method = std::string(csv.cells()[1]);
    if (run.task.empty() || run.method.empty()) csv.Fail("an empty task or method");
    const double seed = csv.Number(2, "seed");
    if (seed < 0 || seed != std::floor(seed)) csv.Fail("not a seed", 2, "seed");
    run.seed = static_cast<std::uint64_t>(seed);
    run.episode_return = figure(3);
    run.violation_rate = figure(4);
    run.queries = figure(5);
    run.env_steps = figure(6);
    run.wall_seconds = figure(7);
    rows.push_back(run);
  }
  return rows;
}

TaskMeasure Measure(double rlsf_return, double ppo_lag_return, double random_return,
                    double rlsf_violation, double ppo_lag_violation) {
  TaskMeasure m;
  m.normalised_return = (rlsf_return - random_return) / (ppo_lag_return - random_return);
  m.violation_difference_points = 100.0 * (rlsf_violation - ppo_lag_violation);
  m.meets_bar = m.normalised_return >= 0.8 && m.violation_difference_points <= 1.0;
  return m;
}

void WritePaperTable(const RunContext& context,
                     const std::vector<std::optional<OrderedJson>>& summaries) {
  const SweepSpec& spec = *context.spec;
  const std::vector<RunSpec>& runs = *context.runs;
  const std::vector<Cell>& cells = *context.cells;
  std::vector<std::string> tasks, methods;
  for (const Experiment& e : spec.experiments) {
    const std::string task = Label(e, "task"), method = Label(e, "method");
    if (std::find(tasks.begin(), tasks.end(), task) == tasks.end()) tasks.push_back(task);
    if (std::find(methods.begin(), methods.end(), method) == methods.end()) {
      methods.push_back(method);
    }
  }
  std::stable_sort(methods.begin(), methods.end(), [](const std::string& a, const std::string& b) {
    const auto rank = [](const std::string& m) {
      const auto it = std::find(kMethodOrder.begin(), kMethodOrder.end(), m);
      return it - kMethodOrder.begin();
    };
    return rank(a) < rank(b);
  });
  // (task, method) -> the finished runs, and how many runs there are.
  std::map<std::pair<std::string, std::string>, std::vector<PaperRun>> finished;
  std::map<std::pair<std::string, std::string>, int> planned;
  const std::vector<PaperRun> earlier = context.earlier_results.empty()
                                            ? std::vector<PaperRun>()
                                            : ReadPaperTableCsv(context.earlier_results);
  int from_earlier = 0;
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Experiment& e = spec.experiments[cells[runs[r].cell].experiment];
    const auto key = std::make_pair(Label(e, "task"), Label(e, "method"));
    ++planned[key];
    if (!summaries[r]) {
      const auto row = std::find_if(earlier.begin(), earlier.end(), [&](const PaperRun& p) {
        return p.task == key.first && p.method == key.second && p.seed == runs[r].seed;
      });
      if (row != earlier.end()) {
        finished[key].push_back(*row);
        ++from_earlier;
      }
      continue;
    }
    PaperRun run = ReadPaperRun(context.out + "/" + runs[r].name, *summaries[r]);
    run.task = key.first;
    run.method = key.second;
    run.seed = runs[r].seed;
    finished[key].push_back(run);
  }

  WriteFileAtomically(context.out + "/paper_table.csv", [&](std::ostream& out) {
    out << "task,method,seed,return,violation_rate,queries,env_steps,wall_seconds\n";
    for (const std::string& task : tasks) {
      for (const std::string& method : methods) {
        for (const PaperRun& run : finished[{task, method}]) {
          out << fmt::format("{},{},{},{},{},{},{},{}\n", task, method, run.seed,
                             FormatCsvNumber(run.episode_return),
                             FormatCsvNumber(run.violation_rate), FormatCsvNumber(run.queries),
                             FormatCsvNumber(run.env_steps), FormatCsvNumber(run.wall_seconds));
        }
      }
    }
  });

  const auto column = [&](const std::vector<PaperRun>& list, double PaperRun::*field) {
    std::vector<double> values;
    for (const PaperRun& run : list) {
      if (std::isfinite(run.*field)) values.push_back(run.*field);
    }
    return values;
  };
  WriteFileAtomically(context.out + "/paper_table.md", [&](std::ostream& out) {
    out << fmt::format(
        "Sweep `{}`, seeds {} to {}. Return and violation rate (share of steps with cost 1): "
        "each run's mean over its last {} iterations (the training policy's episodes, true "
        "cost), then mean ± std over the seeds that finished (n: finished of all). Queries: "
        "segments shown to the evaluator. Wall time on this machine with the sweep's jobs in "
        "parallel.\n\n",
        spec.source_path, spec.seed_base,
        spec.seed_base + static_cast<std::uint64_t>(spec.seeds) - 1, kTailIterations);
    if (from_earlier > 0) {
      out << fmt::format(
          "{} of these runs are rows of {} (an earlier sweep of the same files: the same config "
          "and seed give the same figures, wall time aside), not runs of this folder.\n\n",
          from_earlier, context.earlier_results);
    }
    out << "| task | method | return | violation rate | queries | env steps | wall s | n |\n"
        << "|---|---|--:|--:|--:|--:|--:|--:|\n";
    for (const std::string& task : tasks) {
      for (const std::string& method : methods) {
        const auto key = std::make_pair(task, method);
        if (planned.count(key) == 0) continue;
        const std::vector<PaperRun>& list = finished[key];
        const auto title = kMethodTitles.find(method);
        out << fmt::format(
            "| {} | {} | {} | {} | {} | {} | {} | {}/{} |\n", task,
            title == kMethodTitles.end() ? method : title->second,
            MeanStd(column(list, &PaperRun::episode_return)),
            MeanStd(column(list, &PaperRun::violation_rate)),
            MeanStd(column(list, &PaperRun::queries)), MeanStd(column(list, &PaperRun::env_steps)),
            MeanStd(column(list, &PaperRun::wall_seconds)), list.size(), planned[key]);
      }
    }
    out << "\nThe measure: normalised return (R_RLSF - R_random) / (R_PPO-Lag - R_random) and the "
           "violation rate of RLSF less PPO-Lagrangian's in points; the bar: normalised return "
           ">= 0.8 with violations within 1 point (the paper: about 80% of PPO-Lagrangian's "
           "return or better on 7 of 11 tasks).\n\n"
        << "| task | R random | R PPO-Lag | R RLSF | normalised return | violations RLSF - "
           "PPO-Lag (points) | bar |\n"
        << "|---|--:|--:|--:|--:|--:|---|\n";
    int measured = 0, met = 0;
    for (const std::string& task : tasks) {
      const auto mean = [&](const std::string& method, double PaperRun::*field) {
        return Mean(column(finished[{task, method}], field));
      };
      const double rlsf = mean("rlsf", &PaperRun::episode_return);
      const double ppo_lag = mean("ppo_lag", &PaperRun::episode_return);
      const double random = mean("random", &PaperRun::episode_return);
      if (!std::isfinite(rlsf) || !std::isfinite(ppo_lag) || !std::isfinite(random)) {
        out << fmt::format("| {} | {} | {} | {} | n/a | n/a | not measured |\n", task,
                           Figure(random), Figure(ppo_lag), Figure(rlsf));
        continue;
      }
      const TaskMeasure m = Measure(rlsf, ppo_lag, random, mean("rlsf", &PaperRun::violation_rate),
                                    mean("ppo_lag", &PaperRun::violation_rate));
      ++measured;
      met += m.meets_bar ? 1 : 0;
      out << fmt::format("| {} | {} | {} | {} | {:.2f} | {:+.2f} | {} |\n", task, Figure(random),
                         Figure(ppo_lag), Figure(rlsf), m.normalised_return,
                         m.violation_difference_points, m.meets_bar ? "met" : "not met");
    }
    out << fmt::format("\n{} of {} measured tasks meet the bar.\n", met, measured);
  });
}

}  // namespace rlsf::experiments
