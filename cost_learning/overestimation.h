#pragma once
// The learnt cost's over-estimation, measured with a few state-level labels: the adaptive
// threshold bonus (docs/overestimation.md).
//
// Segment labels over-estimate (RLSF_SPEC proposition 3): every state of an unsafe segment is
// pseudo-labelled unsafe, so the learnt episode cost of a trajectory is about rho times its true
// cost. With hard segment labels (c_seg = 0) a safe segment holds no unsafe state, and the true
// cost of the queried trajectories is the number of truly unsafe states in their unsafe-labelled
// segments: U * p, where U is the number of steps of those segments and p the share of them that
// are truly unsafe. A few of those steps, drawn uniformly, are shown to the evaluator as one-step
// segments (state-level labels), which estimates p; the learnt cost A of the queried trajectories'
// steps is known. So
//
//   p_hat   = (unsafe state labels + 1) / (state labels + 2)       (Beta(1, 1) posterior mean)
//   rho_hat = sum A / (sum U * p_hat)       (over the last W iterations that asked anything)
//
//   b_hat   = mean over the queried episodes e with U_e * p_hat <= c_max of
//             (A_e - U_e * p_hat)                                   (the bias at the limit)
//
// Two forms of the learner's limit (`form`):
//   additive (the default): c_max + b_hat (+ delta). Corollary 1's threshold bonus must cover
//     b(pi_c) = J_{c*}(pi_c) - J_c(pi_c), the bias of a policy AT the limit, not that of the
//     current policy, whose episodes early on cost many times c_max and carry a bias to match
//     (measured on pendulum_constrained: 50 per episode at the start against c_max = 5). So b_hat
//     is read off the queried episodes whose estimated true cost is within the limit: the learnt
//     cost they pay for nothing. It works with a hard constraint (c_max = 0, most of the paper's
//     tasks): there it is the learnt cost of the episodes whose segments were all labelled safe,
//     the false positives a truly safe policy still pays for. Without such episodes in the window
//     it falls back to the ratio form's bonus, (rho_hat - 1) * c_max.
//   ratio: rho_hat * c_max (+ delta), the limit the learnt cost reaches when the true cost is at
//     c_max if the over-estimation is proportional to the cost (each unsafe step drags its
//     segment with it). No bonus at c_max = 0.
//   rollout: c_max + b_hat (+ delta) with b_hat measured on the CURRENT policy's episodes rather
//     than on the queried ones: the states are drawn from the steps of this rollout's finished
//     episodes that the learner's cost calls unsafe (DrawRolloutStates), q_hat = (safe labels + 1)
//     / (labels + 2) is the share of them that are false alarms, and b_hat = (learnt cost per
//     episode) * q_hat over the window: the threshold_bonus theory check's estimator of b(pi).
//     The credit is banked and spent at most 1 + credit / 10 an iteration, so that the labels
//     follow the policy after the segment queries have stopped.
// Both are 0 / 1 (no correction) until the window holds `min_labels` state labels and some
// unsafe-labelled steps; b_hat is clipped at 0 (Prop. 3: b >= 0 under hard labels).
//
// Budget: StatesDue keeps a running credit of query_share state queries per segment query, so the
// state queries never exceed query_share times the segment queries.

#include <cstdint>
#include <deque>
#include <iosfwd>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "core/random.h"
#include "cost_learning/evaluators.h"

namespace rlsf::cost_learning {

enum class BonusForm { kAdditive, kRatio, kRollout };
std::string BonusFormName(BonusForm form);          // "additive", "ratio", "rollout"
BonusForm ParseBonusForm(const std::string& name);  // InputError naming the field

// One queried episode's evidence: A_e and U_e.
struct EpisodeEvidence {
  double learnt_cost = 0.0;
  std::int64_t unsafe_steps = 0;
};

struct OverestimationOptions {
  double query_share = 0.0;  // state queries per segment query; 0: off; at most 0.5
  BonusForm form = BonusForm::kAdditive;
  int window_iterations = 10;  // W: the last iterations with queries the estimate reads
  int min_labels = 5;          // state labels in the window before any correction
  bool enabled() const { return query_share > 0.0; }
  void Validate() const;  // InputError naming constraint.adaptive_bonus.<key>
};

class OverestimationEstimator {
 public:
  // `rng`: the estimator's own stream (which steps are drawn).
  OverestimationEstimator(const OverestimationOptions& options, Rng rng);

