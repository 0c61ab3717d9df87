#include "envs/environment.h"

namespace rlsf::envs {

std::vector<int> ObservationIndices(const Spec& spec, const std::vector<std::string>& names,
                                    const std::string& field) {
  std::vector<int> indices;
  const auto add = [&](const ObservationPart& part) {
    for (int i = 0; i < part.size; ++i) indices.push_back(part.offset + i);
  };
  for (const std::string& name : names) {
    bool found = false;
    for (const ObservationPart& part : spec.observation_parts) {
      const bool lidar = part.name.size() > 6 && part.name.ends_with("_lidar");
      if (part.name == name || (name == "lidars" && lidar)) {
        add(part);
        found = true;
      }
    }
    if (found) continue;
    std::vector<std::string> known;
    for (const ObservationPart& part : spec.observation_parts) known.push_back(part.name);
    if (known.empty()) {
      throw InputError(field, name,
                       "a named part of the observation, but " + spec.name + " declares none");
    }
    throw InputError(field, name,
                     "one of the parts of " + spec.name + "'s observation: " + JoinNames(known) +
                         ", or lidars (every *_lidar part)");
  }
  return indices;
}

}  // namespace rlsf::envs
