#pragma once
// RLSF (RLSF_SPEC section 7): PPO-Lagrangian against a cost learnt from safety feedback. One
// iteration:
//   1 roll out the policy (AgentRunner, the learner's costs left empty);
//   2 select finished trajectories (novelty / random / entropy / disagreement, under the
//     schedule and budget of cost_learning::QueryPlanner);
//   3 cut them into segments of k states and have the evaluator label them;
//   4 add their states to D_g / D_b (and to the SimHash counts);
//   5 fit the classifier (any backend, warm-started, Adam's moments kept);
//   6 relabel the rollout with c_hat (or 1 - p_safe);
//   7 update the multiplier and the policy against c_hat, limit c_max + delta.
// With constraint.adaptive_bonus.query_share > 0, after step 5 a few states of this iteration's
// unsafe-labelled segments are labelled one by one (one-step segments, through the same
// evaluator) to estimate the learnt cost's over-estimation; the limit of step 7 is then
// c_max + b_hat + delta (form additive) or rho_hat * c_max + delta (form ratio), where b_hat and
// rho_hat estimate the over-estimation (cost_learning/overestimation.h).
// With cost_model.load the classifier is a frozen learnt cost and steps 2-5 are skipped (cost
// transfer: a fresh PPO-Lagrangian agent trained on a cost learnt elsewhere).
//
// WHO SEES THE TRUE COST. The learner (policy::Agent, its rollout buffer, the multiplier) is
// given only the classifier's output: AgentRunner collects with CostFeed::kNone and Relabel()
// writes c_hat into the buffer. The true cost is read in one place, RecordStep() (the audited
// envs::TrueCostAccess::Grant() of this loop), into what only the evaluator (segment labels,
// query accounting) and the metrics (accuracy, bias) read: each Trajectory's true_costs and the
// rollout's witness column. `before_update` (tests) sees the buffer exactly as the update does.
//
// The classifier reads, for step t, the observation the step led to (and a_t with
// include_action): the state whose true cost the step reports, so that with k = 1 the labels are
// exact state labels.
//
// Files in the run folder (AttachRunDirectory): queries.csv (one row a segment asked:
// iteration, trajectory_id, segment_id, begin, end, length, label, true_cost (the segment's sum,
// for analysis; the evaluator saw what its kind allows), kind (segment, or state: the adaptive
// bonus's state-level queries)), which the replay evaluator can read back; cost_model.bin after
// every iteration (cost_learning/model_file.h; `cost_model.load` takes it, the run folder, or a
// checkpoint); feedback/iteration_N_queries.csv (and _states.csv) for the file evaluator.
//
// Metrics row: the PPO-Lagrangian columns (episode_cost is the true cost), then inferred_cost
// (mean episode sum of the learner's cost over the finished episodes, by the classifier after
// this iteration's fit), true_cost (= episode_cost), bias_estimate (inferred - true),
// inferred_violation_rate, queries (cumulative, in the budget's convention), queries_per_segment,
// queries_reference, trajectories_queried (cumulative), new_queries, novel_trajectories,
// safe_states, unsafe_states (buffer sizes), classifier_accuracy, false_positive_rate,
// false_negative_rate (state level, c_hat against 1[c > 0] on the rollout's steps),
// fit_loss (surrogate per state at the fit), fit_iterations, state_queries (cumulative, in
// queries), unsafe_segment_share (of this iteration's labelled segments, the share labelled
// unsafe; nan without queries); with queries.report_novel_accuracy also novel_accuracy and
// non_novel_accuracy (the classifier before this iteration's fit, right on the states of the
// rollout's novel and of its non-novel trajectories; nan when there is none of the kind); with
// classifier.report_gradient_norms also surrogate_gradient_norm and mle_gradient_norm (|grad L/N|
// of Eq. 4 and of Eq. 3 at the parameters this iteration's fit starts from; nan without a fit)
// and surrogate_unsafe_gradient_norm, mle_unsafe_gradient_norm (the unsafe labels' part of each);
// with classifier.collapse_guard also visited_called_unsafe
// (the guard's check: the share of the rollout's states called unsafe, after the fit) and
// exact_likelihood (1 once it switched); with the adaptive bonus also overestimation_estimate (the
// form's: b_hat or rho_hat), overestimation_ratio (rho_hat), overestimation_bias (b_hat),
// unsafe_share (p_hat).

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/agent_runner.h"
#include "algorithms/lagrangian_steps.h"
#include "algorithms/rlsf_config.h"
#include "algorithms/training.h"
#include "cost_learning/buffers.h"
#include "cost_learning/cost_model.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"
#include "cost_learning/fitter.h"
#include "cost_learning/model_file.h"
#include "cost_learning/overestimation.h"
#include "cost_learning/selectors.h"
#include "solvers/minimizer.h"

