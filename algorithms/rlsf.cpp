#include "algorithms/rlsf.h"

#include "algorithms/lagrangian_steps.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "core/check.h"
#include "core/error.h"
#include "core/io.h"
#include "core/random.h"
#include "core/serialize.h"
#include "core/timer.h"
#include "cost_learning/fitter.h"
#include "cost_learning/losses.h"
#include "envs/registry.h"

namespace rlsf::algorithms {
namespace {

namespace cl = cost_learning;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr const char* kQueriesHeader =
    "iteration,trajectory_id,segment_id,begin,end,length,label,true_cost";
constexpr const char* kCostModelFile = "cost_model.bin";

const RlsfTrainConfig& Checked(const RlsfTrainConfig& config) {
  if (config.constraint.cost_limit < 0.0) {
    throw InputError("constraint.cost_limit", config::FormatDouble(config.constraint.cost_limit),
                     "a resolved limit >= 0 (RlsfTrainConfig::Resolve)");
  }
  return config;
}

std::unique_ptr<cl::CostModel> NewModel(const CostModelConfig& c, int dimension, int threads,
                                        std::uint64_t seed, int member) {
  if (c.kind == "logistic") return std::make_unique<cl::LogisticModel>(dimension);
  RLSF_CHECK(c.kind == "mlp") << c.kind;
  cl::MlpModelOptions options;
  options.hidden_sizes = c.hidden_sizes;
  options.activation = c.activation;
  options.num_threads = threads;
  Rng rng(seed, "cost_model.init", static_cast<std::uint64_t>(member));
  return std::make_unique<cl::MlpModel>(dimension, options, &rng);
}

// The classifier the run starts with: a new one, or the learnt cost of cost_model.load, reading
// this task's features (feature_indices, when given, map the loaded model onto this body).
cl::SavedCostModel InitialCost(const RlsfTrainConfig& config, const envs::Spec& spec) {
  const CostModelConfig& c = config.cost_model;
  cl::SavedCostModel cost;
  if (config.frozen_cost()) {
    cost = LoadLearntCost(c.load);
    if (!c.feature_indices.empty() || !c.extra_features.empty()) cost.features = c.Features();
    cost.features.ResolveExtraFeatures(spec.extra_feature_names, spec.name);
    const int dimension = cost.features.Dimension(spec.obs_dim, spec.action_dim);
    if (dimension != cost.model->input_dim()) {
      throw InputError("cost_model.feature_indices",
                       std::to_string(dimension) + " features of " + spec.name,
                       std::to_string(cost.model->input_dim()) + " (what the model in " + c.load +
                           " reads): give cost_model.feature_indices for this task");
    }
    try {
      cost.features.Validate(spec.obs_dim, spec.action_dim);
    } catch (const InputError& e) {
      throw InputError(
          "cost_model.feature_indices", e.what(),
          "indices into this task's observation (" + std::to_string(spec.obs_dim) + " values)");
    }
    return cost;
  }
  cost.features = c.Features();
  cost.features.ResolveExtraFeatures(spec.extra_feature_names, spec.name);
  cost.threshold = c.threshold;
  const int dimension = cost.features.Dimension(spec.obs_dim, spec.action_dim);
  const int threads = config.threads;
  if (c.ensemble_size == 1) {
    cost.model = NewModel(c, dimension, threads, config.seed, 0);
  } else {
    std::vector<std::unique_ptr<cl::CostModel>> members;
    for (int k = 0; k < c.ensemble_size; ++k) {
      members.push_back(NewModel(c, dimension, threads, config.seed, k));
    }
    cost.model = std::make_unique<cl::EnsembleModel>(std::move(members));
  }
  return cost;
}

cl::ScheduleOptions Schedule(const RlsfTrainConfig& config, const envs::Spec& spec) {
  cl::ScheduleOptions s;
  s.kind = cl::ParseScheduleKind(config.queries.schedule);
  s.total_trajectories = config.queries.total_trajectories;
  s.iterations = static_cast<int>(config.run.iterations);
  const std::int64_t steps =
      static_cast<std::int64_t>(config.env.num_envs) * config.env.steps_per_env;
  s.trajectories_per_rollout = static_cast<int>(std::max<std::int64_t>(1, steps / spec.horizon));
  return s;
}

cl::BudgetOptions Budget(const RlsfTrainConfig& config) {
  cl::BudgetOptions b;
  b.limit = config.queries.budget;
  b.unit = cl::ParseBudgetUnit(config.queries.budget_unit);
  b.convention = cl::ParseQueryConvention(config.feedback.query_convention);
  return b;
}

void WriteAdamState(const solvers::AdamState& s, BinaryWriter* w) {
  w->Vector(
      std::vector<double>(s.first_moment.data(), s.first_moment.data() + s.first_moment.size()));
  w->Vector(
      std::vector<double>(s.second_moment.data(), s.second_moment.data() + s.second_moment.size()));
  w->Pod<std::int64_t>(s.step);
  w->Vector(s.rng_state);
  w->Vector(s.epoch_order);
  w->Pod<std::int64_t>(s.epoch_position);
}

solvers::AdamState ReadAdamState(BinaryReader* r) {
  solvers::AdamState s;
  const auto first = r->Vector<double>("adam first moment");
  const auto second = r->Vector<double>("adam second moment");
  if (first.size() != second.size()) r->Corrupt("adam moments", "two sizes");
  s.first_moment =
      Eigen::Map<const Eigen::VectorXd>(first.data(), static_cast<Eigen::Index>(first.size()));
  s.second_moment =
      Eigen::Map<const Eigen::VectorXd>(second.data(), static_cast<Eigen::Index>(second.size()));
  s.step = r->Pod<std::int64_t>("adam step");
  s.rng_state = r->Vector<std::uint64_t>("adam rng", 64);
  s.epoch_order = r->Vector<std::int64_t>("adam epoch order");
  s.epoch_position = r->Pod<std::int64_t>("adam epoch position");
  return s;
}

// p_safe of each ensemble member: (rows x K), row-major.
void MemberProbabilities(cl::CostModel& model, std::span<const float> features, int rows,
                         std::span<float> p_safe) {
  auto* ensemble = dynamic_cast<cl::EnsembleModel*>(&model);
  RLSF_CHECK(ensemble != nullptr);
  const int k_members = ensemble->size();
  std::vector<float> logits(static_cast<std::size_t>(rows));
  for (int k = 0; k < k_members; ++k) {
    ensemble->member(k).Logits(features.data(), rows, logits.data());
    for (int i = 0; i < rows; ++i) {
      p_safe[static_cast<std::size_t>(i) * k_members + k] =
          static_cast<float>(cl::Sigmoid(-static_cast<double>(logits[i])));
    }
  }
}

}  // namespace

cl::SavedCostModel LoadLearntCost(const std::string& path) {
  namespace fs = std::filesystem;
  const std::string expected =
      "a cost model file (rlsf fit-cost, an RLSF run's cost_model.bin), an RLSF run folder or an "
      "RLSF checkpoint";
  if (fs::is_directory(path)) {
    const std::string file = path + "/" + kCostModelFile;
    if (!fs::exists(file))
      throw InputError("cost_model.load", path + " (no cost_model.bin)", expected);
    return cl::LoadCostModel(file);
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cost_model.load", path + " (cannot be opened)", expected);
  std::string tag;
  try {
    BinaryReader peek(in, path);
    tag = peek.String("tag", 256);
  } catch (const InputError&) {
    throw InputError("cost_model.load", path, expected);
  }
  if (tag != "rlsf-checkpoint") return cl::LoadCostModel(path);
  BinaryReader reader(in, "checkpoint " + path);
  reader.Pod<std::uint32_t>("version");
  const std::string algorithm = reader.String("algorithm");
  if (algorithm != "rlsf") {
    throw InputError("cost_model.load", path + " (a checkpoint of " + algorithm + ")", expected);
  }
  reader.Pod<std::int64_t>("iteration");
  reader.Pod<double>("wall_seconds");
  reader.ExpectTag("rlsf-loop");
  reader.String("env name");
  reader.Pod<std::int64_t>("iteration");
  const auto columns = reader.Pod<std::uint64_t>("metrics columns");
  if (columns > 4096) reader.Corrupt("metrics columns", std::to_string(columns));
  for (std::uint64_t i = 0; i < columns; ++i) reader.String("metrics column");
  reader.Vector<double>("metrics values", 4096);
  return cl::ReadCostModelSection(in, "checkpoint " + path);
}

RlsfLoop::RlsfLoop(const RlsfTrainConfig& config)
    : config_(Checked(config)),
      runner_(config.env.name, config.env.num_envs, config.env.steps_per_env, config.seed,
              config.threads, config.agent),
      cost_(InitialCost(config, runner_.spec())),
      dimension_(cost_.model->input_dim()),
      buffers_(dimension_, {config.buffer.safe_capacity_rows, config.buffer.unsafe_capacity_rows}),
      planner_(Schedule(config, runner_.spec()), Budget(config), config.feedback.segment_length) {
  const FeedbackConfig& fb = config_.feedback;
  if (config_.classifier.loss == "mle") segments_.emplace(dimension_);
  cl::SelectorOptions selector;
  selector.kind = config_.queries.selector;
  selector.novelty.hash_bits = config_.queries.hash_bits;
  selector.novelty.min_unseen_states = config_.queries.min_unseen_states;
  selector.novelty.clip = config_.queries.hash_clip;
  selector.max_per_iteration = config_.queries.max_per_iteration;
  selector.ensemble_size = config_.cost_model.ensemble_size;
  selector_ = cl::MakeSelector(
      selector, dimension_, config_.seed,
      [this](std::span<const float> features, int rows, std::span<float> p_safe) {
        const cl::CostPrediction p =
            cl::Predict(*cost_.model, features.first(static_cast<std::size_t>(rows) * dimension_));
        std::copy(p.p_safe.begin(), p.p_safe.end(), p_safe.begin());
      },
      [this](std::span<const float> features, int rows, std::span<float> p_safe) {
        MemberProbabilities(*cost_.model, features, rows, p_safe);
      });
  if (fb.evaluator == "oracle") {
    evaluator_ =
        std::make_unique<cl::OracleEvaluator>(cl::OracleOptions{fb.segment_cost_threshold});
  } else if (fb.evaluator == "noisy_oracle") {
    cl::NoisyOracleOptions noisy{fb.segment_cost_threshold, fb.false_positive_rate,
                                 fb.false_negative_rate};
    noisy.Validate();
    evaluator_ = std::make_unique<cl::NoisyOracleEvaluator>(noisy, Rng(config_.seed, "evaluator"));
  } else if (fb.evaluator == "replay") {
    evaluator_ = std::make_unique<cl::ReplayEvaluator>(fb.replay_file);
  } else {
    cl::FileEvaluatorOptions file;
    file.mode =
        fb.evaluator == "prompt" ? cl::FileEvaluatorMode::kPrompt : cl::FileEvaluatorMode::kFile;
    file.query_path = "queries.csv";  // set per iteration in the run folder
    evaluator_ = std::make_unique<cl::FileEvaluator>(file, std::cin, std::cerr);
  }
  const auto n = static_cast<std::size_t>(runner_.num_envs());
  open_.assign(n, cl::Trajectory{dimension_, {}, {}});
  const auto rows = n * static_cast<std::size_t>(config_.env.steps_per_env);
  rollout_features_.assign(rows * static_cast<std::size_t>(dimension_), 0.0f);
  rollout_true_costs_.assign(rows, 0.0);
}

RlsfLoop::~RlsfLoop() = default;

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
      finished_.push_back(std::move(open));
      open = cl::Trajectory{dimension_, {}, {}};
    }
  }
}

