#pragma once
// What an export draws, decided once from the inputs so that the PNG files and the notebook show
// the same things: the lines of the learning curves (one a group of runs that differ only in their
// seed), the panels that some run has data for, and the sweep studies that apply.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "notebooks_export/run_data.h"

namespace rlsf::notebooks_export {

// Runs drawn as one line: a run alone, runs whose configs differ only in the seed, or the seeds of
// one grid cell of a sweep. With several runs the line is their mean and a band spans min to max.
struct RunGroup {
  std::string label;
  std::vector<const RunData*> runs;
};

// A learning-curve panel: `column` of metrics.csv against env_steps, drawn into `file_stem`.png.
struct Panel {
  std::string column;
  std::string file_stem;
  std::string title;
  std::string y_label;
  bool show_cost_limit = false;  // a dashed line at the runs' cost limit
};
// return, true_cost, inferred_cost, lambda, queries, classifier_accuracy, bias_estimate,
// false_positive_rate, false_negative_rate, unsafe_segment_share, overestimation_estimate,
// novel_accuracy, non_novel_accuracy, surrogate_gradient_norm, mle_gradient_norm and their unsafe
// parts (each only when some run has the column).
const std::vector<Panel>& LearningCurvePanels();

// One line of a panel: row i holds the mean, min and max over the group's runs that have a finite
// value at iteration i (NaN where none has), against the mean env_steps of the runs that have row
// i.
struct Curve {
  std::vector<double> env_steps, mean, min, max;
};
Curve GroupCurve(const RunGroup& group, const std::string& column);

// A grid key that names a study point, and how its value is written ("δ=" + value).
struct LabelKey {
  std::string key;
  std::string prefix;
};

// One point a grid cell: the mean and std over the cell's ok seeds of two summary columns.
struct StudyPoint {
  std::string series;  // the other grid keys' values (and the sweep's name when several apply)
  std::string label;
  double sort_value = 0.0;  // the order of the points along a series
  Stats x, y;
};

// A plot of one sweep figure against another: the threshold-bonus trade-off (return against
// violation rate, a point per delta) or the solver study (wall time against return).
struct Study {
  std::string file_stem;  // threshold_bonus, solver_study
  std::string title;
  std::string x_column, y_column;  // results.csv columns
  std::string x_label, y_label;
  std::vector<LabelKey> label_keys;
  bool numeric_order = false;                // points sorted (and joined) by the first label key
  std::vector<const SweepData*> sweeps;      // those whose grid has a label key and both columns
  std::vector<StudyPoint> points;            // in series order, then sort_value
  std::vector<std::string> skipped_reasons;  // sweeps with a label key but not both columns
};

struct Plan {
  std::vector<RunData> runs;       // the plain runs, in the order given
  std::vector<SweepData> sweeps;   // the sweeps, in the order given
  std::vector<RunGroup> groups;    // plain-run groups first, then each sweep's cells
  std::vector<Panel> panels;       // the panels some group has a finite value for
  std::vector<Study> studies;      // the studies that have points
  std::vector<std::string> notes;  // what was skipped and why (a torn metrics row, a study)

  Plan() = default;
  Plan(const Plan&) = delete;  // groups point into runs and sweeps
  Plan& operator=(const Plan&) = delete;
  Plan(Plan&&) = default;
  Plan& operator=(Plan&&) = default;
};

// Groups, panels and studies of the given runs and sweeps (taken over).
Plan MakePlan(std::vector<RunData> runs, std::vector<SweepData> sweeps);

// "constraint.threshold_bonus" -> "threshold_bonus"
std::string ShortKey(const std::string& key);

}  // namespace rlsf::notebooks_export
