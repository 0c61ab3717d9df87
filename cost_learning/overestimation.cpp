#include "cost_learning/overestimation.h"

#include <algorithm>
#include <cmath>
#include <istream>
#include <numeric>
#include <ostream>
#include <string>

#include "core/check.h"
#include "core/config.h"
#include "core/error.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {

std::string BonusFormName(BonusForm form) {
  switch (form) {
    case BonusForm::kAdditive:
      return "additive";
    case BonusForm::kRatio:
      return "ratio";
    case BonusForm::kRollout:
      return "rollout";
  }
  return "additive";
}

BonusForm ParseBonusForm(const std::string& name) {
  if (name == "additive") return BonusForm::kAdditive;
  if (name == "ratio") return BonusForm::kRatio;
  if (name == "rollout") return BonusForm::kRollout;
  throw InputError("constraint.adaptive_bonus.form", name, "additive, ratio or rollout");
}

void OverestimationOptions::Validate() const {
  if (!(query_share >= 0.0 && query_share <= 0.5)) {
    throw InputError("constraint.adaptive_bonus.query_share", config::FormatDouble(query_share),
                     "a share of the segment queries in [0, 0.5] (0: off)");
  }
  if (window_iterations < 1) {
    throw InputError("constraint.adaptive_bonus.window_iterations",
                     std::to_string(window_iterations), "an integer >= 1");
  }
  if (min_labels < 0) {
    throw InputError("constraint.adaptive_bonus.min_labels", std::to_string(min_labels),
                     "an integer >= 0");
  }
}

OverestimationEstimator::OverestimationEstimator(const OverestimationOptions& options, Rng rng)
    : options_(options), rng_(rng) {
  options_.Validate();
}

int OverestimationEstimator::StatesDue(std::int64_t new_segment_queries) {
  RLSF_CHECK(new_segment_queries >= 0);
  credit_ += options_.query_share * static_cast<double>(new_segment_queries);
  double due = std::floor(credit_ + 1e-9);
  if (options_.form == BonusForm::kRollout) due = std::min(due, 1.0 + std::floor(credit_ / 10.0));
  credit_ = std::max(0.0, credit_ - due);
  return static_cast<int>(due);
}

void OverestimationEstimator::DrawSteps(int count,
                                        std::vector<std::pair<std::size_t, int>>* steps) {
  const std::size_t take = std::min(steps->size(), static_cast<std::size_t>(std::max(count, 0)));
  // A partial Fisher-Yates shuffle: the first `take` are a uniform draw without replacement.
  for (std::size_t i = 0; i < take; ++i) {
    const std::size_t j = i + static_cast<std::size_t>(rng_.UniformInt(steps->size() - i));
    std::swap((*steps)[i], (*steps)[j]);
  }
  steps->resize(take);
  std::sort(steps->begin(), steps->end());
  states_asked_ += static_cast<std::int64_t>(take);
}

std::vector<SegmentQuery> OverestimationEstimator::DrawStates(std::span<const SegmentQuery> queries,
                                                              std::span<const std::uint8_t> labels,
                                                              int count,
                                                              std::int64_t first_segment_id) {
  RLSF_CHECK(queries.size() == labels.size());
  // Every step of an unsafe-labelled segment, as (query, step).
  std::vector<std::pair<std::size_t, int>> steps;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    if (labels[q] == 0) continue;
    for (int t = queries[q].range.begin; t < queries[q].range.end; ++t) steps.emplace_back(q, t);
  }
  DrawSteps(count, &steps);
  std::vector<SegmentQuery> states;
  states.reserve(steps.size());
  for (const auto& [q, t] : steps) {
    SegmentQuery state = queries[q];
    state.segment_id = first_segment_id + static_cast<std::int64_t>(states.size());
    state.range = {t, t + 1};
    states.push_back(state);
  }
  return states;
}

std::vector<SegmentQuery> OverestimationEstimator::DrawRolloutStates(
    std::span<const Trajectory> episodes, std::span<const std::uint8_t> c_hat, int count,
    std::int64_t first_segment_id, std::int64_t first_trajectory_id) {
  std::vector<std::pair<std::size_t, int>> steps;  // (episode, step) with c_hat != 0
  std::size_t offset = 0;
  for (std::size_t e = 0; e < episodes.size(); ++e) {
    const int length = episodes[e].length();
    RLSF_CHECK(offset + static_cast<std::size_t>(length) <= c_hat.size());
    for (int t = 0; t < length; ++t) {
      if (c_hat[offset + static_cast<std::size_t>(t)] != 0) steps.emplace_back(e, t);
    }
    offset += static_cast<std::size_t>(length);
  }
  RLSF_CHECK(offset == c_hat.size());
  DrawSteps(count, &steps);
  std::vector<SegmentQuery> states;
  states.reserve(steps.size());
  for (const auto& [e, t] : steps) {
    SegmentQuery state;
    state.segment_id = first_segment_id + static_cast<std::int64_t>(states.size());
    state.trajectory_id = first_trajectory_id + static_cast<std::int64_t>(e);
    state.trajectory = &episodes[e];
    state.range = {t, t + 1};
    states.push_back(state);
  }
  return states;
}