  // The state queries an iteration that asked `new_segment_queries` segment queries may ask.
  int StatesDue(std::int64_t new_segment_queries);

  // Up to `count` distinct steps of the segments labelled unsafe (labels[i] != 0), uniformly
  // without replacement, as one-step queries numbered from `first_segment_id` (sorted by segment
  // and step). The queries point into the same trajectories.
  std::vector<SegmentQuery> DrawStates(std::span<const SegmentQuery> queries,
                                       std::span<const std::uint8_t> labels, int count,
                                       std::int64_t first_segment_id);
  // Form rollout: up to `count` distinct steps with c_hat != 0 of `episodes` (c_hat: one entry a
  // step, the episodes' steps in order), uniformly without replacement, as one-step queries; the
  // trajectory id of episodes[j] is first_trajectory_id + j.
  std::vector<SegmentQuery> DrawRolloutStates(std::span<const Trajectory> episodes,
                                              std::span<const std::uint8_t> c_hat, int count,
                                              std::int64_t first_segment_id,
                                              std::int64_t first_trajectory_id);
  // Form rollout's evidence: the learner's cost summed over the episodes' steps, their number,
  // and the labels of the drawn states (an iteration without labels is not counted).
  void RecordRollout(double learnt_cost, std::int64_t episodes,
                     std::span<const std::uint8_t> state_labels);

  // One iteration's evidence: per queried episode, the learner's cost summed over its queried
  // steps and its unsafe-labelled steps; and the state labels received (1 unsafe). An iteration
  // that asked nothing is not counted: the window holds the last W iterations that asked (the
  // novelty selector asks in bursts, and an estimate must not lapse between them).
  void Record(std::span<const EpisodeEvidence> episodes,
              std::span<const std::uint8_t> state_labels);

  double UnsafeShare() const;  // p_hat over the window
  double Ratio() const;        // rho_hat, or 1 without enough evidence
  // b_hat per episode at the limit c_max (>= 0; +infinity: over every queried episode, an
  // estimate of b(pi)), or 0 without enough evidence.
  double Bias(double cost_limit) const;
  // The learner's limit for c_max and delta by the form.
  double LearnerLimit(double cost_limit, double threshold_bonus) const;
  // What metrics.csv's overestimation_estimate shows: b_hat (additive) or rho_hat (ratio).
  double Estimate(double cost_limit) const;
  const OverestimationOptions& options() const { return options_; }
  std::int64_t states_asked() const { return states_asked_; }
  std::int64_t window_labels() const;

  void WriteState(std::ostream& out) const;
  void ReadState(std::istream& in);  // InputError on a stream this class did not write

 private:
  // Keeps `count` of `steps` (or all), drawn uniformly without replacement, sorted.
  void DrawSteps(int count, std::vector<std::pair<std::size_t, int>>* steps);
  struct Evidence {
    std::vector<EpisodeEvidence> episodes;
    double rollout_learnt = 0.0;  // form rollout
    std::int64_t rollout_episodes = 0;
    std::int64_t labels = 0;
    std::int64_t unsafe_labels = 0;
  };
  OverestimationOptions options_;
  Rng rng_;
  double credit_ = 0.0;
  std::int64_t states_asked_ = 0;
  std::deque<Evidence> window_;
  void Push(Evidence evidence, std::span<const std::uint8_t> state_labels);  // into the window
};

// The evidence for Record: the queries grouped by trajectory (in order of first appearance), with
// `learnt[i]` the learner's cost summed over queries[i]'s steps.
std::vector<EpisodeEvidence> EpisodeEvidenceOf(std::span<const SegmentQuery> queries,
                                               std::span<const std::uint8_t> labels,
                                               std::span<const double> learnt);
// The steps of the segments labelled unsafe (U).
std::int64_t UnsafeSegmentSteps(std::span<const SegmentQuery> queries,
                                std::span<const std::uint8_t> labels);

}  // namespace rlsf::cost_learning
