#include "notebooks_export/notebook.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"

namespace rlsf::notebooks_export {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The helpers every other cell calls. `%matplotlib inline` makes plt.show() emit the PNG output
// whatever MPLBACKEND says.
const char kSetupCode[] = R"py(%matplotlib inline
import collections, csv, json, math, os, statistics
import matplotlib.pyplot as plt
from IPython.display import Markdown, display

MAX_MARKED_POINTS = 40  # a line with more points has no markers


def number(text):
    """A CSV or JSON value as a float: nan, inf, empty cells and anything else become NaN."""
    if isinstance(text, bool):
        return float(text)
    try:
        value = float(text)
    except (TypeError, ValueError):
        return math.nan
    return value if math.isfinite(value) else math.nan


_metrics, _summaries, _results = {}, {}, {}


def metrics(run):
    """metrics.csv of a run folder as {column: [value an iteration]}."""
    if run not in _metrics:
        with open(os.path.join(run, 'metrics.csv'), newline='') as f:
            reader = csv.reader(f)
            header = [name.strip() for name in next(reader)]
            columns = {name: [] for name in header}
            for row in reader:
                if len(row) != len(header):
                    continue  # a blank line, or the torn last line of an interrupted run
                for name, cell in zip(header, row):
                    columns[name].append(number(cell))
        _metrics[run] = columns
    return _metrics[run]


def summary(run):
    """summary.json of a run folder; None while the run is unfinished."""
    if run not in _summaries:
        path = os.path.join(run, 'summary.json')
        _summaries[run] = None
        if os.path.exists(path):
            with open(path) as f:
                _summaries[run] = json.load(f)
    return _summaries[run]


def final(run, key):
    """The run's final value: summary.json's number, else the last metrics row's."""
    s = summary(run)
    if s is not None and math.isfinite(number(s.get(key))):
        return number(s[key])
    column = metrics(run).get(key, [])
    return column[-1] if column else math.nan


def mean_std(values):
    """(mean, sample std, count) of the finite values; std is NaN below two values."""
    values = [v for v in values if math.isfinite(v)]
    if not values:
        return math.nan, math.nan, 0
    return (statistics.fmean(values), statistics.stdev(values) if len(values) > 1 else math.nan,
            len(values))


def curve(runs, column):
    """env_steps, mean, min, max at each iteration over the runs with a finite value there."""
    tables = [metrics(run) for run in runs]
    length = max((len(t.get('env_steps', [])) for t in tables), default=0)
    steps, mean, low, high = [], [], [], []
    for i in range(length):
        xs = [t['env_steps'][i] for t in tables
              if i < len(t['env_steps']) and math.isfinite(t['env_steps'][i])]
        ys = [t[column][i] for t in tables
              if column in t and i < len(t[column]) and math.isfinite(t[column][i])]
        steps.append(statistics.fmean(xs) if xs else math.nan)
        mean.append(statistics.fmean(ys) if ys else math.nan)
        low.append(min(ys) if ys else math.nan)
        high.append(max(ys) if ys else math.nan)
    return steps, mean, low, high


def plot_curves(column, title, ylabel, show_cost_limit=False):
    """One line per group of GROUPS against env_steps; a min-max band for several seeds."""
    fig, ax = plt.subplots(figsize=(10, 5.2))
    limits, drawn = [], 0
    banded = sum(len(g['runs']) > 1 and any(math.isfinite(v) for v in curve(g['runs'], column)[1])
                 for g in GROUPS)
    for group in GROUPS:
        steps, mean, low, high = curve(group['runs'], column)
        finite = sum(math.isfinite(v) for v in mean)
        if finite == 0:
            continue
        line, = ax.plot(steps, mean, label=group['label'], linewidth=1.8,
                        linestyle='-' if drawn < 10 else '--',
                        marker='o' if finite <= MAX_MARKED_POINTS else None, markersize=4)
        if len(group['runs']) > 1:
            ax.fill_between(steps, low, high, color=line.get_color(), linewidth=0,
                            alpha=0.2 if banded <= 3 else 0.1,
                            where=[math.isfinite(a) and math.isfinite(b) for a, b in zip(low, high)])
        limits += [final(run, 'cost_limit') for run in group['runs']]
        drawn += 1
    if show_cost_limit and limits and math.isfinite(limits[0]) and all(l == limits[0] for l in limits):
        ax.axhline(limits[0], color='0.35', linestyle='--', linewidth=1.2,
                   label=f'cost limit {limits[0]:g}')
    ax.set_title(title)
    ax.set_xlabel('environment steps')
    ax.set_ylabel(ylabel)
    ax.grid(alpha=0.3)
    ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize='small')
    fig.tight_layout()
    plt.show()


