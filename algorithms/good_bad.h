#pragma once
// The paper's learning baselines (RLSF_SPEC section 9; the authors' Sources/algo/sim.py): SIM,
// SIMKC and SDM, one loop with a mode (algorithms/good_bad_config.h). None learns an explicit
// cost. One iteration:
//   1 roll out the policy; every finished episode is labelled good, bad or neither by an oracle
//     from its true return R and summed true cost C (no segments, no query budget):
//       SIM, SIMKC  good: R > good threshold and C <= c_max;  bad: R < bad threshold or C > c_max
//       SDM         good: C <= c_max;                          bad: C > c_max
//     the thresholds from the returns of the episodes that finished earlier in this rollout
//     (GoodBadThresholds); its (s_t, a_t) rows go to the good or the bad buffer;
//   2 fit the (s, a) classifier l with the density-ratio loss (cost_learning/density_ratio.h) on
//     the two buffers and this rollout's best episodes (return >= mean + std), warm-started,
//     through the solver layer;
//   3 the learner's reward: clamp(r, -3, 3) + bonus_coefficient * sigmoid(l(s, a)) (SIM: the bonus
//     alone), the bonus on once the bad buffer holds start_bad_episodes episodes' steps;
//   4 PPO-Lagrangian on the true cost (SIMKC) or PPO (SIM, SDM).
// The oracle reads the true cost through envs::TrueCostAccess (RecordStep): it is an evaluator;
// SIM and SDM's learner never sees it.
//
// Metrics: the PPO-Lagrangian columns, then good_states, bad_states (buffer rows), new_good,
// new_bad (episodes labelled this iteration), best_rows (the policy's rows in the fit),
// bonus_on (0/1), mean_bonus (over the rollout's steps), fit_loss (the density-ratio loss after
// the fit, NaN without one).

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "algorithms/agent_runner.h"
#include "algorithms/good_bad_config.h"
#include "algorithms/lagrangian_steps.h"
#include "algorithms/training.h"
#include "cost_learning/buffers.h"
#include "cost_learning/cost_model.h"
#include "solvers/minimizer.h"

namespace rlsf::algorithms {

// The return thresholds of the authors' get_return_threshold and get_bad_threshold from the
// returns of the episodes that finished before, in this rollout (population std):
//   good: min_good, or with dynamic_good min(mean + 2 max(1, std), min_good) (min_good when none);
//   bad:  min(mean - max(1, std), max_bad) (0 when none).
struct GoodBadThresholds {
  double good = 0.0;
  double bad = 0.0;
};
GoodBadThresholds Thresholds(const GoodBadOptions& options,
                             std::span<const double> earlier_returns);

enum class EpisodeLabel { kNeither, kGood, kBad };
// An episode of return R and true cost C: good takes precedence over bad, as in the authors' code.
EpisodeLabel LabelEpisode(GoodBadMode mode, double episode_return, double episode_cost,
                          double cost_limit, const GoodBadThresholds& thresholds);

class GoodBadLoop : public TrainingLoop {
 public:
  explicit GoodBadLoop(const GoodBadTrainConfig& config);
  ~GoodBadLoop() override;

  std::string algorithm() const override { return config_.algorithm; }
  std::int64_t iteration() const override { return record_.iteration; }
  IterationReport RunIteration() override;
  void WriteCheckpoint(std::ostream& out) const override;
  void ReadCheckpoint(std::istream& in) override;
  JsonObject Summary() const override;
  EvaluationResult Evaluate(int episodes, bool deterministic, std::uint64_t seed) override;
  std::string NumericFault() const override {
    return NumericFaultOf(runner_, model_.get(), "the classifier");
  }

  const cost_learning::RowRing& good_rows() const { return good_; }
  const cost_learning::RowRing& bad_rows() const { return bad_; }
  cost_learning::CostModel& classifier() { return *model_; }
  policy::Agent& agent() { return runner_.agent(); }

 private:
  // An episode in progress in one slot.
  struct OpenEpisode {
    std::vector<float> rows;                 // (steps x dim): (s_t, a_t)
    std::vector<std::int64_t> rollout_rows;  // its steps' rows in this rollout's buffer
    double episode_return = 0.0;
    double episode_cost = 0.0;
  };

  void RecordStep(int t, std::span<const double> env_actions,
                  std::span<const envs::Transition> transitions);
  void EndEpisode(OpenEpisode* episode);
  void FitClassifier();
  double WriteLearnerReward();  // returns the mean bonus

  GoodBadTrainConfig config_;
  AgentRunner runner_;
  LoopRecord record_;
  int dimension_;  // obs_dim + action_dim
  std::unique_ptr<cost_learning::CostModel> model_;
  solvers::AdamState adam_state_;
  cost_learning::RowRing good_, bad_;
  std::vector<OpenEpisode> open_;
  std::vector<double> previous_observations_;  // (num_envs x obs_dim): s_t of the next step
  std::vector<float> rollout_rows_;            // (rows x dim) of this rollout, row = t * n + e
  std::vector<double> rollout_returns_;  // (rows) the return of a row's episode; NaN unfinished
  std::vector<double> returns_;          // of this rollout's finished episodes, in order
  int new_good_ = 0, new_bad_ = 0;
  std::int64_t best_rows_ = 0;
  bool bonus_on_ = false;
  double mean_bonus_ = 0.0;
  double fit_loss_ = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace rlsf::algorithms
