#pragma once
// Helpers of the algorithms tests: load a config file of configs/ (with overrides), run it in a
// fresh run folder, read the files back.

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "core/config.h"
#include "core/run_dir.h"

namespace rlsf::algorithms::test_util {

inline std::string ConfigPath(const std::string& name) {
  return std::string(RLSF_SOURCE_DIR) + "/configs/" + name;
}

// A fresh (removed) folder under the test temporary directory.
inline std::string FreshFolder(const std::string& name) {
  const std::string path = std::filesystem::temp_directory_path().string() + "/rlsf_alg_test_" +
                           name + "_" + std::to_string(::getpid());
  std::filesystem::remove_all(path);
  return path;
}

inline ConfiguredTrainer Configure(const std::string& config_file,
                                   const std::vector<std::string>& overrides = {}) {
  config::Source source;
  if (!config_file.empty()) source.AddYamlFile(config_file);
  for (const std::string& o : overrides) source.AddOverride(o);
  return ConfigureTrainer(source);
}

// What `rlsf train --config FILE --set ... --out DIR` does, without the signal handler.
inline SessionResult TrainInto(const std::string& dir, const ConfiguredTrainer& trainer,
                               bool resume = false, IterationCallback callback = nullptr) {
  std::unique_ptr<TrainingLoop> loop = trainer.trainer->MakeLoop();
  const RunDirectory run_dir =
      resume ? RunDirectory::OpenExisting(dir) : RunDirectory::CreateNew(dir);
  run_dir.WriteConfig(trainer.ResolvedYaml());
  SessionOptions options;
  options.run = trainer.trainer->run();
  options.run.progress = ProgressMode::kOff;
  options.resume = resume;
  options.callback = std::move(callback);
  return RunTrainingSession(loop.get(), run_dir, options);
}

// metrics.csv as columns of text cells (exact: the file's own digits).
inline std::map<std::string, std::vector<std::string>> ReadMetrics(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::vector<std::string> header;
  std::map<std::string, std::vector<std::string>> columns;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (first) {
      header = cells;
      first = false;
      continue;
    }
    for (std::size_t i = 0; i < cells.size() && i < header.size(); ++i) {
      columns[header[i]].push_back(cells[i]);
    }
  }
  return columns;
}

inline std::vector<double> Numbers(const std::vector<std::string>& cells) {
  std::vector<double> values;
  for (const std::string& c : cells) values.push_back(std::stod(c));
  return values;
}

}  // namespace rlsf::algorithms::test_util