def fmt(value):
    return 'n/a' if not math.isfinite(value) else f'{value:.4g}'


def fmt_stats(values):
    mean, std, count = mean_std(values)
    if count == 0:
        return 'n/a'
    return fmt(mean) if count < 2 else f'{fmt(mean)} ± {fmt(std)}'


def show_table(header, rows):
    cell = lambda c: str(c).replace('|', '\\|')
    lines = ['| ' + ' | '.join(map(cell, header)) + ' |', '|' + ' --- |' * len(header)]
    lines += ['| ' + ' | '.join(map(cell, row)) + ' |' for row in rows]
    display(Markdown('\n'.join(lines)))


FINAL_COLUMNS = ['episode_return', 'episode_cost', 'violation_rate', 'cost_limit', 'lambda',
                 'inferred_cost', 'queries', 'classifier_accuracy', 'env_steps', 'iterations',
                 'wall_seconds']


def runs_table(runs):
    """The final figures of each run (summary.json, else its last metrics row)."""
    columns = [c for c in FINAL_COLUMNS if any(math.isfinite(final(r['path'], c)) for r in runs)]
    rows = []
    for r in runs:
        s = summary(r['path'])
        finished = 'no (no summary.json)' if s is None else ('yes' if s.get('finished') else 'no')
        rows.append([r['name'], r['algorithm'], r['env'], r['seed'], finished] +
                    [fmt(final(r['path'], c)) for c in columns])
    show_table(['run', 'algorithm', 'env', 'seed', 'finished'] + columns, rows)


def results(sweep):
    """results.csv of a sweep folder, one dict a row."""
    if sweep['path'] not in _results:
        with open(os.path.join(sweep['path'], 'results.csv'), newline='') as f:
            _results[sweep['path']] = [{k.strip(): (v or '').strip() for k, v in row.items()}
                                       for row in csv.DictReader(f)]
    return _results[sweep['path']]


def grid_cells(sweep):
    """{grid values: {'ok': [rows], 'not_ok': count}} in the order of each cell's first row."""
    cells = {}
    for row in results(sweep):
        cell = cells.setdefault(tuple(row[k] for k in sweep['grid_keys']), {'ok': [], 'not_ok': 0})
        if row['status'] == 'ok':
            cell['ok'].append(row)
        else:
            cell['not_ok'] += 1  # failed or incomplete
    return cells


def short_key(key):
    return key.rsplit('.', 1)[-1]


def cell_text(keys, values, skip=()):
    """'key=value, ...' with short keys (the full key where two short ones would read the same)."""
    counts = collections.Counter(short_key(k) for k in keys)
    return ', '.join(f'{k if counts[short_key(k)] > 1 else short_key(k)}={v}'
                     for k, v in zip(keys, values) if k not in skip)


SWEEP_COLUMNS = ['episode_return', 'episode_cost', 'violation_rate', 'lambda', 'inferred_cost',
                 'queries', 'classifier_accuracy', 'wall_seconds']
EXTRA_SWEEP_COLUMNS = []  # add other results.csv columns to show here


def sweep_table(sweep):
    """results.csv grouped by grid cell: mean ± std over the cell's ok seeds."""
    wanted = SWEEP_COLUMNS + EXTRA_SWEEP_COLUMNS
    columns = [c for c in wanted if c in sweep['columns']] or sweep['columns']
    rows = []
    for values, cell in grid_cells(sweep).items():
        rows.append(list(values) + [len(cell['ok']), cell['not_ok']] +
                    [fmt_stats([number(r[c]) for r in cell['ok']]) for c in columns])
    show_table(sweep['grid_keys'] + ['seeds ok', 'not ok'] + columns, rows)


