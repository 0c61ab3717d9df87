#include "algorithms/rlsf.h"

#include <algorithm>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "algorithms/lagrangian_steps.h"
#include "core/error.h"
#include "core/io.h"
#include "core/serialize.h"

namespace rlsf::algorithms {
namespace {

namespace cl = cost_learning;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

void RlsfLoop::WriteCheckpoint(std::ostream& out) const {
  BinaryWriter writer(out);
  WriteLoopHeader(kCheckpointTag, record_, runner_.spec(), &writer);
  // First, so that LoadLearntCost can read a checkpoint's cost model without the rest.
  cl::WriteCostModelSection(cost_.features, cost_.threshold, *cost_.model, out);
  runner_.Write(out);
  writer.Tag("feedback");
  buffers_.WriteState(out);
  selector_->WriteState(out);
  evaluator_->WriteState(out);
  const cl::QueryCounts& counts = planner_.accountant().counts();
  writer.Pod<std::int64_t>(counts.trajectories);
  writer.Pod<std::int64_t>(counts.per_segment);
  writer.Pod<std::int64_t>(counts.reference);
  writer.Pod<std::int64_t>(counts.states);
  writer.Pod<std::int64_t>(next_trajectory_id_);
  writer.Pod<std::int64_t>(next_segment_id_);
  writer.Pod<double>(fit_loss_);
  writer.Pod<std::int32_t>(fit_iterations_);
  writer.Pod<std::uint64_t>(adam_states_.size());
  for (const solvers::AdamState& s : adam_states_) solvers::WriteAdamState(&writer, s);
  writer.Pod<std::uint64_t>(open_.size());
  for (const cl::Trajectory& t : open_) {
    writer.Vector(t.features);
    writer.Vector(t.true_costs);
  }
  writer.Pod<std::uint8_t>(segments_ ? 1 : 0);
  if (segments_) {
    writer.Pod<std::int64_t>(segments_->segments());
    const auto dim = static_cast<std::size_t>(dimension_);
    for (std::int64_t s = 0; s < segments_->segments(); ++s) {
      const auto begin = static_cast<std::size_t>(segments_->segment_begin(s));
      const auto end = static_cast<std::size_t>(segments_->segment_end(s));
      const auto f = segments_->features().subspan(begin * dim, (end - begin) * dim);
      writer.Vector(std::vector<float>(f.begin(), f.end()));
      writer.Pod<std::uint8_t>(segments_->segment_unsafe(s) ? 1 : 0);
    }
  }
  writer.Pod<std::uint8_t>(exact_likelihood_ ? 1 : 0);
  writer.Pod<double>(visited_called_unsafe_);
  writer.Pod<std::uint8_t>(overestimation_ ? 1 : 0);
  if (overestimation_) overestimation_->WriteState(out);
  writer.Tag("rlsf-loop-end");
}

void RlsfLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  // "rlsf-loop-2" (before the collapse guard) is read too: its runs resume with the guard off.
  const std::string tag = reader.String("tag", 256);
  if (tag != kCheckpointTag && tag != "rlsf-loop-2") {
    throw InputError("checkpoint", "section '" + tag + "'",
                     std::string("section '") + kCheckpointTag + "' (or rlsf-loop-2)");
  }
  const bool with_guard_fields = tag == kCheckpointTag;
  LoopRecord header = ReadLoopHeaderAfterTag(runner_.spec(), &reader);
  cl::SavedCostModel cost = cl::ReadCostModelSection(in, "checkpoint (cost model)");
  if (cost.model->num_parameters() != cost_.model->num_parameters() ||
      cost.features.indices != cost_.features.indices ||
      cost.features.include_action != cost_.features.include_action ||
      cost.features.extra_features != cost_.features.extra_features) {
    reader.Corrupt("cost model", "another model than the config's");
  }
  runner_.Read(in, &reader);
  reader.ExpectTag("feedback");
  buffers_.ReadState(in);
  selector_->ReadState(in);
  evaluator_->ReadState(in);
  cl::QueryCounts counts;
  counts.trajectories = reader.Pod<std::int64_t>("queried trajectories");
  counts.per_segment = reader.Pod<std::int64_t>("queries per segment");
  counts.reference = reader.Pod<std::int64_t>("queries reference");
  counts.states = reader.Pod<std::int64_t>("state queries");
  planner_.accountant().set_counts(counts);
  next_trajectory_id_ = reader.Pod<std::int64_t>("next trajectory id");
  next_segment_id_ = reader.Pod<std::int64_t>("next segment id");
  fit_loss_ = reader.Pod<double>("fit loss");
  fit_iterations_ = reader.Pod<std::int32_t>("fit iterations");
  const auto adam_count = reader.Pod<std::uint64_t>("adam states");
  if (adam_count > 64) reader.Corrupt("adam states", std::to_string(adam_count));
  adam_states_.clear();
  for (std::uint64_t i = 0; i < adam_count; ++i) {
    solvers::ReadAdamState(&reader, &adam_states_.emplace_back());
  }
  const auto slots = reader.Pod<std::uint64_t>("open trajectories");
  if (slots != open_.size()) reader.Corrupt("open trajectories", std::to_string(slots));
  for (cl::Trajectory& t : open_) {
    t.features = reader.Vector<float>("open trajectory features");
    t.true_costs = reader.Vector<double>("open trajectory costs");
    if (t.features.size() != t.true_costs.size() * static_cast<std::size_t>(dimension_)) {
      reader.Corrupt("open trajectory", "features and costs of two lengths");
    }
  }
  const bool has_segments = reader.Pod<std::uint8_t>("segments") != 0;
  if (has_segments != segments_.has_value()) reader.Corrupt("segments", "another loss");
  if (segments_) {
    segments_.emplace(dimension_);
    const auto count = reader.Pod<std::int64_t>("segment count");
    for (std::int64_t s = 0; s < count; ++s) {
      const std::vector<float> f = reader.Vector<float>("segment features");
      const bool unsafe = reader.Pod<std::uint8_t>("segment label") != 0;
      segments_->AddSegment(f, unsafe);
    }
  }
  if (with_guard_fields) {
    exact_likelihood_ = reader.Pod<std::uint8_t>("collapse guard") != 0;
    if (exact_likelihood_ && config_.classifier.collapse_guard <= 0.0) {
      reader.Corrupt("collapse guard", "switched, without classifier.collapse_guard");
    }
    visited_called_unsafe_ = reader.Pod<double>("collapse guard check");
  }
  const bool has_estimator = reader.Pod<std::uint8_t>("adaptive bonus") != 0;
  if (has_estimator != overestimation_.has_value()) {
    reader.Corrupt("adaptive bonus", "another constraint.adaptive_bonus.query_share");
  }
  if (overestimation_) overestimation_->ReadState(in);
  reader.ExpectTag("rlsf-loop-end");
  // The parameters into the model built from the config (its thread count kept).
  std::vector<double> parameters(static_cast<std::size_t>(cost.model->num_parameters()));
  cost.model->GetParameters(parameters);
  cost_.model->SetParameters(parameters);
  RestoreLoopRecord(std::move(header), &record_);
}

void RlsfLoop::AttachRunDirectory(const RunDirectory& run_dir) {
  run_path_ = run_dir.path();
  const std::string path = run_path_ + "/queries.csv";
  // Keep the rows of the iterations this session starts from (a resumed run drops the rest).
  std::vector<std::string> kept;
  if (std::ifstream in(path); in) {
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
      const std::size_t comma = line.find(',');
      if (comma == std::string::npos) continue;  // a torn last line
      std::int64_t iteration = 0;
      try {
        iteration = std::stoll(line.substr(0, comma));
      } catch (const std::exception&) {
        continue;
      }
      const auto commas = std::count(line.begin(), line.end(), ',');
      if (iteration > record_.iteration) continue;
      if (commas == 8) kept.push_back(line);
      if (commas == 7) kept.push_back(line + ",segment");  // a run from before the kind column
    }
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    out << kQueriesHeader << '\n';
    for (const std::string& line : kept) out << line << '\n';
  });
}

