#include "cost_learning/model_file.h"

#include <fstream>

#include "core/error.h"
#include "core/io.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {
namespace {
// Version 2 adds the extra features' names after the indices; version 1 files (none) still load.
constexpr const char* kFormat = "rlsf-cost-model-2";
constexpr const char* kFormatVersion1 = "rlsf-cost-model-1";
}  // namespace

void WriteCostModelSection(const FeatureSpec& features, double threshold, const CostModel& model,
                           std::ostream& out) {
  BinaryWriter writer(out);
  writer.Tag(kFormat);
  writer.Pod<double>(threshold);
  writer.Pod<std::uint8_t>(features.include_action ? 1 : 0);
  writer.Vector(features.indices);
  writer.Pod<std::uint32_t>(static_cast<std::uint32_t>(features.extra_features.size()));
  for (const std::string& name : features.extra_features) writer.String(name);
  model.Write(out);
}

SavedCostModel ReadCostModelSection(std::istream& in, const std::string& what) {
  BinaryReader reader(in, what);
  std::string tag;
  try {
    tag = reader.String("format tag", 256);
  } catch (const InputError&) {
  }
  if (tag != kFormat && tag != kFormatVersion1) {
    throw InputError(what, "not a cost model", std::string("a section starting with ") + kFormat);
  }
  SavedCostModel saved;
  saved.threshold = reader.Pod<double>("threshold");
  if (!(saved.threshold > 0.0 && saved.threshold < 1.0)) {
    reader.Corrupt("threshold", std::to_string(saved.threshold));
  }
  saved.features.include_action = reader.Pod<std::uint8_t>("include_action") != 0;
  saved.features.indices = reader.Vector<int>("feature indices", 1 << 20);
  if (tag == kFormat) {
    const auto extras = reader.Pod<std::uint32_t>("extra feature count");
    if (extras > 1024) reader.Corrupt("extra feature count", std::to_string(extras));
    for (std::uint32_t i = 0; i < extras; ++i) {
      saved.features.extra_features.push_back(reader.String("extra feature name", 256));
    }
  }
  saved.model = ReadCostModel(in);
  return saved;
}

void SaveCostModel(const SavedCostModel& saved, const std::string& path) {
  WriteFileAtomically(path, [&](std::ostream& out) {
    WriteCostModelSection(saved.features, saved.threshold, *saved.model, out);
  });
}

SavedCostModel LoadCostModel(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be opened", "a cost model file written by rlsf");
  return ReadCostModelSection(in, "cost model file " + path);
}

}  // namespace rlsf::cost_learning
