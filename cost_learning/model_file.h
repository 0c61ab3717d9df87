#pragma once
// A cost model on disk: what it reads of a step (FeatureSpec), its threshold tau, and the model.
// Written atomically; reading a wrong or corrupt file is an InputError naming it.

#include <memory>
#include <string>

#include "cost_learning/cost_model.h"
#include "cost_learning/feedback.h"

namespace rlsf::cost_learning {

struct SavedCostModel {
  FeatureSpec features;
  double threshold = 0.5;  // c_hat = 1[p_safe < threshold]
  std::unique_ptr<CostModel> model;
};

void SaveCostModel(const SavedCostModel& saved, const std::string& path);
SavedCostModel LoadCostModel(const std::string& path);

}  // namespace rlsf::cost_learning