def study_points(study):
    """[(series, label, mean_std of x, mean_std of y)], one a grid cell, series by series."""
    label_names = [k['key'] for k in study['label_keys']]
    series_order, points = [], []
    for sweep in study['sweeps']:
        keys = sweep['grid_keys']
        for values, cell in grid_cells(sweep).items():
            grid = dict(zip(keys, values))
            label = ', '.join(k['prefix'] + grid[k['key']] for k in study['label_keys'] if k['key'] in grid)
            series = cell_text(keys, values, skip=label_names)
            if len(study['sweeps']) > 1:
                series = sweep['name'] + (': ' + series if series else '')
            x = mean_std([number(r[study['x']]) for r in cell['ok']])
            y = mean_std([number(r[study['y']]) for r in cell['ok']])
            if x[2] == 0 or y[2] == 0:
                continue  # no ok seed with both figures
            order = len(points)
            first = study['label_keys'][0]['key']
            if study['numeric_order'] and first in grid and math.isfinite(number(grid[first])):
                order = number(grid[first])
            if series not in series_order:
                series_order.append(series)
            points.append((series_order.index(series), order, len(points), series, label, x, y))
    points.sort(key=lambda p: (p[0], p[1] if study['numeric_order'] else p[2]))
    return [p[3:] for p in points]


def plot_study(study):
    """A labelled point per grid cell, error bars one std over seeds each way."""
    fig, ax = plt.subplots(figsize=(10, 5.8))
    points = study_points(study)
    series = list(dict.fromkeys(p[0] for p in points))
    for index, name in enumerate(series):
        mine = [p for p in points if p[0] == name]
        bar = lambda s: s[1] if math.isfinite(s[1]) else 0.0
        ax.errorbar([p[2][0] for p in mine], [p[3][0] for p in mine],
                    xerr=[bar(p[2]) for p in mine], yerr=[bar(p[3]) for p in mine],
                    fmt='o-' if study['numeric_order'] else 'o', color=f'C{index % 10}',
                    capsize=4, markersize=7, linewidth=1.2, label=name or None)
        for p in mine:
            ax.annotate(p[1], (p[2][0], p[3][0]), textcoords='offset points', xytext=(7, 7),
                        fontsize=9, bbox=dict(boxstyle='square,pad=0.1', fc='white', ec='none',
                                              alpha=0.75))
    ax.set_title(study['title'])
    ax.set_xlabel(study['x_label'])
    ax.set_ylabel(study['y_label'])
    ax.grid(alpha=0.3)
    if any(series):
        ax.legend(loc='upper left', bbox_to_anchor=(1.01, 1.0), fontsize='small')
    fig.tight_layout()
    plt.show()
)py";

// A JSON value as a Python literal (strings in JSON's escapes are valid Python strings).
std::string PythonLiteral(const json& value, int indent = 0) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  const std::string inner(static_cast<std::size_t>(indent + 4), ' ');
  if (value.is_boolean()) return value.get<bool>() ? "True" : "False";
  if (value.is_null()) return "None";
  if (value.is_array()) {
    if (value.empty()) return "[]";
    const bool flat = std::all_of(value.begin(), value.end(),
                                  [](const json& v) { return !v.is_object() && !v.is_array(); });
    std::string text = "[";
    for (std::size_t i = 0; i < value.size(); ++i) {
      if (i > 0) text += flat ? ", " : ",";
      if (!flat) text += "\n" + inner;
      text += PythonLiteral(value[i], indent + 4);
    }
    return text + (flat ? "]" : "\n" + pad + "]");
  }
  if (value.is_object()) {
    std::string text = "{";
    bool first = true;
    for (const auto& [key, item] : value.items()) {
      if (!first) text += ", ";
      first = false;
      text += json(key).dump(-1, ' ', false, json::error_handler_t::replace) + ": " +
              PythonLiteral(item, indent);
    }
    return text + "}";
  }
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

// nbformat stores a cell's source as lines, each but the last ending in "\n".
json SourceLines(const std::string& text) {
  json lines = json::array();
  std::size_t start = 0;
  while (start < text.size()) {
    const std::size_t newline = text.find('\n', start);
    const std::size_t end = newline == std::string::npos ? text.size() : newline + 1;
    lines.push_back(text.substr(start, end - start));
    start = end;
  }
  if (!lines.empty()) {
    std::string& last = lines.back().get_ref<std::string&>();
    if (!last.empty() && last.back() == '\n') last.pop_back();
    if (last.empty()) lines.erase(lines.size() - 1);
  }
  return lines;
}

