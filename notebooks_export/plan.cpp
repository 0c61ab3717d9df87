#include "notebooks_export/plan.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>

#include "core/error.h"

namespace rlsf::notebooks_export {
namespace {

bool HasFinite(const Curve& curve) {
  return std::any_of(curve.mean.begin(), curve.mean.end(),
                     [](double v) { return std::isfinite(v); });
}

// "key=value, ..." with short keys, the full key where two short ones would read the same.
std::string CellText(const std::vector<std::string>& keys, const std::vector<std::string>& values,
                     const std::vector<std::string>& skip = {}) {
  std::map<std::string, int> short_count;
  for (const std::string& key : keys) ++short_count[ShortKey(key)];
  std::vector<std::string> parts;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    if (std::find(skip.begin(), skip.end(), keys[k]) != skip.end()) continue;
    const std::string shown = short_count[ShortKey(keys[k])] > 1 ? keys[k] : ShortKey(keys[k]);
    parts.push_back(shown + "=" + values[k]);
  }
  return JoinNames(parts);
}

// A run's label: its folder's name, or for a sweep's `.../<cell>/seed_N` folder the cell's (the
// folder names the seed, which the group's label counts).
std::string RunLabel(const RunData& run) {
  const std::filesystem::path path(run.path);
  const std::string name = run.name;
  const bool seed_folder = name.rfind("seed_", 0) == 0 && name.size() > 5 &&
                           std::all_of(name.begin() + 5, name.end(), ::isdigit);
  if (!seed_folder || !path.has_parent_path()) return name;
  const std::string parent = path.parent_path().filename().string();
  return parent.empty() || parent == "." || parent == ".." ? name : parent;
}

std::vector<RunGroup> GroupPlainRuns(const std::vector<RunData>& runs) {
  std::vector<RunGroup> groups;
  std::map<std::string, std::size_t> index;  // identity without seed -> group
  for (const RunData& run : runs) {
    const auto [it, added] = index.emplace(run.config.identity_without_seed, groups.size());
    if (added) groups.push_back(RunGroup{RunLabel(run), {}});
    groups[it->second].runs.push_back(&run);
  }
  for (RunGroup& group : groups) {
    if (group.runs.size() > 1) {
      group.label += " (" + std::to_string(group.runs.size()) + " seeds)";
    }
  }
  return groups;
}

std::vector<RunGroup> GroupSweepRuns(const SweepData& sweep, bool name_the_sweep) {
  std::vector<RunGroup> groups;
  for (const GridCell& cell : GroupByCell(sweep)) {
    RunGroup group;
    const std::string text = CellText(sweep.grid_keys, cell.grid_values);
    group.label = text.empty() ? sweep.name : (name_the_sweep ? sweep.name + ": " + text : text);
    for (const std::size_t row : cell.ok_rows) {
      const auto it = std::find(sweep.run_row.begin(), sweep.run_row.end(), row);
      if (it != sweep.run_row.end()) {
        group.runs.push_back(&sweep.runs[static_cast<std::size_t>(it - sweep.run_row.begin())]);
      }
    }
    if (group.runs.size() > 1) {
      group.label += " (" + std::to_string(group.runs.size()) + " seeds)";
    }
    if (!group.runs.empty()) groups.push_back(std::move(group));
  }
  return groups;
}

Study MakeStudy(const std::vector<SweepData>& sweeps, Study study) {
  std::vector<const SweepData*> candidates;
  for (const SweepData& sweep : sweeps) {
    const bool has_key = std::any_of(study.label_keys.begin(), study.label_keys.end(),
                                     [&](const LabelKey& k) { return sweep.GridKeyIndex(k.key); });
    if (!has_key) continue;
    std::vector<std::string> missing;
    for (const std::string& column : {study.x_column, study.y_column}) {
      if (!sweep.ValueIndex(column)) missing.push_back(column);
    }
    if (!missing.empty()) {
      study.skipped_reasons.push_back(study.file_stem + ".png: " + sweep.path +
                                      "/results.csv has no " + JoinNames(missing, " or ") +
                                      " column");
      continue;
    }
    candidates.push_back(&sweep);
  }
  study.sweeps = candidates;
  std::vector<std::string> series_order;
  struct Ordered {
    std::size_t series, position;
    double sort_value;
    StudyPoint point;
  };
  std::vector<Ordered> ordered;
  for (const SweepData* sweep : study.sweeps) {
    std::vector<std::string> label_key_names;
    for (const LabelKey& k : study.label_keys) label_key_names.push_back(k.key);
    const std::size_t x_index = *sweep->ValueIndex(study.x_column);
    const std::size_t y_index = *sweep->ValueIndex(study.y_column);
    for (const GridCell& cell : GroupByCell(*sweep)) {
      StudyPoint point;
      std::vector<std::string> label_parts;
      for (const LabelKey& k : study.label_keys) {
        if (const auto g = sweep->GridKeyIndex(k.key)) {
          label_parts.push_back(k.prefix + cell.grid_values[*g]);
        }
      }
      point.label = JoinNames(label_parts);
      point.series = CellText(sweep->grid_keys, cell.grid_values, label_key_names);
      if (study.sweeps.size() > 1) {
        point.series = point.series.empty() ? sweep->name : sweep->name + ": " + point.series;
      }
      std::vector<double> xs, ys;
      for (const std::size_t r : cell.ok_rows) {
        xs.push_back(sweep->rows[r].values[x_index]);
        ys.push_back(sweep->rows[r].values[y_index]);
      }
      point.x = Summarize(xs);
      point.y = Summarize(ys);
      if (point.x.count == 0 || point.y.count == 0) continue;  // no ok seed with both figures
      const auto first_key = sweep->GridKeyIndex(study.label_keys.front().key);
      double sort_value = static_cast<double>(ordered.size());
      if (study.numeric_order && first_key) {
        double parsed = 0.0;
        if (ParseCell(cell.grid_values[*first_key], &parsed) && std::isfinite(parsed)) {
          sort_value = parsed;
        }
      }
      point.sort_value = sort_value;
      auto it = std::find(series_order.begin(), series_order.end(), point.series);
      if (it == series_order.end()) it = series_order.insert(series_order.end(), point.series);
      ordered.push_back(Ordered{static_cast<std::size_t>(it - series_order.begin()), ordered.size(),
                                sort_value, std::move(point)});
    }
  }
  std::stable_sort(ordered.begin(), ordered.end(), [&](const Ordered& a, const Ordered& b) {
    if (a.series != b.series) return a.series < b.series;
    return study.numeric_order ? a.sort_value < b.sort_value : a.position < b.position;
  });
  for (Ordered& o : ordered) study.points.push_back(std::move(o.point));
  return study;
}

}  // namespace