void RlsfLoop::AskForFeedback(std::int64_t first_trajectory_id) {
  const std::int64_t charged_before = planner_.accountant().charged();
  if (const auto* novelty = dynamic_cast<const cl::NoveltySelector*>(selector_.get())) {
    for (const cl::Trajectory& t : finished_) novel_trajectories_ += novelty->tracker().IsNovel(t);
  }
  const std::vector<int> picks =
      planner_.Select(*selector_, static_cast<int>(record_.iteration), finished_);
  const std::vector<cl::SegmentQuery> queries = cl::MakeSegmentQueries(
      finished_, picks, config_.feedback.segment_length, next_segment_id_, first_trajectory_id);
  if (!queries.empty()) {
    if (auto* file = dynamic_cast<cl::FileEvaluator*>(evaluator_.get());
        file != nullptr && file->options().mode == cl::FileEvaluatorMode::kFile) {
      if (run_path_.empty()) {
        throw InputError("feedback.evaluator", "file",
                         "a run folder (rlsf train --out) to write "
                         "the queries to");
      }
      std::filesystem::create_directories(run_path_ + "/feedback");
      const std::string path = run_path_ + "/feedback/record_.iteration" +
                               std::to_string(record_.iteration + 1) + "_queries.csv";
      file->set_paths(path, path);
    }
    const cl::SegmentLabels labels = evaluator_->Evaluate(queries);
    RLSF_CHECK(labels.size() == queries.size());
    buffers_.AddLabelledSegments(queries, labels);
    if (segments_) {
      for (std::size_t i = 0; i < queries.size(); ++i) {
        segments_->AddSegment(queries[i].features(), labels[i] != 0);
      }
    }
    WriteQueryRows(queries, labels);
  }
  selector_->OnQueried(finished_, picks);
  planner_.Record(finished_, picks);
  next_segment_id_ += static_cast<std::int64_t>(queries.size());
  new_queries_ = planner_.accountant().charged() - charged_before;
}

