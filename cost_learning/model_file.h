#pragma once
// A cost model on disk: what it reads of a step (FeatureSpec), its threshold tau, and the model.
// Written atomically; reading a wrong or corrupt file is an InputError naming it.

#include <iosfwd>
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

// A model file (format 3): a header, the section below, and a checksum over the whole; a flipped
// byte anywhere or a truncated file is an InputError naming it. Files of before (a bare section,
// no checksum) still load.
void SaveCostModel(const SavedCostModel& saved, const std::string& path);
void WriteCostModelFile(const FeatureSpec& features, double threshold, const CostModel& model,
                        const std::string& path);
SavedCostModel LoadCostModel(const std::string& path);
// The file's section (WriteCostModelSection's bytes) once its checksum is verified.
std::string ReadCostModelFileSection(const std::string& path);

// The same content as a section of another stream (RLSF checkpoints hold one, so that a cost model
// can be loaded from a checkpoint as is). `what` names the stream in errors.
void WriteCostModelSection(const FeatureSpec& features, double threshold, const CostModel& model,
                           std::ostream& out);
SavedCostModel ReadCostModelSection(std::istream& in, const std::string& what);

}  // namespace rlsf::cost_learning
