#pragma once
// A sweep file as written (experiments/sweep_spec.h describes the format): its keys read and
// checked, each error naming the file, the line and the key. BuildSpec turns it into a SweepSpec.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "experiments/sweep_spec.h"

namespace rlsf::experiments {

// The sweep file's settings; for a plain experiment file, that file is the config.
struct SweepFile {
  std::string config_path;
  std::vector<Experiment> experiments;
  std::string table = "grid";
  std::vector<GridAxis> grid;
  std::optional<int> seeds;
  std::optional<std::uint64_t> seed_base;
  std::vector<Override> overrides;
};

// Reads `path`: a sweep file (top-level `sweep:` only), or any other YAML file as the config of a
// sweep of one cell. InputError naming the file and line for unreadable YAML, an unknown key, a
// missing config, a bad experiment, grid, seed or set entry.
SweepFile LoadSweepFile(const std::string& path);

// A grid axis has a key other than seed and distinct, non-empty values (InputError naming where
// the axis was given, quoting `text`).
void CheckAxis(const GridAxis& axis, const std::string& text);

}  // namespace rlsf::experiments