void RlsfLoop::FitClassifier() {
  if (buffers_.size() == 0) return;
  const ClassifierConfig& c = config_.classifier;
  cl::FitData data = cl::FromBlocks(dimension_, buffers_.safe_rows(), buffers_.unsafe_rows());
  if (segments_) data.segments = &*segments_;
  cl::FitOptions options = cl::ReferenceFitOptions(c.solver);
  options.loss = cl::ParseLoss(c.loss, "classifier.loss");
  options.l2 = c.l2;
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

void RlsfLoop::WriteQueryRows(std::span<const cl::SegmentQuery> queries,
                              std::span<const std::uint8_t> labels) {
  if (run_path_.empty()) return;
  std::ofstream out(run_path_ + "/queries.csv", std::ios::app);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const cl::SegmentQuery& q = queries[i];
    double cost = 0.0;
    for (const double c : q.true_costs()) cost += c;
    out << record_.iteration + 1 << ',' << q.trajectory_id << ',' << q.segment_id << ','
        << q.range.begin << ',' << q.range.end << ',' << q.length() << ','
        << static_cast<int>(labels[i]) << ',' << FormatCsvNumber(cost) << '\n';
  }
  out.flush();
  if (!out) throw InputError(run_path_ + "/queries.csv", "cannot be written", "a writable file");
}