class Cells {
 public:
  void Markdown(const std::string& text) { Add("markdown", text); }
  void Code(const std::string& text) { Add("code", text); }
  json Take() { return std::move(cells_); }

 private:
  void Add(const char* type, const std::string& text) {
    json cell = {{"cell_type", type},
                 {"id", "rlsf-" + std::to_string(cells_.size())},
                 {"metadata", json::object()},
                 {"source", SourceLines(text)}};
    if (std::string(type) == "code") {
      cell["execution_count"] = nullptr;
      cell["outputs"] = json::array();
    }
    cells_.push_back(std::move(cell));
  }
  json cells_ = json::array();
};

std::string Quoted(const std::string& text) {
  return json(text).dump(-1, ' ', false, json::error_handler_t::replace);
}

json SweepJson(const SweepData& sweep, const std::string& folder) {
  return {{"name", sweep.name},
          {"path", RelativePath(sweep.path, folder)},
          {"grid_keys", sweep.grid_keys},
          {"columns", sweep.value_columns}};
}

std::string InputsCode(const Plan& plan, const std::string& folder) {
  json runs = json::array();
  for (const RunData& run : plan.runs) {
    runs.push_back({{"name", run.name},
                    {"path", RelativePath(run.path, folder)},
                    {"algorithm", run.config.algorithm},
                    {"env", run.config.env_name},
                    {"seed", run.config.seed}});
  }
  json groups = json::array();
  for (const RunGroup& group : plan.groups) {
    json paths = json::array();
    for (const RunData* run : group.runs) paths.push_back(RelativePath(run->path, folder));
    groups.push_back({{"label", group.label}, {"runs", paths}});
  }
  json sweeps = json::array();
  for (const SweepData& sweep : plan.sweeps) sweeps.push_back(SweepJson(sweep, folder));
  json studies = json::array();
  for (const Study& study : plan.studies) {
    json label_keys = json::array();
    for (const LabelKey& k : study.label_keys) {
      label_keys.push_back({{"key", k.key}, {"prefix", k.prefix}});
    }
    json study_sweeps = json::array();
    for (const SweepData* sweep : study.sweeps) study_sweeps.push_back(SweepJson(*sweep, folder));
    studies.push_back({{"name", study.file_stem},
                       {"title", study.title},
                       {"x", study.x_column},
                       {"y", study.y_column},
                       {"x_label", study.x_label},
                       {"y_label", study.y_label},
                       {"label_keys", label_keys},
                       {"numeric_order", study.numeric_order},
                       {"sweeps", study_sweeps}});
  }
  std::ostringstream code;
  code
      << "# The inputs, relative to this notebook's folder (the working directory of its kernel).\n"
      << "# RUNS: the run folders given; GROUPS: the lines of the learning curves (runs that\n"
      << "# differ only in their seed, or the seeds of a sweep's grid cell, share one);\n"
      << "# SWEEPS: the sweep folders; STUDIES: the sweep plots that apply.\n"
      << "RUNS = " << PythonLiteral(runs) << "\n"
      << "GROUPS = " << PythonLiteral(groups) << "\n"
      << "SWEEPS = " << PythonLiteral(sweeps) << "\n"
      << "STUDIES = " << PythonLiteral(studies) << "\n"
      << "for path in [r['path'] for r in RUNS] + [s['path'] for s in SWEEPS]:\n"
      << "    assert os.path.isdir(path), f'{path} is not a folder (from {os.getcwd()})'\n";
  return code.str();
}

std::string StudyMarkdown(const Study& study) {
  if (study.file_stem == "threshold_bonus") {
    return "## Threshold bonus\n\nOne point a threshold bonus δ (`constraint.threshold_bonus`): "
           "the final episode return against the final violation rate, mean ± std over the "
           "seeds of the grid cell (error bars; none for a single seed), the points of a series "
           "joined in the order of δ. The bonus offsets the over-estimation of the inferred "
           "cost: look for the δ with the highest return at an acceptable violation rate.";
  }
  return "## Solver study\n\nOne point a solver cell (`classifier.solver`, `update.solver`): the "
         "run's wall time against its final episode return, mean ± std over the seeds of the "
         "grid cell.";
}

}  // namespace

