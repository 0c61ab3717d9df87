#pragma once
// The states an RLSF run's policy visits on fresh episodes of a task in a plane, with what its
// learnt cost and the true cost say of each: the data of `rlsf cost-map` (render/cost_map.h draws
// it). The true cost is read here as a metric (envs::TrueCostAccess).

#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/rlsf.h"
#include "cost_learning/fitter.h"
#include "envs/top_down.h"

namespace rlsf::algorithms {

struct LearntCostVisits {
  envs::TopDownScene layout;  // the first episode's start
  std::vector<double> x, y;   // (visits) the robot's position after each step
  std::vector<std::uint8_t> truly_unsafe, learnt_unsafe;  // (visits) true cost > 0; c_hat = 1
  cost_learning::ClassificationMetrics metrics;           // c_hat against the true cost
};

// `episodes` episodes (reset from seed `seed`'s "cost_map" stream) acted on by the run's policy
// (`policy` stochastic or deterministic, its normaliser frozen) or uniformly at random
// ("random", stream "cost_map_policy"). InputError for a task without a top-down view.
LearntCostVisits VisitWithLearntCost(RlsfLoop* loop, int episodes, const std::string& policy,
                                     std::uint64_t seed);

}  // namespace rlsf::algorithms