IterationReport RlsfLoop::RunIteration() {
  Stopwatch clock;
  finished_.clear();
  runner_.Collect(CostFeed::kNone, [this](int t, std::span<const double> actions,
                                          std::span<const envs::Transition> transitions) {
    RecordStep(t, actions, transitions);
  });
  record_.last_rollout = runner_.Finished();
  RLSF_CHECK(static_cast<int>(finished_.size()) == record_.last_rollout.episodes);
  timing_ = RlsfTiming{};
  timing_.collect = clock.ElapsedSeconds();

  new_queries_ = 0;
  novel_trajectories_ = 0;
  if (!config_.frozen_cost()) {
    clock.Restart();
    AskForFeedback(next_trajectory_id_);
    timing_.feedback = clock.ElapsedSeconds();
    clock.Restart();
    if ((record_.iteration + 1) % config_.classifier.every_iterations == 0) FitClassifier();
    timing_.fit = clock.ElapsedSeconds();
  }
  next_trajectory_id_ += static_cast<std::int64_t>(finished_.size());

  // Relabel: the learner's cost is the classifier's, on every step of the rollout.
  clock.Restart();
  const bool soft = config_.cost_model.soft_cost;
  prediction_ = cl::Predict(*cost_.model, rollout_features_, cost_.threshold);
  const std::span<float> costs = runner_.buffer().mutable_costs();
  RLSF_CHECK(costs.size() == prediction_.c_hat.size());
  for (std::size_t i = 0; i < costs.size(); ++i) {
    costs[i] = soft ? 1.0f - prediction_.p_safe[i] : static_cast<float>(prediction_.c_hat[i]);
  }
  const cl::ClassificationMetrics classes = cl::Classify(prediction_.c_hat, rollout_true_costs_);
  // The finished episodes under the current classifier (their earlier steps included).
  double inferred_cost = kNaN, inferred_violation_rate = kNaN;
  if (!finished_.empty()) {
    std::vector<float> episode_features;
    for (const cl::Trajectory& t : finished_) {
      episode_features.insert(episode_features.end(), t.features.begin(), t.features.end());
    }
    const cl::CostPrediction p = cl::Predict(*cost_.model, episode_features, cost_.threshold);
    double total = 0.0, violations = 0.0;
    for (std::size_t i = 0; i < p.c_hat.size(); ++i) {
      total += soft ? 1.0 - p.p_safe[i] : p.c_hat[i];
      violations += p.c_hat[i];
    }
    inferred_cost = total / static_cast<double>(finished_.size());
    inferred_violation_rate = violations / static_cast<double>(p.c_hat.size());
  }
  timing_.relabel = clock.ElapsedSeconds();

  clock.Restart();
  const double learner_limit = config_.constraint.learner_cost_limit();
  if (before_update) before_update(runner_.buffer());
  record_.last_update = UpdatePolicy(&runner_, record_.last_rollout, inferred_cost, learner_limit);
  timing_.update = clock.ElapsedSeconds();
  ++record_.iteration;

  const RolloutStatistics& r = record_.last_rollout;
  const cl::QueryCounts& counts = planner_.accountant().counts();
  MetricsRow row =
      CoreMetrics(record_, runner_, config_.constraint.cost_limit, learner_limit, true);
  row.Add("inferred_cost", inferred_cost)
      .Add("true_cost", r.episode_cost)
      .Add("bias_estimate", inferred_cost - r.episode_cost)
      .Add("inferred_violation_rate", inferred_violation_rate)
      .Add("queries", static_cast<double>(planner_.accountant().charged()))
      .Add("queries_per_segment", static_cast<double>(counts.per_segment))
      .Add("queries_reference", static_cast<double>(counts.reference))
      .Add("trajectories_queried", static_cast<double>(counts.trajectories))
      .Add("new_queries", static_cast<double>(new_queries_))
      .Add("novel_trajectories", novel_trajectories_)
      .Add("safe_states", static_cast<double>(buffers_.safe_size()))
      .Add("unsafe_states", static_cast<double>(buffers_.unsafe_size()))
      .Add("classifier_accuracy", classes.accuracy)
      .Add("false_positive_rate", classes.false_positive_rate)
      .Add("false_negative_rate", classes.false_negative_rate)
      .Add("fit_loss", fit_loss_)
      .Add("fit_iterations", fit_iterations_);
  record_.last_row = row;
  if (!run_path_.empty()) {
    WriteFileAtomically(run_path_ + "/" + kCostModelFile, [&](std::ostream& out) {
      cl::WriteCostModelSection(cost_.features, cost_.threshold, *cost_.model, out);
    });
  }

  return MakeReport(record_, runner_, std::move(row), true);
}