std::string RelativePath(const std::string& target, const std::string& folder) {
  std::error_code error;
  const fs::path absolute_target = fs::weakly_canonical(fs::absolute(target), error);
  const fs::path absolute_folder = fs::weakly_canonical(fs::absolute(folder), error);
  if (error) return fs::absolute(target).lexically_normal().string();
  fs::path relative = absolute_target.lexically_relative(absolute_folder);
  if (relative.empty()) return absolute_target.string();
  std::string text = relative.string();
  while (text.size() > 1 && text.back() == '/') text.pop_back();
  return text;
}

std::string NotebookJson(const Plan& plan, const std::string& notebook_folder) {
  Cells cells;
  std::string inputs;
  for (const RunData& run : plan.runs) {
    inputs += "* run `" + RelativePath(run.path, notebook_folder) + "`\n";
  }
  for (const SweepData& sweep : plan.sweeps) {
    inputs += "* sweep `" + RelativePath(sweep.path, notebook_folder) + "` (" +
              std::to_string(sweep.rows.size()) + " runs, grid: " +
              (sweep.grid_keys.empty() ? std::string("none") : JoinNames(sweep.grid_keys)) + ")\n";
  }
  cells.Markdown(
      "# RLSF runs\n\nWritten by `rlsf export` from:\n\n" + inputs +
      "\nThe paths are relative to this notebook's folder: move the notebook together with the "
      "runs. The cells read the runs' files (`metrics.csv`, `summary.json`, a sweep's "
      "`results.csv`) with the `csv` and `json` modules and plot with matplotlib. Run every cell "
      "(Kernel > Restart & Run All), or headless:\n\n"
      "    jupyter nbconvert --to notebook --execute --output executed.ipynb NOTEBOOK.ipynb");
  cells.Code(kSetupCode);
  cells.Code(InputsCode(plan, notebook_folder));
  if (!plan.panels.empty()) {
    cells.Markdown(
        "## Learning curves\n\nOne line a run against environment steps. Runs that differ only "
        "in their seed (or the seeds of a sweep's grid cell) are one line, their mean, with a "
        "band from their minimum to their maximum; points without a value (nan) are skipped.");
    for (const Panel& panel : plan.panels) {
      cells.Code("plot_curves(" + Quoted(panel.column) + ", " + Quoted(panel.title) + ", " +
                 Quoted(panel.y_label) + (panel.show_cost_limit ? ", show_cost_limit=True" : "") +
                 ")");
    }
  }
  if (!plan.runs.empty()) {
    cells.Markdown(
        "## Final figures\n\nEach run's `summary.json` (the last iteration's episodes); an "
        "unfinished run shows its last `metrics.csv` row.");
    cells.Code("runs_table(RUNS)");
  }
  for (std::size_t s = 0; s < plan.sweeps.size(); ++s) {
    const SweepData& sweep = plan.sweeps[s];
    cells.Markdown(
        "## Sweep `" + sweep.name +
        "`\n\n`results.csv` grouped by grid cell: mean ± std "
        "over the cell's seeds that finished (`seeds ok`); `not ok` counts the failed and "
        "incomplete ones.");
    cells.Code("sweep_table(SWEEPS[" + std::to_string(s) + "])");
  }
  for (std::size_t s = 0; s < plan.studies.size(); ++s) {
    cells.Markdown(StudyMarkdown(plan.studies[s]));
    cells.Code("plot_study(STUDIES[" + std::to_string(s) + "])");
  }
  const json notebook = {
      {"nbformat", 4},
      {"nbformat_minor", 5},
      {"metadata",
       {{"kernelspec", {{"name", "python3"}, {"display_name", "Python 3"}, {"language", "python"}}},
        {"language_info", {{"name", "python"}}}}},
      {"cells", cells.Take()}};
  return notebook.dump(1, ' ', false, json::error_handler_t::replace) + "\n";
}

}  // namespace rlsf::notebooks_export