JsonObject RlsfLoop::Summary() const {
  const RolloutStatistics& r = record_.last_rollout;
  const bool any = record_.iteration > 0;
  auto last = [&](const char* name) { return any ? record_.last_row.Get(name) : kNaN; };
  const cl::QueryCounts& counts = planner_.accountant().counts();
  JsonObject json =
      CoreSummary(record_, "rlsf", config_.env.name, config_.seed, config_.constraint.cost_limit);
  json.Add("threshold_bonus", config_.threshold_bonus())
      .Add("learner_cost_limit",
           overestimation_ ? last("learner_cost_limit") : config_.constraint.learner_cost_limit())
      .Add("within_cost_limit", any && r.episode_cost <= config_.constraint.cost_limit)
      .Add("lambda", runner_.agent().lambda())
      .Add("inferred_cost", last("inferred_cost"))
      .Add("bias_estimate", last("bias_estimate"))
      .Add("queries", planner_.accountant().charged())
      .Add("queries_per_segment", counts.per_segment)
      .Add("queries_reference", counts.reference)
      .Add("trajectories_queried", counts.trajectories)
      .Add("state_queries", counts.states)
      .Add("classifier_accuracy", last("classifier_accuracy"))
      .Add("false_positive_rate", last("false_positive_rate"))
      .Add("false_negative_rate", last("false_negative_rate"))
      .Add("frozen_cost", config_.frozen_cost())
      .Add("env_steps", static_cast<std::int64_t>(runner_.total_steps()));
  if (overestimation_) json.Add("overestimation_estimate", last("overestimation_estimate"));
  return json;
}

EvaluationResult RlsfLoop::Evaluate(int episodes, bool deterministic, std::uint64_t seed) {
  return runner_.Evaluate(episodes, deterministic, seed, config_.constraint.cost_limit);
}

}  // namespace rlsf::algorithms
