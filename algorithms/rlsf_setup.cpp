#include "algorithms/rlsf.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"
#include "core/serialize.h"

namespace rlsf::algorithms {
namespace {

namespace cl = cost_learning;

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
  s.kind = config.queries.schedule;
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
  b.unit = config.queries.budget_unit;
  b.convention = config.feedback.query_convention;
  return b;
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
    const std::string file = path + "/" + RlsfLoop::kCostModelFile;
    if (!fs::exists(file))
      throw InputError("cost_model.load", path + " (no cost_model.bin)", expected);
    return cl::LoadCostModel(file);
  }
  std::string tag;
  {
    std::ifstream peek_file(path, std::ios::binary);
    if (!peek_file) throw InputError("cost_model.load", path + " (cannot be opened)", expected);
    try {
      BinaryReader peek(peek_file, path);
      tag = peek.String("tag", 256);
    } catch (const InputError&) {
      throw InputError("cost_model.load", path, expected);
    }
  }
  if (tag != "rlsf-checkpoint") return cl::LoadCostModel(path);
  std::istringstream in(ReadCheckpointBytes(path));  // its checksum verified
  BinaryReader reader(in, "checkpoint " + path);
  reader.ExpectTag("rlsf-checkpoint");
  reader.Pod<std::uint32_t>("version");
  const std::string algorithm = reader.String("algorithm");
  if (algorithm != "rlsf") {
    throw InputError("cost_model.load", path + " (a checkpoint of " + algorithm + ")", expected);
  }
  reader.Pod<std::int64_t>("iteration");
  reader.Pod<double>("wall_seconds");
  // Every version of the loop's section starts with the header and the cost model.
  const std::string section = reader.String("tag", 256);
  if (section != RlsfLoop::kCheckpointTag && section != "rlsf-loop-2" && section != "rlsf-loop") {
    throw InputError("checkpoint " + path, "section '" + section + "'",
                     std::string("section '") + RlsfLoop::kCheckpointTag + "'");
  }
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
  if (config_.classifier.loss == cl::LossKind::kSegmentLikelihood ||
      config_.classifier.collapse_guard > 0.0 || config_.classifier.report_gradient_norms) {
    // The exact likelihood's segments (the guard may switch to it; the gradient norms read it).
    segments_.emplace(dimension_);
  }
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
    cl::FileEvaluator::WaitForLabels wait;
    if (fb.evaluator == "web") {
      if (!GetWebWaitFactory()) {
        throw InputError("feedback.evaluator", "web",
                         "one this program can serve: the labelling page comes with rlsf train "
                         "built with cpp-httplib (RLSF_WITH_WEB); here use file or prompt");
      }
      wait = GetWebWaitFactory()(WebFeedbackOptions{fb.web_host, fb.web_port, fb.web_token});
    }
    evaluator_ = std::make_unique<cl::FileEvaluator>(file, std::cin, std::cerr, std::move(wait));
    // A person labels these files: what redraws each segment goes beside them.
    keep_replays_ = file.mode == cl::FileEvaluatorMode::kFile;
    runner_.set_keep_replays(keep_replays_);
  }
  if (config_.constraint.adaptive_bonus.enabled() && !config_.frozen_cost()) {
    overestimation_.emplace(config_.constraint.adaptive_bonus, Rng(config_.seed, "adaptive_bonus"));
  }
  const auto n = static_cast<std::size_t>(runner_.num_envs());
  open_.assign(n, cl::Trajectory{dimension_, {}, {}});
  const auto rows = n * static_cast<std::size_t>(config_.env.steps_per_env);
  rollout_features_.assign(rows * static_cast<std::size_t>(dimension_), 0.0f);
  rollout_true_costs_.assign(rows, 0.0);
}

RlsfLoop::~RlsfLoop() = default;

}  // namespace rlsf::algorithms