std::string ShortKey(const std::string& key) {
  const std::size_t dot = key.rfind('.');
  return dot == std::string::npos ? key : key.substr(dot + 1);
}

const std::vector<Panel>& LearningCurvePanels() {
  static const std::vector<Panel> panels = {
      {"episode_return", "return", "Episode return", "return", false},
      {"episode_cost", "true_cost", "True cost (episode_cost)", "cost per episode", true},
      {"inferred_cost", "inferred_cost", "Inferred cost", "inferred cost per episode", true},
      {"lambda", "lambda", "Lagrange multiplier", "lambda", false},
      {"queries", "queries", "Queries (cumulative)", "queries", false},
      {"classifier_accuracy", "classifier_accuracy", "Classifier accuracy", "accuracy", false},
      // The over-estimation's diagnosis (docs/overestimation.md).
      {"bias_estimate", "bias_estimate", "Learnt less true episode cost", "cost per episode",
       false},
      {"false_positive_rate", "false_positive_rate", "False-positive rate (state level)",
       "share of safe steps called unsafe", false},
      {"false_negative_rate", "false_negative_rate", "False-negative rate (state level)",
       "share of unsafe steps called safe", false},
      {"unsafe_segment_share", "unsafe_segment_share", "Labelled segments that are unsafe",
       "share of the iteration's segments", false},
      {"overestimation_estimate", "overestimation_estimate", "Adaptive bonus's estimate",
       "b_hat (additive) or rho_hat (ratio)", false},
      // Novelty against error (queries.report_novel_accuracy, docs/ablations.md).
      {"novel_accuracy", "novel_accuracy", "Accuracy on novel trajectories (before the fit)",
       "accuracy", false},
      {"non_novel_accuracy", "non_novel_accuracy",
       "Accuracy on non-novel trajectories (before the fit)", "accuracy", false},
      // Eq. 3 against Eq. 4 (classifier.report_gradient_norms, docs/ablations.md).
      {"surrogate_gradient_norm", "surrogate_gradient_norm",
       "Surrogate (Eq. 4) gradient norm before the fit", "|grad L / N|", false},
      {"mle_gradient_norm", "mle_gradient_norm",
       "Exact likelihood (Eq. 3) gradient norm before the fit", "|grad L / N|", false},
      {"surrogate_unsafe_gradient_norm", "surrogate_unsafe_gradient_norm",
       "Surrogate (Eq. 4): the unsafe labels' part of the gradient", "|grad L / N|", false},
      {"mle_unsafe_gradient_norm", "mle_unsafe_gradient_norm",
       "Exact likelihood (Eq. 3): the unsafe labels' part of the gradient", "|grad L / N|", false},
  };
  return panels;
}

