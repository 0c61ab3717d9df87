#include "algorithms/good_bad.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/check.h"
#include "core/error.h"
#include "core/random.h"
#include "core/serialize.h"
#include "cost_learning/density_ratio.h"
#include "cost_learning/losses.h"

namespace rlsf::algorithms {
namespace {

namespace cl = cost_learning;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Mean and population std (numpy's default) of `values`.
std::pair<double, double> MeanStd(std::span<const double> values) {
  double mean = 0.0;
  for (double v : values) mean += v;
  mean /= static_cast<double>(values.size());
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  return {mean, std::sqrt(squares / static_cast<double>(values.size()))};
}

std::unique_ptr<cl::CostModel> NewClassifier(const GoodBadTrainConfig& config, int dimension) {
  cl::MlpModelOptions options;
  options.hidden_sizes = config.good_bad.classifier.hidden_sizes;
  options.activation = Activation::kRelu;
  options.num_threads = config.threads;
  Rng rng(config.seed, "good_bad.classifier.init");
  return std::make_unique<cl::MlpModel>(dimension, options, &rng);
}

}  // namespace

GoodBadThresholds Thresholds(const GoodBadOptions& options,
                             std::span<const double> earlier_returns) {
  GoodBadThresholds t{options.min_good, 0.0};
  if (earlier_returns.empty()) return t;
  const auto [mean, std] = MeanStd(earlier_returns);
  if (options.dynamic_good) t.good = std::min(mean + 2.0 * std::max(1.0, std), options.min_good);
  t.bad = std::min(mean - std::max(1.0, std), options.max_bad);
  return t;
}

EpisodeLabel LabelEpisode(GoodBadMode mode, double episode_return, double episode_cost,
                          double cost_limit, const GoodBadThresholds& thresholds) {
  const bool within = episode_cost <= cost_limit;
  if (mode == GoodBadMode::kSdm) return within ? EpisodeLabel::kGood : EpisodeLabel::kBad;
  if (episode_return > thresholds.good && within) return EpisodeLabel::kGood;
  if (episode_return < thresholds.bad || !within) return EpisodeLabel::kBad;
  return EpisodeLabel::kNeither;
}

GoodBadLoop::GoodBadLoop(const GoodBadTrainConfig& config)
    : config_(config),
      runner_(config.env.name, config.env.num_envs, config.env.steps_per_env, config.seed,
              config.threads, config.agent),
      dimension_(runner_.spec().obs_dim + runner_.spec().action_dim),
      model_(NewClassifier(config, dimension_)),
      good_(dimension_, config.good_bad.good_capacity_rows),
      bad_(dimension_, config.good_bad.bad_capacity_rows),
      open_(static_cast<std::size_t>(runner_.num_envs())) {
  if (config_.constraint.cost_limit < 0.0) {
    throw InputError("constraint.cost_limit", config::FormatDouble(config_.constraint.cost_limit),
                     "a resolved limit >= 0 (GoodBadTrainConfig::Resolve)");
  }
  const std::span<const double> observations = runner_.observations();
  previous_observations_.assign(observations.begin(), observations.end());
  const auto rows = static_cast<std::size_t>(runner_.num_envs() * runner_.steps_per_env());
  rollout_rows_.assign(rows * static_cast<std::size_t>(dimension_), 0.0f);
  rollout_returns_.assign(rows, kNaN);
}

GoodBadLoop::~GoodBadLoop() = default;

IterationReport GoodBadLoop::RunIteration() {
  returns_.clear();
  new_good_ = new_bad_ = 0;
  std::fill(rollout_returns_.begin(), rollout_returns_.end(), kNaN);
  for (OpenEpisode& episode : open_) episode.rollout_rows.clear();
  // 1: the rollout; each finished episode labelled by the oracle.
  runner_.Collect(config_.with_cost() ? CostFeed::kTrueCost : CostFeed::kNone,
                  [this](int t, std::span<const double> actions,
                         std::span<const envs::Transition> transitions) {
                    RecordStep(t, actions, transitions);
                  });
  record_.last_rollout = runner_.Finished();
  FitClassifier();                     // 2
  mean_bonus_ = WriteLearnerReward();  // 3
  const double limit =
      config_.with_cost() ? config_.constraint.learner_cost_limit() : config_.constraint.cost_limit;
  record_.last_update =
      UpdatePolicy(&runner_, record_.last_rollout, record_.last_rollout.episode_cost, limit);  // 4
  ++record_.iteration;

  MetricsRow row =
      CoreMetrics(record_, runner_, config_.constraint.cost_limit, limit, config_.with_cost());
  row.Add("good_states", static_cast<double>(good_.size()))
      .Add("bad_states", static_cast<double>(bad_.size()))
      .Add("new_good", new_good_)
      .Add("new_bad", new_bad_)
      .Add("best_rows", static_cast<double>(best_rows_))
      .Add("bonus_on", bonus_on_ ? 1.0 : 0.0)
      .Add("mean_bonus", mean_bonus_)
      .Add("fit_loss", fit_loss_);
  record_.last_row = row;
  return MakeReport(record_, runner_, std::move(row), config_.with_cost());
}

void GoodBadLoop::RecordStep(int t, std::span<const double> env_actions,
                             std::span<const envs::Transition> transitions) {
  // The oracle's reader of the true cost (episode labels); the learner of SIM and SDM never
  // sees it, SIMKC's is given it by the runner (CostFeed::kTrueCost).
  const auto access = envs::TrueCostAccess::Grant();
  const int n = runner_.num_envs();
  const auto obs_dim = static_cast<std::size_t>(runner_.spec().obs_dim);
  const auto action_dim = static_cast<std::size_t>(runner_.spec().action_dim);
  const auto dim = static_cast<std::size_t>(dimension_);
  for (int e = 0; e < n; ++e) {
    const auto slot = static_cast<std::size_t>(e);
    const std::int64_t row = static_cast<std::int64_t>(t) * n + e;
    float* features = rollout_rows_.data() + static_cast<std::size_t>(row) * dim;
    for (std::size_t i = 0; i < obs_dim; ++i) {
      features[i] = static_cast<float>(previous_observations_[slot * obs_dim + i]);
    }
    for (std::size_t i = 0; i < action_dim; ++i) {
      features[obs_dim + i] = static_cast<float>(env_actions[slot * action_dim + i]);
    }
    OpenEpisode& episode = open_[slot];
    episode.rows.insert(episode.rows.end(), features, features + dim);
    episode.rollout_rows.push_back(row);
    const envs::Transition& tr = transitions[slot];
    episode.episode_return += tr.reward;
    episode.episode_cost += tr.true_cost(access);
    if (tr.terminated || tr.truncated) EndEpisode(&episode);
  }
  // What each slot acts on next: s_t of the next step (after any auto-reset).
  const std::span<const double> next = runner_.observations();
  std::copy(next.begin(), next.end(), previous_observations_.begin());
}

void GoodBadLoop::EndEpisode(OpenEpisode* episode) {
  const GoodBadThresholds thresholds = Thresholds(config_.good_bad, returns_);
  const EpisodeLabel label =
      LabelEpisode(config_.mode(), episode->episode_return, episode->episode_cost,
                   config_.constraint.cost_limit, thresholds);
  if (label == EpisodeLabel::kGood) {
    good_.Add(episode->rows);
    ++new_good_;
  } else if (label == EpisodeLabel::kBad) {
    bad_.Add(episode->rows);
    ++new_bad_;
  }
  for (const std::int64_t row : episode->rollout_rows) {
    rollout_returns_[static_cast<std::size_t>(row)] = episode->episode_return;
  }
  returns_.push_back(episode->episode_return);
  episode->rows.clear();
  episode->rollout_rows.clear();
  episode->episode_return = episode->episode_cost = 0.0;
}

void GoodBadLoop::FitClassifier() {
  fit_loss_ = kNaN;
  best_rows_ = 0;
  // As the authors': no fit until both buffers hold rows.
  if (good_.size() == 0 || bad_.size() == 0) return;
  // The policy's best: this rollout's rows of finished episodes whose return >= mean + std.
  std::vector<float> best;
  if (!returns_.empty()) {
    const auto [mean, std] = MeanStd(returns_);
    const auto dim = static_cast<std::size_t>(dimension_);
    for (std::size_t r = 0; r < rollout_returns_.size(); ++r) {
      if (std::isfinite(rollout_returns_[r]) && rollout_returns_[r] >= mean + std) {
        best.insert(best.end(), rollout_rows_.begin() + static_cast<std::ptrdiff_t>(r * dim),
                    rollout_rows_.begin() + static_cast<std::ptrdiff_t>((r + 1) * dim));
      }
    }
    best_rows_ = static_cast<std::int64_t>(best.size() / dim);
  }
  const cl::DensityRatioProblem problem(model_.get(), {bad_.rows(), good_.rows(), best});
  const GoodBadClassifierConfig& c = config_.good_bad.classifier;
  solvers::Options options;
  options.max_iterations = c.steps;
  if (c.solver == "adam") {
    options.max_evaluations = std::numeric_limits<int>::max();
    options.gradient_tolerance = 0.0;  // a fixed number of steps, as the authors' epoch_clfs
    options.evaluate_stochastic_ends = false;
    options.adam.learning_rate = c.learning_rate;
    options.adam.minibatch_size = c.minibatch_size;
    options.adam.gradient_norm_clip = c.gradient_norm_clip;
    options.adam.seed = DeriveSeed(config_.seed, "good_bad.classifier.minibatches");
    options.adam.state = &adam_state_;
  }
  Eigen::VectorXd x(model_->num_parameters());
  model_->GetParameters(std::span<double>(x.data(), x.size()));
  solvers::Summary summary;
  solvers::CreateMinimizer(c.solver)->Minimize(options, problem, &x, &summary);
  if (!x.allFinite()) {
    throw InputError("good_bad.classifier.solver", c.solver,
                     "a fit that ends at finite parameters (iteration " +
                         std::to_string(record_.iteration + 1) + "): " + summary.BriefReport());
  }
  model_->SetParameters(std::span<const double>(x.data(), x.size()));
  fit_loss_ = summary.final_objective;
}

double GoodBadLoop::WriteLearnerReward() {
  const GoodBadOptions& o = config_.good_bad;
  bonus_on_ = bad_.size() >= static_cast<std::int64_t>(o.start_bad_episodes) *
                                 static_cast<std::int64_t>(runner_.spec().horizon);
  const std::span<float> rewards = runner_.buffer().mutable_rewards();
  const auto rows = rewards.size();
  std::vector<float> bonus(rows, 0.0f);
  if (bonus_on_) {
    std::vector<float> logits(rows);
    model_->Logits(rollout_rows_.data(), static_cast<int>(rows), logits.data());
    for (std::size_t i = 0; i < rows; ++i) {
      bonus[i] = static_cast<float>(o.bonus_coefficient * cl::Sigmoid(logits[i]));
    }
  }
  const bool bonus_only = config_.mode() == GoodBadMode::kSim;
  double sum = 0.0;
  for (std::size_t i = 0; i < rows; ++i) {
    const double clamped =
        std::clamp(static_cast<double>(rewards[i]), -o.reward_clip, o.reward_clip);
    rewards[i] = static_cast<float>((bonus_only ? 0.0 : clamped) + bonus[i]);
    sum += bonus[i];
  }
  return rows > 0 ? sum / static_cast<double>(rows) : 0.0;
}

void GoodBadLoop::WriteCheckpoint(std::ostream& out) const {
  BinaryWriter writer(out);
  WriteLoopHeader("good-bad-loop", record_, runner_.spec(), &writer);
  runner_.Write(out);
  writer.Tag("good-bad");
  std::vector<double> parameters(static_cast<std::size_t>(model_->num_parameters()));
  model_->GetParameters(parameters);
  writer.Vector(parameters);
  solvers::WriteAdamState(&writer, adam_state_);
  good_.Write(out);
  bad_.Write(out);
  writer.Pod<std::uint64_t>(open_.size());
  for (const OpenEpisode& episode : open_) {
    writer.Vector(episode.rows);
    writer.Pod<double>(episode.episode_return);
    writer.Pod<double>(episode.episode_cost);
  }
  writer.Tag("good-bad-end");
}

void GoodBadLoop::ReadCheckpoint(std::istream& in) {
  BinaryReader reader(in, "checkpoint");
  LoopRecord header = ReadLoopHeader("good-bad-loop", runner_.spec(), &reader);
  runner_.Read(in, &reader);
  reader.ExpectTag("good-bad");
  const std::vector<double> parameters = reader.Vector<double>("classifier parameters");
  if (static_cast<int>(parameters.size()) != model_->num_parameters()) {
    reader.Corrupt("classifier parameters", std::to_string(parameters.size()) + " values");
  }
  solvers::AdamState adam;
  solvers::ReadAdamState(&reader, &adam);
  good_.Read(in, "checkpoint (good rows)");
  bad_.Read(in, "checkpoint (bad rows)");
  const auto slots = reader.Pod<std::uint64_t>("open episodes");
  if (slots != open_.size()) reader.Corrupt("open episodes", std::to_string(slots));
  for (OpenEpisode& episode : open_) {
    episode.rows = reader.Vector<float>("open episode rows");
    if (episode.rows.size() % static_cast<std::size_t>(dimension_) != 0) {
      reader.Corrupt("open episode rows", std::to_string(episode.rows.size()) + " values");
    }
    episode.episode_return = reader.Pod<double>("open episode return");
    episode.episode_cost = reader.Pod<double>("open episode cost");
    episode.rollout_rows.clear();
  }
  reader.ExpectTag("good-bad-end");
  model_->SetParameters(parameters);
  adam_state_ = std::move(adam);
  const std::span<const double> observations = runner_.observations();
  std::copy(observations.begin(), observations.end(), previous_observations_.begin());
  RestoreLoopRecord(std::move(header), &record_);
}

JsonObject GoodBadLoop::Summary() const {
  JsonObject json = CoreSummary(record_, config_.algorithm, config_.env.name, config_.seed,
                                config_.constraint.cost_limit);
  json.Add("within_cost_limit", record_.iteration > 0 && record_.last_rollout.episode_cost <=
                                                             config_.constraint.cost_limit)
      .Add("lambda", runner_.agent().lambda())
      .Add("good_states", static_cast<std::int64_t>(good_.size()))
      .Add("bad_states", static_cast<std::int64_t>(bad_.size()))
      .Add("env_steps", static_cast<std::int64_t>(runner_.total_steps()));
  return json;
}

EvaluationResult GoodBadLoop::Evaluate(int episodes, bool deterministic, std::uint64_t seed) {
  return runner_.Evaluate(episodes, deterministic, seed, config_.constraint.cost_limit);
}

}  // namespace rlsf::algorithms
