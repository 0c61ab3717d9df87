#include "algorithms/rlsf.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "algorithms/lagrangian_steps.h"
#include "core/check.h"
#include "core/error.h"
#include "core/io.h"
#include "core/random.h"
#include "core/run_dir.h"
#include "core/timer.h"
#include "cost_learning/fitter.h"
#include "cost_learning/losses.h"
#include "cost_learning/replay_file.h"

namespace rlsf::algorithms {

namespace cl = cost_learning;

// The paper's Algorithm 1, one iteration (RLSF_SPEC section 7; the header lists the steps).
IterationReport RlsfLoop::RunIteration() {
  timing_ = RlsfTiming{};
  Stopwatch clock;
  CollectRollout();  // 1: the policy's rollout, every step recorded for the evaluator
  timing_.collect = clock.ElapsedSeconds();

  new_queries_ = 0;
  novel_trajectories_ = 0;
  gradient_norms_ = {};
  if (!config_.frozen_cost()) {
    clock.Restart();
    AskForFeedback(next_trajectory_id_);  // 2-4: select, segment, label; D_g, D_b, hash counts
    timing_.feedback = clock.ElapsedSeconds();
    clock.Restart();
    if ((record_.iteration + 1) % config_.classifier.every_iterations == 0) {
      if (config_.classifier.report_gradient_norms) MeasureGradientNorms();
      FitClassifier();  // 5: warm-started, through the solver layer
      if (config_.classifier.collapse_guard > 0.0) GuardAgainstCollapse();
    }
    timing_.fit = clock.ElapsedSeconds();
  }
  clock.Restart();
  PredictFinished();  // the finished episodes under the classifier just fitted
  timing_.relabel = clock.ElapsedSeconds();
  if (overestimation_) {  // never with a frozen cost
    clock.Restart();
    EstimateOverestimation();  // a few state labels: the learnt cost's over-estimation
    timing_.feedback += clock.ElapsedSeconds();
  }
  next_trajectory_id_ += static_cast<std::int64_t>(finished_.size());

  clock.Restart();
  const InferredCost inferred = Relabel();  // 6: the learner's cost is the classifier's
  timing_.relabel += clock.ElapsedSeconds();

  clock.Restart();  // 7: the multiplier and the policy against it, limit c_max + delta
  const double learner_limit = LearnerLimit();
  if (before_update) before_update(runner_.buffer());
  record_.last_update =
      UpdatePolicy(&runner_, record_.last_rollout, inferred.episode_cost, learner_limit);
  timing_.update = clock.ElapsedSeconds();
  ++record_.iteration;

  MetricsRow row = IterationMetrics(inferred, learner_limit);
  record_.last_row = row;
  if (!run_path_.empty()) {
    cl::WriteCostModelFile(cost_.features, cost_.threshold, *cost_.model,
                           run_path_ + "/" + kCostModelFile);
  }
  return MakeReport(record_, runner_, std::move(row), true);
}

void RlsfLoop::CollectRollout() {
  finished_.clear();
  finished_replays_.clear();
  runner_.Collect(CostFeed::kNone, [this](int t, std::span<const double> actions,
                                          std::span<const envs::Transition> transitions) {
    RecordStep(t, actions, transitions);
  });
  record_.last_rollout = runner_.Finished();
  RLSF_CHECK(static_cast<int>(finished_.size()) == record_.last_rollout.episodes);
}

void RlsfLoop::RecordStep(int t, std::span<const double> env_actions,
                          std::span<const envs::Transition> transitions) {
  // The audited true-cost reader of RLSF: what it records goes to the evaluator (through each
  // Trajectory) and to the metrics (rollout_true_costs_), never to the learner.
  const auto access = envs::TrueCostAccess::Grant();
  const int n = runner_.num_envs();
  const auto dim = static_cast<std::size_t>(dimension_);
  const auto action_dim = static_cast<std::size_t>(runner_.spec().action_dim);
  for (int e = 0; e < n; ++e) {
    const envs::Transition& tr = transitions[static_cast<std::size_t>(e)];
    const std::size_t row = static_cast<std::size_t>(t) * n + e;
    const std::span<float> features(rollout_features_.data() + row * dim, dim);
    cost_.features.Extract(tr.observation, env_actions.subspan(e * action_dim, action_dim),
                           features, tr.extra_features);
    const double cost = tr.true_cost(access);
    rollout_true_costs_[row] = cost;
    cl::Trajectory& open = open_[static_cast<std::size_t>(e)];
    open.features.insert(open.features.end(), features.begin(), features.end());
    open.true_costs.push_back(cost);
    if (tr.terminated || tr.truncated) {
      if (keep_replays_) finished_replays_.push_back(runner_.last_finished(e));
      finished_.push_back(std::move(open));
      open = cl::Trajectory{dimension_, {}, {}};
    }
  }
}

void RlsfLoop::AskForFeedback(std::int64_t first_trajectory_id) {
  const std::int64_t charged_before = planner_.accountant().charged();
  if (const auto* novelty = dynamic_cast<const cl::NoveltySelector*>(selector_.get())) {
    std::vector<bool> novel;
    for (const cl::Trajectory& t : finished_) novel.push_back(novelty->tracker().IsNovel(t));
    novel_trajectories_ = static_cast<int>(std::count(novel.begin(), novel.end(), true));
    if (config_.queries.report_novel_accuracy) MeasureNovelAccuracy(novel);
  }
  const std::vector<int> picks =
      planner_.Select(*selector_, static_cast<int>(record_.iteration), finished_);
  queries_ = cl::MakeSegmentQueries(finished_, picks, config_.feedback.segment_length,
                                    next_segment_id_, first_trajectory_id);
  labels_.clear();
  if (!queries_.empty()) {
    SetFeedbackFile("queries");
    WriteReplays(queries_);
    labels_ = evaluator_->Evaluate(queries_);
    RLSF_CHECK(labels_.size() == queries_.size());
    buffers_.AddLabelledSegments(queries_, labels_);
    if (segments_) {
      for (std::size_t i = 0; i < queries_.size(); ++i) {
        segments_->AddSegment(queries_[i].features(), labels_[i] != 0);
      }
    }
    WriteQueryRows(queries_, labels_, "segment");
  }
  selector_->OnQueried(finished_, picks);
  planner_.Record(finished_, picks);
  next_segment_id_ += static_cast<std::int64_t>(queries_.size());
  new_queries_ = planner_.accountant().charged() - charged_before;
}

// The classifier as it is before this iteration's fit, on every state of the finished
// trajectories, right when c_hat = 1[true cost > 0], by novelty (metrics only: the true costs the
// evaluator's trajectories carry).
void RlsfLoop::MeasureNovelAccuracy(const std::vector<bool>& novel) {
  const cl::CostPrediction p = cl::Predict(*cost_.model, FinishedFeatures(), cost_.threshold);
  double right[2] = {0.0, 0.0}, states[2] = {0.0, 0.0};
  std::size_t step = 0;
  for (std::size_t i = 0; i < finished_.size(); ++i) {
    for (const double cost : finished_[i].true_costs) {
      right[novel[i]] += (p.c_hat[step++] != 0) == (cost > 0.0);
      states[novel[i]] += 1.0;
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  novel_accuracy_ = states[1] > 0.0 ? right[1] / states[1] : nan;
  non_novel_accuracy_ = states[0] > 0.0 ? right[0] / states[0] : nan;
}

void RlsfLoop::SetFeedbackFile(const std::string& what) {
  auto* file = dynamic_cast<cl::FileEvaluator*>(evaluator_.get());
  if (file == nullptr || file->options().mode != cl::FileEvaluatorMode::kFile) return;
  if (run_path_.empty()) {
    throw InputError("feedback.evaluator", config_.feedback.evaluator,
                     "a run folder (rlsf train --out) to write the queries to");
  }
  std::filesystem::create_directories(run_path_ + "/feedback");
  const std::string name = "iteration_" + std::to_string(record_.iteration + 1) + "_" + what;
  const std::string path = run_path_ + "/feedback/" + name + ".csv";
  if (config_.feedback.evaluator == "web") {
    // The round goes into the run's labelling queue; its labels come back beside the file
    // evaluator's.
    std::filesystem::create_directories(run_path_ + "/" + kWebQueueFolder);
    file->set_paths(run_path_ + "/" + kWebQueueFolder + "/" + name + ".csv",
                    run_path_ + "/feedback/" + name + "_labels.csv");
    return;
  }
  file->set_paths(path, path);
}

// The trajectories of `queries` are this rollout's finished ones (their replays in the same
// order).
void RlsfLoop::WriteReplays(std::span<const cl::SegmentQuery> queries) const {
  const auto* file = dynamic_cast<const cl::FileEvaluator*>(evaluator_.get());
  if (!keep_replays_ || file == nullptr) return;
  cl::ReplayFile replay{runner_.spec().name, runner_.spec().action_dim, {}};
  for (const cl::SegmentQuery& q : queries) {
    if (replay.find(q.trajectory_id) != nullptr) continue;
    const auto index = static_cast<std::size_t>(q.trajectory - finished_.data());
    RLSF_CHECK(q.trajectory >= finished_.data() && index < finished_replays_.size());
    const EnvSlots::EpisodeReplay& episode = finished_replays_[index];
    replay.trajectories.push_back({q.trajectory_id, episode.reset_seed, episode.actions});
  }
  cl::WriteReplayFile(replay, cl::ReplayPathOf(file->options().query_path));
}

// The adaptive bonus's state queries: to the evaluator (a file of their own for the file
// evaluator), charged, and in queries.csv as kind "state".
cl::SegmentLabels RlsfLoop::AskStates(std::span<const cl::SegmentQuery> states) {
  cl::SegmentLabels state_labels;
  if (states.empty()) return state_labels;
  SetFeedbackFile("states");
  WriteReplays(states);
  state_labels = evaluator_->Evaluate(states);
  RLSF_CHECK(state_labels.size() == states.size());
  planner_.accountant().AddStates(static_cast<std::int64_t>(states.size()));
  WriteQueryRows(states, state_labels, "state");
  next_segment_id_ += static_cast<std::int64_t>(states.size());
  new_queries_ += static_cast<std::int64_t>(states.size());
  return state_labels;
}

// The adaptive bonus (cost_learning/overestimation.h): the state queries this iteration's segment
// queries earned, drawn from its unsafe-labelled segments and labelled by the evaluator; then the
// evidence: the learner's cost over the queried segments' steps by the classifier just fitted,
// and the steps of the unsafe-labelled segments.
void RlsfLoop::EstimateOverestimation() {
  std::int64_t due = overestimation_->StatesDue(new_queries_);
  if (planner_.budget().unit == cl::BudgetUnit::kQueries && planner_.remaining() >= 0) {
    due = std::min(due, planner_.remaining());
  }
  if (overestimation_->options().form == cl::BonusForm::kRollout) {
    EstimateRolloutBias(static_cast<int>(due));
    return;
  }
  const std::vector<cl::SegmentQuery> states =
      overestimation_->DrawStates(queries_, labels_, static_cast<int>(due), next_segment_id_);
  const cl::SegmentLabels state_labels = AskStates(states);
  // The learner's cost summed over each queried segment's steps, by the classifier just fitted.
  std::vector<double> learnt(queries_.size(), 0.0);
  if (!queries_.empty()) {
    std::vector<float> features;
    for (const cl::SegmentQuery& q : queries_) {
      features.insert(features.end(), q.features().begin(), q.features().end());
    }
    const cl::CostPrediction p = cl::Predict(*cost_.model, features, cost_.threshold);
    std::size_t step = 0;
    for (std::size_t i = 0; i < queries_.size(); ++i) {
      for (int t = 0; t < queries_[i].length(); ++t, ++step) {
        learnt[i] += StepCost(p, step);
      }
    }
  }
  overestimation_->Record(cl::EpisodeEvidenceOf(queries_, labels_, learnt), state_labels);
}

// Form rollout: states of this rollout's finished episodes that the classifier just fitted calls
// unsafe, labelled one by one; the evidence is the episodes' learnt cost.
void RlsfLoop::EstimateRolloutBias(int due) {
  const cl::CostPrediction& p = finished_prediction_;
  double learnt = 0.0;
  for (std::size_t i = 0; i < p.c_hat.size(); ++i) learnt += StepCost(p, i);
  const std::vector<cl::SegmentQuery> states = overestimation_->DrawRolloutStates(
      finished_, p.c_hat, due, next_segment_id_, next_trajectory_id_);
  const cl::SegmentLabels state_labels = AskStates(states);
  overestimation_->RecordRollout(learnt, static_cast<std::int64_t>(finished_.size()), state_labels);
}

std::vector<float> RlsfLoop::FinishedFeatures() const {
  std::vector<float> features;
  for (const cl::Trajectory& t : finished_) {
    features.insert(features.end(), t.features.begin(), t.features.end());
  }
  return features;
}

void RlsfLoop::PredictFinished() {
  finished_prediction_ = cl::Predict(*cost_.model, FinishedFeatures(), cost_.threshold);
}

double RlsfLoop::StepCost(const cl::CostPrediction& p, std::size_t i) const {
  return config_.cost_model.soft_cost ? 1.0 - p.p_safe[i] : p.c_hat[i];
}

double RlsfLoop::VisitedCalledUnsafe() const {
  if (rollout_features_.empty()) return std::numeric_limits<double>::quiet_NaN();
  const cl::CostPrediction p = cl::Predict(*cost_.model, rollout_features_, cost_.threshold);
  const auto unsafe =
      std::count_if(p.c_hat.begin(), p.c_hat.end(), [](std::uint8_t c) { return c != 0; });
  return static_cast<double>(unsafe) / static_cast<double>(p.c_hat.size());
}

void RlsfLoop::GuardAgainstCollapse() {
  visited_called_unsafe_ = VisitedCalledUnsafe();
  if (exact_likelihood_ || !(visited_called_unsafe_ > config_.classifier.collapse_guard)) return;
  exact_likelihood_ = true;  // for the rest of the run; this iteration's fit again, from here
  adam_states_.clear();      // the surrogate's moments do not fit the likelihood's gradients
  FitClassifier();
  visited_called_unsafe_ = VisitedCalledUnsafe();
}

double RlsfLoop::UnsafeSegmentShare() const {
  if (labels_.empty()) return std::numeric_limits<double>::quiet_NaN();
  const auto unsafe =
      std::count_if(labels_.begin(), labels_.end(), [](std::uint8_t label) { return label != 0; });
  return static_cast<double>(unsafe) / static_cast<double>(labels_.size());
}

double RlsfLoop::LearnerLimit() const {
  const ConstraintOptions& c = config_.constraint;
  if (!overestimation_) return c.learner_cost_limit();
  return overestimation_->LearnerLimit(c.cost_limit, c.learner_limit_offset);
}

cl::FitData RlsfLoop::BufferFitData() const {
  cl::FitData data = cl::FromBlocks(dimension_, buffers_.safe_rows(), buffers_.unsafe_rows());
  if (segments_) data.segments = &*segments_;
  return data;
}

// Both losses' gradients at the parameters this iteration's fit starts from, on the data it fits.
void RlsfLoop::MeasureGradientNorms() {
  if (buffers_.size() == 0) return;
  const cl::FitData data = BufferFitData();  // with the segments: report_gradient_norms keeps them
  using cl::GradientPart;
  using cl::LossKind;
  cl::CostModel* model = cost_.model.get();
  gradient_norms_.surrogate = cl::GradientNorm(model, data, LossKind::kSurrogate);
  gradient_norms_.mle = cl::GradientNorm(model, data, LossKind::kSegmentLikelihood);
  gradient_norms_.surrogate_unsafe =
      cl::GradientNorm(model, data, LossKind::kSurrogate, GradientPart::kUnsafe);
  gradient_norms_.mle_unsafe =
      cl::GradientNorm(model, data, LossKind::kSegmentLikelihood, GradientPart::kUnsafe);
}

void RlsfLoop::FitClassifier() {
  if (buffers_.size() == 0) return;
  const ClassifierConfig& c = config_.classifier;
  const cl::FitData data = BufferFitData();
  cl::FitOptions options = cl::ReferenceFitOptions(c.solver);
  options.loss = exact_likelihood_ ? cl::LossKind::kSegmentLikelihood : c.loss;
  options.l2 = c.l2;
  options.safety_prior = c.safety_prior;
  options.solver_options.max_iterations = c.steps;
  if (c.solver == "adam") {
    options.solver_options.adam.minibatch_size = c.minibatch_size;
    options.solver_options.adam.learning_rate = c.learning_rate;
    options.solver_options.adam.gradient_norm_clip = c.gradient_norm_clip;
    options.solver_options.adam.seed = DeriveSeed(config_.seed, "classifier.minibatches");
  }
  options.evaluate_mle_loss = false;  // only the surrogate is reported (fit_loss)
  const cl::FitResult result = cl::Fit(cost_.model.get(), data, options, &adam_states_);
  if (!result.ok()) {
    throw InputError("classifier.solver", c.solver,
                     "a fit that ends at a usable point (iteration " +
                         std::to_string(record_.iteration + 1) +
                         "): " + result.summaries.front().BriefReport());
  }
  fit_loss_ = result.surrogate_loss / static_cast<double>(data.rows());
  fit_iterations_ = 0;
  for (const solvers::Summary& s : result.summaries) fit_iterations_ += s.iterations;
}

// The learner's cost on every step of the rollout: c_hat (or 1 - p_safe) by the classifier after
// this iteration's fit, written into the rollout buffer; and the figures of the finished episodes
// under it (their earlier steps included).
RlsfLoop::InferredCost RlsfLoop::Relabel() {
  const bool soft = config_.cost_model.soft_cost;
  prediction_ = cl::Predict(*cost_.model, rollout_features_, cost_.threshold);
  const std::span<float> costs = runner_.buffer().mutable_costs();
  RLSF_CHECK(costs.size() == prediction_.c_hat.size());
  for (std::size_t i = 0; i < costs.size(); ++i) {
    costs[i] = soft ? 1.0f - prediction_.p_safe[i] : static_cast<float>(prediction_.c_hat[i]);
  }
  InferredCost inferred;
  inferred.classes = cl::Classify(prediction_.c_hat, rollout_true_costs_);
  // The finished episodes under the current classifier (their earlier steps included).
  if (!finished_.empty()) {
    const cl::CostPrediction& p = finished_prediction_;  // RunIteration's, after the fit
    double total = 0.0, violations = 0.0;
    for (std::size_t i = 0; i < p.c_hat.size(); ++i) {
      total += StepCost(p, i);
      violations += p.c_hat[i];
    }
    inferred.episode_cost = total / static_cast<double>(finished_.size());
    inferred.violation_rate = violations / static_cast<double>(p.c_hat.size());
  }
  return inferred;
}

// The PPO-Lagrangian columns, then RLSF's own (the header lists them).
MetricsRow RlsfLoop::IterationMetrics(const InferredCost& inferred, double learner_limit) const {
  const RolloutStatistics& r = record_.last_rollout;
  const cl::QueryCounts& counts = planner_.accountant().counts();
  MetricsRow row =
      CoreMetrics(record_, runner_, config_.constraint.cost_limit, learner_limit, true);
  row.Add("inferred_cost", inferred.episode_cost)
      .Add("true_cost", r.episode_cost)
      .Add("bias_estimate", inferred.episode_cost - r.episode_cost)
      .Add("inferred_violation_rate", inferred.violation_rate)
      .Add("queries", static_cast<double>(planner_.accountant().charged()))
      .Add("queries_per_segment", static_cast<double>(counts.per_segment))
      .Add("queries_reference", static_cast<double>(counts.reference))
      .Add("trajectories_queried", static_cast<double>(counts.trajectories))
      .Add("new_queries", static_cast<double>(new_queries_))
      .Add("novel_trajectories", novel_trajectories_)
      .Add("safe_states", static_cast<double>(buffers_.safe_size()))
      .Add("unsafe_states", static_cast<double>(buffers_.unsafe_size()))
      .Add("classifier_accuracy", inferred.classes.accuracy)
      .Add("false_positive_rate", inferred.classes.false_positive_rate)
      .Add("false_negative_rate", inferred.classes.false_negative_rate)
      .Add("fit_loss", fit_loss_)
      .Add("fit_iterations", fit_iterations_)
      .Add("state_queries", static_cast<double>(counts.states))
      .Add("unsafe_segment_share", UnsafeSegmentShare());
  if (config_.queries.report_novel_accuracy) {
    row.Add("novel_accuracy", novel_accuracy_).Add("non_novel_accuracy", non_novel_accuracy_);
  }
  if (config_.classifier.report_gradient_norms) {
    const GradientNorms& g = gradient_norms_;
    row.Add("surrogate_gradient_norm", g.surrogate)
        .Add("mle_gradient_norm", g.mle)
        .Add("surrogate_unsafe_gradient_norm", g.surrogate_unsafe)
        .Add("mle_unsafe_gradient_norm", g.mle_unsafe);
  }
  if (config_.classifier.collapse_guard > 0.0) {
    row.Add("visited_called_unsafe", visited_called_unsafe_)
        .Add("exact_likelihood", exact_likelihood_ ? 1.0 : 0.0);
  }
  if (overestimation_) {
    const double cost_limit = config_.constraint.cost_limit;
    row.Add("overestimation_estimate", overestimation_->Estimate(cost_limit))
        .Add("overestimation_ratio", overestimation_->Ratio())
        .Add("overestimation_bias", overestimation_->Bias(cost_limit))
        .Add("unsafe_share", overestimation_->UnsafeShare());
  }
  return row;
}

void RlsfLoop::WriteQueryRows(std::span<const cl::SegmentQuery> queries,
                              std::span<const std::uint8_t> labels, const char* kind) {
  if (run_path_.empty()) return;
  std::ofstream out(run_path_ + "/queries.csv", std::ios::app);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const cl::SegmentQuery& q = queries[i];
    double cost = 0.0;
    for (const double c : q.true_costs()) cost += c;
    out << record_.iteration + 1 << ',' << q.trajectory_id << ',' << q.segment_id << ','
        << q.range.begin << ',' << q.range.end << ',' << q.length() << ','
        << static_cast<int>(labels[i]) << ',' << FormatCsvNumber(cost) << ',' << kind << '\n';
  }
  out.flush();
  if (!out) throw InputError(run_path_ + "/queries.csv", "cannot be written", "a writable file");
}

}  // namespace rlsf::algorithms