void RlsfLoop::WriteCheckpoint(std::ostream& out) const {
  BinaryWriter writer(out);
  WriteLoopHeader("rlsf-loop", record_, runner_.spec(), &writer);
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
  writer.Pod<std::int64_t>(next_trajectory_id_);
  writer.Pod<std::int64_t>(next_segment_id_);
  writer.Pod<double>(fit_loss_);
  writer.Pod<std::int32_t>(fit_iterations_);
  writer.Pod<std::uint64_t>(adam_states_.size());
  for (const solvers::AdamState& s : adam_states_) WriteAdamState(s, &writer);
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
  writer.Tag("rlsf-loop-end");
}

void RlsfLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  LoopRecord header = ReadLoopHeader("rlsf-loop", runner_.spec(), &reader);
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
  planner_.accountant().set_counts(counts);
  next_trajectory_id_ = reader.Pod<std::int64_t>("next trajectory id");
  next_segment_id_ = reader.Pod<std::int64_t>("next segment id");
  fit_loss_ = reader.Pod<double>("fit loss");
  fit_iterations_ = reader.Pod<std::int32_t>("fit iterations");
  const auto adam_count = reader.Pod<std::uint64_t>("adam states");
  if (adam_count > 64) reader.Corrupt("adam states", std::to_string(adam_count));
  adam_states_.clear();
  for (std::uint64_t i = 0; i < adam_count; ++i) adam_states_.push_back(ReadAdamState(&reader));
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
      if (iteration <= record_.iteration && std::count(line.begin(), line.end(), ',') == 7) {
        kept.push_back(line);
      }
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
      .Add("learner_cost_limit", config_.constraint.learner_cost_limit())
      .Add("within_cost_limit", any && r.episode_cost <= config_.constraint.cost_limit)
      .Add("lambda", runner_.agent().lambda())
      .Add("inferred_cost", last("inferred_cost"))
      .Add("bias_estimate", last("bias_estimate"))
      .Add("queries", planner_.accountant().charged())
      .Add("queries_per_segment", counts.per_segment)
      .Add("queries_reference", counts.reference)
      .Add("trajectories_queried", counts.trajectories)
      .Add("classifier_accuracy", last("classifier_accuracy"))
      .Add("false_positive_rate", last("false_positive_rate"))
      .Add("false_negative_rate", last("false_negative_rate"))
      .Add("frozen_cost", config_.frozen_cost())
      .Add("env_steps", static_cast<std::int64_t>(runner_.total_steps()));
  return json;
}

EvaluationResult RlsfLoop::Evaluate(int episodes, bool deterministic, std::uint64_t seed) {
  return runner_.Evaluate(episodes, deterministic, seed, config_.constraint.cost_limit);
}

}  // namespace rlsf::algorithms
