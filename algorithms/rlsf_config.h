#pragma once
// The configuration of the RLSF loop (algorithms/rlsf.h): the PPO-Lagrangian sections shared with
// the true-cost loops (algorithms/train_config.h) plus the cost learner's own.
//
// config.yaml (top level; `rlsf train --config F --list-keys` lists every key with its default):
//   algorithm: rlsf
//   env, run, policy, critic, normalizer, advantages, update, multiplier   as for ppo_lagrangian
//   constraint:  cost_limit (c_max), threshold_bonus (delta >= 0: the learner constrains its
//                inferred episode cost by c_max + delta)
//   feedback:    segment_length k (0: whole trajectories), evaluator (oracle | noisy_oracle |
//                file | prompt | replay), segment_cost_threshold c_seg, noise rates,
//                replay_file, query_convention (per_segment | reference)
//   queries:     selector (novelty | random | entropy | disagreement) and its options,
//                schedule (every_novel | uniform | decreasing), total_trajectories, budget
//   cost_model:  kind (mlp | logistic), hidden_sizes, activation, ensemble_size, include_action,
//                feature_indices or feature_parts (named parts of the observation, resolved into
//                indices for the task), threshold tau, soft_cost, load (a learnt cost, frozen: the
//                cost-transfer mode, no feedback asked)
//   classifier:  solver (adam | ceres-lbfgs | nlopt-lbfgs | ipopt), loss (surrogate | mle),
//                steps, minibatch_size, learning_rate, gradient_norm_clip, l2, every_iterations
//   buffer:      safe_capacity_rows, unsafe_capacity_rows (FIFO D_g, D_b)
// The reference's defaults where RLSF_SPEC states them (MLP 2 x 64 ReLU, Adam 1e-3, 500 steps of
// 8192, clip 1, buffers of 2,000,000, tau 0.5, novelty with every novel trajectory queried).

#include <cstdint>
#include <string>
#include <vector>

#include <functional>
#include "algorithms/train_config.h"

#include "core/config.h"
#include "core/mlp.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"
#include "cost_learning/losses.h"
#include "cost_learning/selectors.h"
#include "envs/environment.h"
#include "policy/agent.h"