namespace rlsf::algorithms {

// A learnt cost from `path`: a cost model file (rlsf fit-cost, an RLSF run's cost_model.bin), an
// RLSF run folder (its cost_model.bin), or an RLSF checkpoint file. InputError naming it otherwise.
cost_learning::SavedCostModel LoadLearntCost(const std::string& path);

// Seconds spent in each part of the last iteration (for benchmarks; not in metrics.csv, which
// must be reproducible).
struct RlsfTiming {
  double collect = 0.0;   // rollout (acting, stepping, recording)
  double feedback = 0.0;  // selection, evaluation, buffers, novelty counts
  double fit = 0.0;       // classifier fit
  double relabel = 0.0;   // predictions for the buffer, episodes and metrics
  double update = 0.0;    // multiplier, critics, actor
};

class RlsfLoop : public TrainingLoop {
 public:
  // The run folder's files beside metrics.csv.
  static constexpr const char* kCostModelFile = "cost_model.bin";
  // The loop's checkpoint section; "-2" since the state queries and the adaptive bonus (a
  // checkpoint of "rlsf-loop" is refused when resuming, but its cost model can still be loaded).
  static constexpr const char* kCheckpointTag = "rlsf-loop-3";
  // feedback.evaluator web: the run's labelling queue (one query file a round, as `rlsf label
  // --queue` reads them), the labels coming back in feedback/iteration_N_queries_labels.csv.
  static constexpr const char* kWebQueueFolder = "feedback_queue";
  static constexpr const char* kQueriesHeader =
      "iteration,trajectory_id,segment_id,begin,end,length,label,true_cost,kind";

  // `config` resolved (RlsfTrainConfig::Resolve). InputError for a bad task, option or file.
  explicit RlsfLoop(const RlsfTrainConfig& config);
  ~RlsfLoop() override;

  std::string algorithm() const override { return "rlsf"; }
  std::int64_t iteration() const override { return record_.iteration; }
  IterationReport RunIteration() override;
  void WriteCheckpoint(std::ostream& out) const override;
  void ReadCheckpoint(std::istream& in) override;
  void AttachRunDirectory(const RunDirectory& run_dir) override;
  JsonObject Summary() const override;
  EvaluationResult Evaluate(int episodes, bool deterministic, std::uint64_t seed) override;
  std::string NumericFault() const override { return NumericFaultOf(runner_, cost_.model.get()); }

  const RlsfTrainConfig& config() const { return config_; }
  policy::Agent& agent() { return runner_.agent(); }
  const envs::Environment& environment() const { return runner_.environment(); }
  cost_learning::CostModel& cost_model() { return *cost_.model; }
  const cost_learning::FeatureSpec& features() const { return cost_.features; }
  double threshold() const { return cost_.threshold; }
  const cost_learning::FeedbackBuffers& buffers() const { return buffers_; }
  const cost_learning::QueryPlanner& planner() const { return planner_; }
  const RlsfTiming& last_timing() const { return timing_; }
  std::uint64_t env_steps() const { return runner_.total_steps(); }
  // c_hat and p_safe of the last rollout's steps, row = step * num_envs + env.
  const cost_learning::CostPrediction& last_prediction() const { return prediction_; }
  // The true cost of the last rollout's steps: metrics only (tests compare c_hat with it).
  std::span<const double> last_true_costs() const { return rollout_true_costs_; }

  // Tests: called with the rollout buffer just before the policy update reads it.
  std::function<void(const policy::RolloutBuffer&)> before_update;

 private:
  // The rollout's figures under the learnt cost (Relabel).
  struct InferredCost {
    double episode_cost = std::numeric_limits<double>::quiet_NaN();  // NaN: no episode finished
    double violation_rate = std::numeric_limits<double>::quiet_NaN();
    cost_learning::ClassificationMetrics classes;  // c_hat against the true cost, state level
  };

