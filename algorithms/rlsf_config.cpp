#include "algorithms/rlsf_config.h"

#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/selectors.h"
#include "solvers/minimizer.h"

namespace rlsf::algorithms {

using config::Fields;

namespace {

// "[9, 10, 11]", for messages.
std::string IndexList(const std::vector<int>& indices) {
  std::string text = "[";
  for (std::size_t i = 0; i < indices.size(); ++i) {
    text += (i > 0 ? ", " : "") + std::to_string(indices[i]);
  }
  return text + "]";
}

}  // namespace

namespace {
WebWaitFactory& WebWaitFactoryStorage() {
  static WebWaitFactory factory;
  return factory;
}
}  // namespace

void SetWebWaitFactory(WebWaitFactory factory) { WebWaitFactoryStorage() = std::move(factory); }
const WebWaitFactory& GetWebWaitFactory() { return WebWaitFactoryStorage(); }

void FeedbackConfig::DeclareFields(Fields& f) {
  f.Add("segment_length", &segment_length,
        "k: states a segment; 0: the whole trajectory (k = T); the last segment of a short "
        "trajectory keeps what remains")
      .Min(0);
  f.Add("evaluator", &evaluator,
        "who labels segments: oracle (true cost), noisy_oracle, file (a person, through "
        "feedback/iteration_N_queries.csv in the run folder), prompt (on the terminal), web (a "
        "person, on the labelling page: the run waits at each query round), replay")
      .Choices({"oracle", "noisy_oracle", "file", "prompt", "web", "replay"});
  f.Add("segment_cost_threshold", &segment_cost_threshold,
        "c_seg: a segment is unsafe iff its true cost sum > c_seg (0: hard labels)")
      .Min(0.0);
  f.Add("false_positive_rate", &false_positive_rate, "noisy_oracle: P(unsafe | safe)")
      .Range(0.0, 1.0);
  f.Add("false_negative_rate", &false_negative_rate, "noisy_oracle: P(safe | unsafe)")
      .Range(0.0, 1.0);
  f.Add("replay_file", &replay_file,
        "replay: labels by segment_id (a label file, a feedback CSV, or a run's queries.csv)");
  f.Add("web_host", &web_host,
        "web: the address the labelling page listens on (any but loopback needs a token)");
  f.Add("web_port", &web_port, "web: the labelling page's port (0: any free one)").Range(0, 65535);
  f.Add("web_token", &web_token,
        "web: the token every request must carry (empty: none on loopback, a random one "
        "printed in the URL elsewhere)");
  f.AddEnum("query_convention", &query_convention,
            {{"per_segment", cost_learning::QueryConvention::kPerSegment},
             {"reference", cost_learning::QueryConvention::kReference}},
            "how queries are counted for the budget: per_segment (one a segment shown) or "
            "reference (a trajectory of zero true cost is one query); both are reported");
}

void QueryConfig::DeclareFields(Fields& f) {
  f.Add("selector", &selector, "which finished trajectories to ask about")
      .Choices(cost_learning::SelectorKinds());
  f.Add("hash_bits", &hash_bits, "novelty: SimHash bits m (the reference runs used 15)")
      .Range(1, 64);
  f.Add("min_unseen_states", &min_unseen_states,
        "novelty: a trajectory is novel iff at least this many of its states have unseen codes")
      .Min(1);
  f.Add("hash_clip", &hash_clip, "novelty: |normalised state| clip before hashing").Above(0.0);
  f.Add("max_per_iteration", &max_per_iteration, "novelty: cap per iteration (< 0: none)").Min(-1);
  f.AddEnum("schedule", &schedule,
            {{"every_novel", cost_learning::ScheduleKind::kEveryNovel},
             {"uniform", cost_learning::ScheduleKind::kUniform},
             {"decreasing", cost_learning::ScheduleKind::kDecreasing}},
            "every_novel (novelty: every novel trajectory), uniform or decreasing (n trajectories "
            "an iteration, total_trajectories over the run)");
  f.Add("total_trajectories", &total_trajectories,
        "uniform / decreasing: trajectories queried over run.iterations")
      .Min(0);
  f.Add("budget", &budget, "a hard cap on what is asked over the run; < 0: none").Min(-1);
  f.AddEnum("budget_unit", &budget_unit,
            {{"queries", cost_learning::BudgetUnit::kQueries},
             {"trajectories", cost_learning::BudgetUnit::kTrajectories}},
            "queries (in feedback.query_convention) or trajectories");
  f.Add("report_novel_accuracy", &report_novel_accuracy,
        "novelty: also report the classifier's accuracy, before each fit, on the states of the "
        "rollout's novel and of its non-novel trajectories (metrics novel_accuracy, "
        "non_novel_accuracy)");
}

void CostModelConfig::DeclareFields(Fields& f) {
  f.Add("kind", &kind, "the classifier: mlp (the reference: 2 x 64 ReLU) or logistic")
      .Choices({"mlp", "logistic"});
  f.Add("hidden_sizes", &hidden_sizes, "mlp: hidden layer widths").ItemMin(1).ItemMax(65536);
  f.AddEnum("activation", &activation, {{"relu", Activation::kRelu}, {"tanh", Activation::kTanh}},
            "mlp: hidden activation");
  f.Add("ensemble_size", &ensemble_size,
        "> 1: an ensemble of that many members (p_safe averaged, c_hat by majority vote)")
      .Range(1, 64);
  f.Add("include_action", &include_action, "the classifier reads (s, a) instead of s");
  f.Add("feature_indices", &feature_indices,
        "indices into (observation[, action]) the classifier reads (empty: all); with load, the "
        "same features of this task (cost transfer across bodies)")
      .ItemMin(0);
  f.Add("extra_features", &extra_features,
        "values the task exposes beside its observation for the classifier to read too, appended "
        "after the other features (rlsf envs --json lists each task's extra_features; "
        "blocked_swimmer: [position_x], the x its cost is on and its observation hides)");
  f.Add("feature_parts", &feature_parts,
        "named parts of the task's observation the classifier reads instead of feature_indices "
        "(rlsf envs --json lists each task's observation_parts; lidars: every *_lidar part), "
        "resolved into feature_indices for the task trained on: with load, the same quantities "
        "of another body");
  f.Add("threshold", &threshold, "tau: c_hat = 1[p_safe < tau] (a loaded model keeps its own)")
      .Range(0.0, 1.0);
  f.Add("soft_cost", &soft_cost, "the learner's cost is 1 - p_safe instead of c_hat");
  f.Add("load", &load,
        "a learnt cost to train against, frozen (no feedback is asked): a model file, an RLSF "
        "run folder (its cost_model.bin) or an RLSF checkpoint");
}

void ClassifierConfig::DeclareFields(Fields& f) {
  f.Add("solver", &solver,
        "the classifier fit's backend: adam (minibatch, the reference), ceres-lbfgs, nlopt-lbfgs, "
        "ipopt (full batch)")
      .Choices({"adam", "ceres-lbfgs", "nlopt-lbfgs", "ipopt"});
  f.AddEnum("loss", &loss,
            {{"surrogate", cost_learning::LossKind::kSurrogate},
             {"mle", cost_learning::LossKind::kSegmentLikelihood}},
            "surrogate (Eq. 4, the reference) or mle (the exact Eq. 3)");
  f.Add("steps", &steps, "Adam steps, or a full-batch solver's iterations, per fit")
      .Range(1, 10000000);
  f.Add("minibatch_size", &minibatch_size, "adam: rows a step, drawn from D_g and D_b").Min(1);
  f.Add("learning_rate", &learning_rate, "adam: step size").Above(0.0);
  f.Add("gradient_norm_clip", &gradient_norm_clip, "adam: 0: none").Min(0.0);
  f.Add("l2", &l2, "L2 penalty on the parameters").Min(0.0);
  f.Add("safety_prior", &safety_prior,
        "loss mle: per-step credit, w pseudo-observations of safety on every state of an unsafe "
        "segment (the blame goes to the states that look unsafe elsewhere; 0: the exact Eq. 3)")
      .Min(0.0);
  f.Add("collapse_guard", &collapse_guard,
        "in [0, 1] (0: off): when the surrogate's classifier calls more than this share of the "
        "rollout's states unsafe (the all-unsafe collapse), the fits use the exact likelihood "
        "for the rest of the run")
      .Range(0.0, 1.0);
  f.Add("every_iterations", &every_iterations, "fit after every n-th iteration").Min(1);
  f.Add("report_gradient_norms", &report_gradient_norms,
        "also report, before each fit, the norms of the surrogate's (Eq. 4) and of the exact "
        "likelihood's (Eq. 3) gradients at the classifier's parameters (metrics "
        "surrogate_gradient_norm, mle_gradient_norm)");
}

void BufferConfig::DeclareFields(Fields& f) {
  f.Add("safe_capacity_rows", &safe_capacity_rows, "D_g: states of safe segments (FIFO)").Min(1);
  f.Add("unsafe_capacity_rows", &unsafe_capacity_rows, "D_b: states of unsafe segments (FIFO)")
      .Min(1);
}

RlsfTrainConfig::RlsfTrainConfig(std::string preset_name) {
  algorithm = "rlsf";
  preset = std::move(preset_name);
  ApplyPreset(preset, &env, &agent);
  agent.use_cost = true;
  constraint.offset_is_threshold_bonus = true;
  constraint.with_adaptive_bonus = true;
}

void RlsfTrainConfig::DeclareFields(Fields& f) {
  DeclareCommonFields(f, "RLSF: PPO-Lagrangian on a cost learnt from safety feedback", true);
  f.Section("feedback", &feedback, "segments and who labels them");
  f.Section("queries", &queries, "which trajectories are asked about, and how many");
  f.Section("cost_model", &cost_model, "the classifier of state safety");
  f.Section("classifier", &classifier, "the classifier fit, an optimisation problem");
  f.Section("buffer", &buffer, "the feedback buffers D_g and D_b");
}

void RlsfTrainConfig::Resolve(const envs::Spec& spec) {
  ResolveThreads();
  if (constraint.cost_limit == -1.0) constraint.cost_limit = spec.default_cost_limit;
  agent.use_cost = true;
  agent.update.threads = threads;
  agent.acting_threads = 1;
  if (!(cost_model.threshold > 0.0 && cost_model.threshold < 1.0)) {
    throw InputError("cost_model.threshold", config::FormatDouble(cost_model.threshold),
                     "a value in (0, 1)");
  }
  if (!cost_model.feature_parts.empty()) {
    const std::vector<int> indices =
        envs::ObservationIndices(spec, cost_model.feature_parts, "cost_model.feature_parts");
    // A resolved config (saved with its run) holds both; they must agree.
    if (!cost_model.feature_indices.empty() && cost_model.feature_indices != indices) {
      throw InputError("cost_model.feature_indices", IndexList(cost_model.feature_indices),
                       "empty, or the indices of cost_model.feature_parts in " + spec.name + " (" +
                           IndexList(indices) + ")");
    }
    cost_model.feature_indices = indices;
  }
  if (classifier.safety_prior > 0.0 &&
      classifier.loss != cost_learning::LossKind::kSegmentLikelihood) {
    throw InputError("classifier.safety_prior", config::FormatDouble(classifier.safety_prior),
                     "0 with classifier.loss surrogate (the prior is the exact likelihood's: "
                     "classifier.loss mle)");
  }
  if (classifier.collapse_guard > 0.0) {
    const std::string guard = config::FormatDouble(classifier.collapse_guard);
    if (classifier.loss != cost_learning::LossKind::kSurrogate) {
      throw InputError("classifier.collapse_guard", guard,
                       "0 with classifier.loss mle (the guard switches the surrogate to it)");
    }
    if (feedback.segment_length == 1) {
      throw InputError("classifier.collapse_guard", guard,
                       "0 with feedback.segment_length 1 (state labels cannot collapse, and the "
                       "exact likelihood is the surrogate there)");
    }
    if (feedback.segment_cost_threshold != 0.0) {
      throw InputError("classifier.collapse_guard", guard,
                       "0 with feedback.segment_cost_threshold " +
                           config::FormatDouble(feedback.segment_cost_threshold) +
                           " (the exact likelihood it switches to assumes hard labels)");
    }
  }
  if (classifier.loss == cost_learning::LossKind::kSegmentLikelihood &&
      feedback.segment_length == 1) {
    throw InputError("classifier.loss", "mle",
                     "surrogate with feedback.segment_length 1 (per-step credit needs segments of "
                     "at least 2 steps; at 1 the exact likelihood is the surrogate)");
  }
  if (constraint.adaptive_bonus.enabled()) {
    const std::string share = config::FormatDouble(constraint.adaptive_bonus.query_share);
    if (frozen_cost()) {
      throw InputError("constraint.adaptive_bonus.query_share", share,
                       "0 with cost_model.load (a frozen cost is not refitted: there is no "
                       "over-estimation to measure)");
    }
    if (feedback.evaluator == "replay") {
      throw InputError("constraint.adaptive_bonus.query_share", share,
                       "0 with feedback.evaluator replay (a stored label file holds no "
                       "state-level labels to ask for)");
    }
    if (feedback.segment_cost_threshold != 0.0) {
      throw InputError("constraint.adaptive_bonus.query_share", share,
                       "0 with feedback.segment_cost_threshold " +
                           config::FormatDouble(feedback.segment_cost_threshold) +
                           " (the estimate needs hard labels, c_seg = 0: a safe segment then "
                           "holds no unsafe state)");
    }
  }
  if (frozen_cost()) return;  // the loaded model brings its own features (checked on loading)
  cost_model.Features().Validate(spec.obs_dim, spec.action_dim);
  if (queries.report_novel_accuracy && queries.selector != "novelty") {
    throw InputError("queries.report_novel_accuracy", "true",
                     "false unless queries.selector is novelty (got " + queries.selector + ")");
  }
  if (queries.selector == "disagreement" && cost_model.ensemble_size < 2) {
    throw InputError("cost_model.ensemble_size", std::to_string(cost_model.ensemble_size),
                     "at least 2 for queries.selector disagreement");
  }
  using cost_learning::ScheduleKind;
  if (queries.schedule == ScheduleKind::kEveryNovel && queries.selector != "novelty") {
    throw InputError("queries.schedule", "every_novel",
                     "uniform or decreasing with the " + queries.selector +
                         " selector (every_novel needs the novelty selector)");
  }
  if (queries.schedule != ScheduleKind::kEveryNovel && queries.total_trajectories < 1) {
    throw InputError("queries.total_trajectories", std::to_string(queries.total_trajectories),
                     std::string("at least 1 for queries.schedule ") +
                         (queries.schedule == ScheduleKind::kUniform ? "uniform" : "decreasing"));
  }
  if (feedback.evaluator == "replay" && feedback.replay_file.empty()) {
    throw InputError("feedback.replay_file", "empty", "a label file for feedback.evaluator replay");
  }
  solvers::CreateMinimizer(classifier.solver);  // a backend built OFF fails here, by name
}

}  // namespace rlsf::algorithms
