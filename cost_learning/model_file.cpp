#include "cost_learning/model_file.h"

#include <fstream>
#include <iterator>
#include <sstream>

#include "core/error.h"
#include "core/io.h"
#include "core/serialize.h"

namespace rlsf::cost_learning {
namespace {
// Version 2 adds the extra features' names after the indices; version 1 files (none) still load.
constexpr const char* kFormat = "rlsf-cost-model-2";
constexpr const char* kFormatVersion1 = "rlsf-cost-model-1";
// A model file: this tag and its version, the section, then a checksum trailer
// (core/serialize.h). Files of before (a bare section) are still read, without a checksum.
constexpr const char* kFileTag = "rlsf-cost-model-file";
constexpr std::uint32_t kFileVersion = 3;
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

void WriteCostModelFile(const FeatureSpec& features, double threshold, const CostModel& model,
                        const std::string& path) {
  std::ostringstream payload;
  BinaryWriter writer(payload);
  writer.Tag(kFileTag);
  writer.Pod<std::uint32_t>(kFileVersion);
  WriteCostModelSection(features, threshold, model, payload);
  const std::string bytes = payload.str();
  WriteFileAtomically(path, [&](std::ostream& out) { out << bytes << ChecksumTrailer(bytes); });
}

void SaveCostModel(const SavedCostModel& saved, const std::string& path) {
  WriteCostModelFile(saved.features, saved.threshold, *saved.model, path);
}

std::string ReadCostModelFileSection(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot be opened", "a cost model file written by rlsf");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string what = "cost model file " + path;
  std::istringstream head(bytes);
  BinaryReader reader(head, what);
  std::string tag;
  try {
    tag = reader.String("format tag", 256);
  } catch (const InputError&) {
  }
  if (tag != kFileTag) return bytes;  // a file of before the checksum: the bare section
  const std::string payload = WithoutChecksumTrailer(
      bytes, what, "a cost model file as rlsf wrote it (this one was changed or truncated since)");
  std::istringstream section(payload);
  BinaryReader header(section, what);
  header.ExpectTag(kFileTag);
  const auto version = header.Pod<std::uint32_t>("version");
  if (version != kFileVersion) {
    header.Corrupt("version", std::to_string(version) + " (this build reads up to " +
                                  std::to_string(kFileVersion) + ")");
  }
  return payload.substr(static_cast<std::size_t>(section.tellg()));
}

SavedCostModel LoadCostModel(const std::string& path) {
  std::istringstream in(ReadCostModelFileSection(path));
  return ReadCostModelSection(in, "cost model file " + path);
}

}  // namespace rlsf::cost_learning