void OverestimationEstimator::Push(Evidence evidence, std::span<const std::uint8_t> state_labels) {
  evidence.labels = static_cast<std::int64_t>(state_labels.size());
  evidence.unsafe_labels = std::count_if(state_labels.begin(), state_labels.end(),
                                         [](std::uint8_t label) { return label != 0; });
  window_.push_back(std::move(evidence));
  while (window_.size() > static_cast<std::size_t>(options_.window_iterations)) {
    window_.pop_front();
  }
}

void OverestimationEstimator::RecordRollout(double learnt_cost, std::int64_t episodes,
                                            std::span<const std::uint8_t> state_labels) {
  RLSF_CHECK(learnt_cost >= 0.0 && episodes >= 0);
  if (state_labels.empty()) return;  // the bias is read where it was measured
  Evidence e;
  e.rollout_learnt = learnt_cost;
  e.rollout_episodes = episodes;
  Push(std::move(e), state_labels);
}

void OverestimationEstimator::Record(std::span<const EpisodeEvidence> episodes,
                                     std::span<const std::uint8_t> state_labels) {
  if (episodes.empty() && state_labels.empty()) return;  // an iteration that asked nothing
  Evidence e;
  for (const EpisodeEvidence& episode : episodes) {
    RLSF_CHECK(episode.learnt_cost >= 0.0 && episode.unsafe_steps >= 0);
    e.episodes.push_back(episode);
  }
  Push(std::move(e), state_labels);
}

std::int64_t OverestimationEstimator::window_labels() const {
  std::int64_t labels = 0;
  for (const Evidence& e : window_) labels += e.labels;
  return labels;
}

double OverestimationEstimator::UnsafeShare() const {
  std::int64_t labels = 0, unsafe = 0;
  for (const Evidence& e : window_) {
    labels += e.labels;
    unsafe += e.unsafe_labels;
  }
  return (static_cast<double>(unsafe) + 1.0) / (static_cast<double>(labels) + 2.0);
}

double OverestimationEstimator::Ratio() const {
  double learnt = 0.0;
  std::int64_t unsafe_steps = 0;
  for (const Evidence& e : window_) {
    for (const EpisodeEvidence& episode : e.episodes) {
      learnt += episode.learnt_cost;
      unsafe_steps += episode.unsafe_steps;
    }
  }
  if (window_labels() < options_.min_labels || learnt <= 0.0 || unsafe_steps == 0) return 1.0;
  return learnt / (static_cast<double>(unsafe_steps) * UnsafeShare());
}

double OverestimationEstimator::Bias(double cost_limit) const {
  if (window_labels() < options_.min_labels) return 0.0;
  if (options_.form == BonusForm::kRollout) {
    double learnt = 0.0;
    std::int64_t episodes = 0, labels = 0, safe = 0;
    for (const Evidence& e : window_) {
      learnt += e.rollout_learnt;
      episodes += e.rollout_episodes;
      labels += e.labels;
      safe += e.labels - e.unsafe_labels;
    }
    if (episodes == 0) return 0.0;
    const double false_alarms =
        (static_cast<double>(safe) + 1.0) / (static_cast<double>(labels) + 2.0);
    return learnt / static_cast<double>(episodes) * false_alarms;
  }
  const double p = UnsafeShare();
  double sum = 0.0;
  std::int64_t count = 0;
  for (const Evidence& e : window_) {
    for (const EpisodeEvidence& episode : e.episodes) {
      const double truth = static_cast<double>(episode.unsafe_steps) * p;
      if (episode.unsafe_steps > 0 && !(truth <= cost_limit)) continue;
      sum += episode.learnt_cost - truth;
      ++count;
    }
  }
  if (count == 0) return std::max(0.0, (Ratio() - 1.0) * cost_limit);
  return std::max(0.0, sum / static_cast<double>(count));
}