  // The steps of RunIteration (the paper's Algorithm 1), in rlsf.cpp; the rest of the loop (its
  // construction, checkpoints, summary) is in rlsf_setup.cpp and rlsf_state.cpp.
  void CollectRollout();
  void RecordStep(int t, std::span<const double> env_actions,
                  std::span<const envs::Transition> transitions);
  void AskForFeedback(std::int64_t first_trajectory_id);
  void FitClassifier();
  // D_g and D_b as the fits read them, with the segments where the loop keeps them.
  cost_learning::FitData BufferFitData() const;
  void EstimateOverestimation();      // the adaptive bonus, after the fit
  void EstimateRolloutBias(int due);  // its form rollout
  cost_learning::SegmentLabels AskStates(std::span<const cost_learning::SegmentQuery> states);
  double LearnerLimit() const;        // c_max + delta, or the adaptive bonus's
  double UnsafeSegmentShare() const;  // of this iteration's labelled segments; NaN without any
  // classifier.collapse_guard: the share of the rollout's states the classifier calls unsafe, and
  // the switch to the exact likelihood when it exceeds the guard.
  double VisitedCalledUnsafe() const;
  // The classifier's prediction on this rollout's finished episodes (their steps in order), after
  // the fit: made once an iteration, read by the adaptive bonus and by Relabel.
  void PredictFinished();
  std::vector<float> FinishedFeatures() const;  // finished_'s states, one after the other
  double StepCost(const cost_learning::CostPrediction& p, std::size_t i) const;  // c_hat or 1-p
  void GuardAgainstCollapse();
  // The file evaluator's file for this iteration's `what` (queries, states), in the run folder.
  void SetFeedbackFile(const std::string& what);
  void MeasureNovelAccuracy(const std::vector<bool>& novel);
  void MeasureGradientNorms();
  // The replay file of the file evaluator's query file for `queries` (none for other evaluators).
  void WriteReplays(std::span<const cost_learning::SegmentQuery> queries) const;
  InferredCost Relabel();
  MetricsRow IterationMetrics(const InferredCost& inferred, double learner_limit) const;
  void WriteQueryRows(std::span<const cost_learning::SegmentQuery> queries,
                      std::span<const std::uint8_t> labels, const char* kind);

  RlsfTrainConfig config_;
  AgentRunner runner_;
  cost_learning::SavedCostModel cost_;  // what the classifier reads, tau, the model
  int dimension_;
  cost_learning::FeedbackBuffers buffers_;
  std::optional<cost_learning::FeedbackSet> segments_;  // loss mle: every labelled segment
  std::unique_ptr<cost_learning::TrajectorySelector> selector_;
  cost_learning::QueryPlanner planner_;
  std::unique_ptr<cost_learning::Evaluator> evaluator_;
  std::vector<solvers::AdamState> adam_states_;
  std::optional<cost_learning::OverestimationEstimator> overestimation_;  // the adaptive bonus

  // Recording (RecordStep): each slot's trajectory in progress, those finished in this rollout
  // (VectorEnv's order: by step, then slot), and every rollout step's features and true cost.
  std::vector<cost_learning::Trajectory> open_;
  std::vector<cost_learning::Trajectory> finished_;
  // With the file or web evaluator: what replays each of finished_ (its reset seed and actions),
  // written beside each query file for the labelling page (cost_learning/replay_file.h).
  std::vector<EnvSlots::EpisodeReplay> finished_replays_;
  bool keep_replays_ = false;
  std::vector<float> rollout_features_;     // (rows x dimension)
  std::vector<double> rollout_true_costs_;  // (rows) metrics only
  std::int64_t next_trajectory_id_ = 0;
  std::int64_t next_segment_id_ = 0;

  // This iteration's feedback and fit, for the metrics (the queries point into finished_).
  std::vector<cost_learning::SegmentQuery> queries_;
  cost_learning::SegmentLabels labels_;
  std::int64_t new_queries_ = 0;
  int novel_trajectories_ = 0;
  // queries.report_novel_accuracy: this iteration's, before the fit (NaN: no such trajectory).
  double novel_accuracy_ = std::numeric_limits<double>::quiet_NaN();
  double non_novel_accuracy_ = std::numeric_limits<double>::quiet_NaN();
  // classifier.report_gradient_norms: before this iteration's fit (NaN without one).
  struct GradientNorms {
    double surrogate = std::numeric_limits<double>::quiet_NaN();
    double mle = std::numeric_limits<double>::quiet_NaN();
    double surrogate_unsafe = std::numeric_limits<double>::quiet_NaN();
    double mle_unsafe = std::numeric_limits<double>::quiet_NaN();
  };
  GradientNorms gradient_norms_;
  cost_learning::CostPrediction finished_prediction_;  // PredictFinished's, this iteration's
  bool exact_likelihood_ = false;  // the collapse guard switched the fits to Eq. 3
  double visited_called_unsafe_ = std::numeric_limits<double>::quiet_NaN();
  double fit_loss_ = 0.0;
  int fit_iterations_ = 0;
  cost_learning::CostPrediction prediction_;

  std::string run_path_;  // "" until AttachRunDirectory
  LoopRecord record_;
  RlsfTiming timing_;
};

}  // namespace rlsf::algorithms
