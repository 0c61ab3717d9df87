#include "cost_learning/model_file.h"

#include <fstream>

#include "core/error.h"
#include "core/io.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {
namespace {
constexpr const char* kFormat = "rlsf-cost-model-1";
}  // namespace

void WriteCostModelSection(const FeatureSpec& features, double threshold, const CostModel& model,
                           std::ostream& out) {
  BinaryWriter writer(out);
  writer.Tag(kFormat);
  writer.Pod<double>(threshold);
  writer.Pod<std::uint8_t>(features.include_action ? 1 : 0);
  writer.Vector(features.indices);
  model.Write(out);
}

SavedCostModel ReadCostModelSection(std::istream& in, const std::string& what) {
  BinaryReader reader(in, what);
  try {
    reader.ExpectTag(kFormat);
  } catch (const InputError&) {
    throw InputError(what, "not a cost model", std::string("a section starting with ") + kFormat);
  }
  SavedCostModel saved;
  saved.threshold = reader.Pod<double>("threshold");
  if (!(saved.threshold > 0.0 && saved.threshold < 1.0)) {
    reader.Corrupt("threshold", std::to_string(saved.threshold));
  }
  saved.features.include_action = reader.Pod<std::uint8_t>("include_action") != 0;
  saved.features.indices = reader.Vector<int>("feature indices", 1 << 20);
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