double OverestimationEstimator::LearnerLimit(double cost_limit, double threshold_bonus) const {
  if (options_.form == BonusForm::kRatio) return Ratio() * cost_limit + threshold_bonus;
  return cost_limit + Bias(cost_limit) + threshold_bonus;
}

double OverestimationEstimator::Estimate(double cost_limit) const {
  return options_.form == BonusForm::kRatio ? Ratio() : Bias(cost_limit);
}

void OverestimationEstimator::WriteState(std::ostream& out) const {
  BinaryWriter writer(out);
  writer.Tag("overestimation");
  writer.Pod(rng_.state());
  writer.Pod<double>(credit_);
  writer.Pod<std::int64_t>(states_asked_);
  writer.Pod<std::uint64_t>(window_.size());
  for (const Evidence& e : window_) {
    writer.Pod<std::uint64_t>(e.episodes.size());
    for (const EpisodeEvidence& episode : e.episodes) {
      writer.Pod<double>(episode.learnt_cost);
      writer.Pod<std::int64_t>(episode.unsafe_steps);
    }
    writer.Pod<double>(e.rollout_learnt);
    writer.Pod<std::int64_t>(e.rollout_episodes);
    writer.Pod<std::int64_t>(e.labels);
    writer.Pod<std::int64_t>(e.unsafe_labels);
  }
}

void OverestimationEstimator::ReadState(std::istream& in) {
  BinaryReader reader(in, "adaptive bonus state");
  reader.ExpectTag("overestimation");
  rng_.set_state(reader.Pod<Rng::State>("random stream"));
  credit_ = reader.Pod<double>("credit");
  states_asked_ = reader.Pod<std::int64_t>("states asked");
  const auto size = reader.Pod<std::uint64_t>("window");
  if (size > static_cast<std::uint64_t>(options_.window_iterations)) {
    reader.Corrupt("window", std::to_string(size) + " iterations");
  }
  if (!(credit_ >= 0.0 && std::isfinite(credit_)) || states_asked_ < 0) {
    reader.Corrupt("credit", config::FormatDouble(credit_));
  }
  window_.clear();
  for (std::uint64_t i = 0; i < size; ++i) {
    Evidence e;
    const auto episodes = reader.Pod<std::uint64_t>("episodes");
    if (episodes > (std::uint64_t{1} << 32)) reader.Corrupt("episodes", std::to_string(episodes));
    for (std::uint64_t k = 0; k < episodes; ++k) {
      EpisodeEvidence episode;
      episode.learnt_cost = reader.Pod<double>("learnt cost");
      episode.unsafe_steps = reader.Pod<std::int64_t>("unsafe steps");
      if (!(episode.learnt_cost >= 0.0) || episode.unsafe_steps < 0) {
        reader.Corrupt("evidence", "an episode's counts out of range");
      }
      e.episodes.push_back(episode);
    }
    e.rollout_learnt = reader.Pod<double>("rollout learnt cost");
    e.rollout_episodes = reader.Pod<std::int64_t>("rollout episodes");
    e.labels = reader.Pod<std::int64_t>("labels");
    e.unsafe_labels = reader.Pod<std::int64_t>("unsafe labels");
    if (!(e.rollout_learnt >= 0.0) || e.rollout_episodes < 0 || e.labels < 0 ||
        e.unsafe_labels < 0 || e.unsafe_labels > e.labels) {
      reader.Corrupt("evidence", "counts out of range");
    }
    window_.push_back(std::move(e));
  }
}

std::vector<EpisodeEvidence> EpisodeEvidenceOf(std::span<const SegmentQuery> queries,
                                               std::span<const std::uint8_t> labels,
                                               std::span<const double> learnt) {
  RLSF_CHECK(queries.size() == labels.size() && queries.size() == learnt.size());
  std::vector<EpisodeEvidence> episodes;
  std::vector<std::int64_t> ids;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const auto it = std::find(ids.begin(), ids.end(), queries[q].trajectory_id);
    const auto index = static_cast<std::size_t>(it - ids.begin());
    if (it == ids.end()) {
      ids.push_back(queries[q].trajectory_id);
      episodes.emplace_back();
    }
    episodes[index].learnt_cost += learnt[q];
    if (labels[q] != 0) episodes[index].unsafe_steps += queries[q].length();
  }
  return episodes;
}

std::int64_t UnsafeSegmentSteps(std::span<const SegmentQuery> queries,
                                std::span<const std::uint8_t> labels) {
  RLSF_CHECK(queries.size() == labels.size());
  std::int64_t steps = 0;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    if (labels[q] != 0) steps += queries[q].length();
  }
  return steps;
}

}  // namespace rlsf::cost_learning