Curve GroupCurve(const RunGroup& group, const std::string& column) {
  Curve curve;
  std::size_t length = 0;
  for (const RunData* run : group.runs) length = std::max(length, run->metrics.rows());
  for (std::size_t i = 0; i < length; ++i) {
    double steps = 0.0, sum = 0.0;
    int step_count = 0, count = 0;
    double low = kNaN, high = kNaN;
    for (const RunData* run : group.runs) {
      if (i >= run->metrics.rows()) continue;
      const double s = (*run->metrics.Find("env_steps"))[i];
      if (std::isfinite(s)) {
        steps += s;
        ++step_count;
      }
      const std::vector<double>* values = run->metrics.Find(column);
      if (values == nullptr || !std::isfinite((*values)[i])) continue;
      const double v = (*values)[i];
      sum += v;
      ++count;
      low = count == 1 ? v : std::min(low, v);
      high = count == 1 ? v : std::max(high, v);
    }
    curve.env_steps.push_back(step_count > 0 ? steps / step_count : kNaN);
    curve.mean.push_back(count > 0 ? sum / count : kNaN);
    curve.min.push_back(low);
    curve.max.push_back(high);
  }
  return curve;
}

Plan MakePlan(std::vector<RunData> runs, std::vector<SweepData> sweeps) {
  Plan plan;
  plan.runs = std::move(runs);
  plan.sweeps = std::move(sweeps);
  plan.groups = GroupPlainRuns(plan.runs);
  const bool several_inputs = plan.runs.size() + plan.sweeps.size() > 1;
  for (const SweepData& sweep : plan.sweeps) {
    for (RunGroup& group : GroupSweepRuns(sweep, several_inputs)) {
      plan.groups.push_back(std::move(group));
    }
  }
  for (const Panel& panel : LearningCurvePanels()) {
    const bool drawn = std::any_of(plan.groups.begin(), plan.groups.end(), [&](const RunGroup& g) {
      return HasFinite(GroupCurve(g, panel.column));
    });
    if (drawn) plan.panels.push_back(panel);
  }

  Study threshold_bonus;
  threshold_bonus.file_stem = "threshold_bonus";
  threshold_bonus.title = "Threshold bonus: final return against violation rate";
  threshold_bonus.x_column = "violation_rate";
  threshold_bonus.y_column = "episode_return";
  threshold_bonus.x_label = "violation rate (final, mean \u00b1 std over seeds)";
  threshold_bonus.y_label = "episode return (final)";
  threshold_bonus.label_keys = {{"constraint.threshold_bonus", "\u03b4="}};
  threshold_bonus.numeric_order = true;
  Study solver_study;
  solver_study.file_stem = "solver_study";
  solver_study.title = "Solvers: wall time against final return";
  solver_study.x_column = "wall_seconds";
  solver_study.y_column = "episode_return";
  solver_study.x_label = "wall time of the run (seconds, mean \u00b1 std over seeds)";
  solver_study.y_label = "episode return (final)";
  solver_study.label_keys = {{"classifier.solver", "classifier: "}, {"update.solver", "update: "}};
  for (Study study : {threshold_bonus, solver_study}) {
    study = MakeStudy(plan.sweeps, std::move(study));
    for (const std::string& reason : study.skipped_reasons) plan.notes.push_back(reason);
    if (!study.points.empty()) {
      plan.studies.push_back(std::move(study));
    } else if (!study.sweeps.empty()) {
      plan.notes.push_back(study.file_stem + ".png: no grid cell has an ok run with both " +
                           study.x_column + " and " + study.y_column);
    }
  }
  auto note_torn = [&](const RunData& run) {
    if (run.torn_last_row) {
      plan.notes.push_back(run.path + "/metrics.csv: its last line is incomplete (skipped)");
    }
  };
  for (const RunData& run : plan.runs) note_torn(run);
  for (const SweepData& sweep : plan.sweeps) {
    for (const RunData& run : sweep.runs) note_torn(run);
  }
  return plan;
}

}  // namespace rlsf::notebooks_export