namespace rlsf::algorithms {

struct FeedbackConfig {
  int segment_length = 0;  // k; 0: the whole trajectory (k = T)
  std::string evaluator = "oracle";
  double segment_cost_threshold = 0.0;  // c_seg
  double false_positive_rate = 0.0;     // noisy_oracle
  double false_negative_rate = 0.0;     // noisy_oracle
  std::string replay_file;              // replay: labels by segment_id (e.g. a run's queries.csv)
  cost_learning::QueryConvention query_convention = cost_learning::QueryConvention::kPerSegment;
  std::string web_host = "127.0.0.1";  // web: the labelling page's address
  int web_port = 8080;                 // web: its port (0: any free one)
  std::string web_token;               // web: empty: none on loopback, a random one elsewhere
  void DeclareFields(config::Fields& f);
};

// How `feedback.evaluator: web` waits for a person: it serves each query round on the labelling
// page (web/) and returns once every segment of the round is labelled. algorithms cannot link
// web/, so a program that can (rlsf train) registers the wait; without one, web is refused.
struct WebFeedbackOptions {
  std::string host;
  int port = 8080;
  std::string token;
};
using WebWaitFactory =
    std::function<cost_learning::FileEvaluator::WaitForLabels(const WebFeedbackOptions&)>;
void SetWebWaitFactory(WebWaitFactory factory);
const WebWaitFactory& GetWebWaitFactory();

struct QueryConfig {
  std::string selector = "novelty";
  int hash_bits = 12;          // novelty: m
  int min_unseen_states = 1;   // novelty: e
  double hash_clip = 10.0;     // novelty: |x_hat| clip
  int max_per_iteration = -1;  // novelty: cap per iteration (< 0: none)
  cost_learning::ScheduleKind schedule = cost_learning::ScheduleKind::kEveryNovel;
  std::int64_t total_trajectories = 0;  // uniform / decreasing: over the run
  std::int64_t budget = -1;             // < 0: none
  cost_learning::BudgetUnit budget_unit = cost_learning::BudgetUnit::kQueries;
  // Novelty against error (the paper's appendix figure): metrics novel_accuracy and
  // non_novel_accuracy, the classifier before each iteration's fit on the states of the rollout's
  // novel and non-novel trajectories (novelty only).
  bool report_novel_accuracy = false;
  void DeclareFields(config::Fields& f);
};

struct CostModelConfig {
  std::string kind = "mlp";
  std::vector<int> hidden_sizes = {64, 64};
  Activation activation = Activation::kRelu;
  int ensemble_size = 1;  // > 1: an ensemble (p_safe averaged, c_hat by majority)
  bool include_action = false;
  std::vector<int> feature_indices;  // into (observation[, action]); empty: all
  // Parts of the task's observation by name (envs::Spec::observation_parts, e.g. magnetometer,
  // circle_lidar; lidars: every lidar): Resolve turns them into feature_indices for the task the
  // run trains on, so that one config reads the same quantities of any body (cost transfer).
  std::vector<std::string> feature_parts;
  std::vector<std::string> extra_features;  // of the task's Spec::extra_feature_names, appended
  double threshold = 0.5;                   // tau: c_hat = 1[p_safe < tau]
  bool soft_cost = false;                   // the learner's cost is 1 - p_safe instead of c_hat
  std::string load;  // a learnt cost to use frozen (model file, run dir, checkpoint)
  void DeclareFields(config::Fields& f);
  cost_learning::FeatureSpec Features() const {
    return {include_action, feature_indices, extra_features, {}};
  }
};

struct ClassifierConfig {
  std::string solver = "adam";
  cost_learning::LossKind loss = cost_learning::LossKind::kSurrogate;
  int steps = 500;  // Adam steps, or a full-batch solver's iterations, per fit
  int minibatch_size = 8192;
  double learning_rate = 1e-3;
  double gradient_norm_clip = 1.0;
  double l2 = 0.0;
  // loss mle: per-step credit, a prior of w pseudo-observations of safety on each state of an
  // unsafe segment (cost_learning/losses.h; 0: the exact Eq. 3).
  double safety_prior = 0.0;
  // The all-unsafe collapse's guard (docs/overestimation.md), in [0, 1]; 0: off. When the
  // classifier fitted with the surrogate calls more than this share of the rollout's states unsafe
  // (the collapse: every visited state looks unsafe, and the cheapest policy ends its episodes),
  // the fits use the exact likelihood (Eq. 3) for the rest of the run: it needs only one unsafe
  // state per unsafe segment. No true cost is read.
  double collapse_guard = 0.0;
  int every_iterations = 1;  // fit after every n-th iteration's feedback
  // Before each fit, the norms of the surrogate's and of the exact likelihood's gradients at the
  // classifier's parameters (metrics surrogate_gradient_norm, mle_gradient_norm; the Eq. 3
  // against Eq. 4 ablation, docs/ablations.md). A forward and backward pass over the data each.
  bool report_gradient_norms = false;
  void DeclareFields(config::Fields& f);
};

struct BufferConfig {
  std::int64_t safe_capacity_rows = 2'000'000;
  std::int64_t unsafe_capacity_rows = 2'000'000;
  void DeclareFields(config::Fields& f);
};

struct RlsfTrainConfig : CommonTrainConfig {
  explicit RlsfTrainConfig(std::string preset_name = "default");

  FeedbackConfig feedback;
  QueryConfig queries;
  CostModelConfig cost_model;
  ClassifierConfig classifier;
  BufferConfig buffer;

  double threshold_bonus() const { return constraint.learner_limit_offset; }
  bool frozen_cost() const { return !cost_model.load.empty(); }
  void DeclareFields(config::Fields& f);
  // After loading: the task's cost limit, thread counts, and the checks that need the task or
  // tie sections together (InputError naming the key).
  void Resolve(const envs::Spec& spec);
};

}  // namespace rlsf::algorithms
