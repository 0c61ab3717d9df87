#pragma once
// The fuzz targets' bodies, one function a reader: each takes any bytes, feeds them to the reader
// and lets only rlsf::InputError (the refusal of bad input) pass; anything else escapes. The
// libFuzzer targets (*_fuzz.cpp, `make fuzz`) call them, and so does corpus_test.cpp in the
// normal build, which replays the seed corpora and every input a fuzzer once failed on
// (tests/fuzz/corpus/TARGET and tests/fuzz/regressions/TARGET) on each `make test`.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "core/config.h"
#include "cost_learning/cost_model.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/feedback.h"
#include "cost_learning/model_file.h"
#include "cost_learning/replay_file.h"
#include "notebooks_export/run_data.h"
#include "tests/fuzz/fuzz_util.h"
#include "web/label_queue.h"
#ifdef RLSF_FUZZ_LABEL_SERVER
#include "tests/fuzz/label_server_target.h"
#include "web/segment_frames.h"
#endif

namespace rlsf::fuzz {

// The config layer: a YAML document, then after a line "--set" one override a line, through the
// schema (ConfigureTrainer: the algorithm's fields parsed, range-checked and resolved).
inline void ConfigTarget(const std::uint8_t* data, std::size_t size) {
  const auto [yaml, overrides] = SplitAt(AsText(data, size), "\n--set\n");
  ExpectReadOrInputError([&, &yaml = yaml, &overrides = overrides] {
    config::Source source;
    source.AddYamlText(std::string(yaml), "fuzz.yaml");
    std::istringstream lines{std::string(overrides)};
    for (std::string line; std::getline(lines, line);) source.AddOverride(line);
    const algorithms::ConfiguredTrainer trainer = algorithms::ConfigureTrainer(source);
    (void)trainer.ResolvedYaml();
  });
}

// The feedback CSV of `rlsf collect` / `fit-cost --feedback`, and the states CSV of `predict`;
// after a line "--sum", the feedback file's checksum file (feedback.csv.sum, core/io.h).
inline void FeedbackCsvTarget(const std::uint8_t* data, std::size_t size) {
  const auto [csv, sum] = SplitAt(AsText(data, size), "\n--sum\n");
  const std::string path = WriteScratch("feedback.csv", csv);
  std::filesystem::remove(ChecksumPath(path));
  if (!sum.empty()) WriteScratch("feedback.csv.sum", sum);
  ExpectReadOrInputError([&] { (void)cost_learning::ReadFeedbackCsv(path); });
  ExpectReadOrInputError([&] { (void)cost_learning::ReadStatesCsv(path, 0); });
  ExpectReadOrInputError([&] { (void)cost_learning::ReadStatesCsv(path, 3); });
}

// The label file of the file and replay evaluators (segment_id,trajectory,begin,end,label),
// against three fixed queries.
inline void LabelFileTarget(const std::uint8_t* data, std::size_t size) {
  struct Queries {
    std::vector<cost_learning::Trajectory> trajectories;
    std::vector<cost_learning::SegmentQuery> queries;
    Queries() : trajectories(2) {
      for (auto& t : trajectories) {
        t.dimension = 2;
        t.features.assign(20, 0.5f);
        t.true_costs.assign(10, 0.0);
      }
      queries.push_back({0, 0, &trajectories[0], {0, 5}});
      queries.push_back({1, 0, &trajectories[0], {5, 10}});
      queries.push_back({2, 1, &trajectories[1], {0, 5}});
    }
  };
  static const Queries fixed;
  const std::string path = WriteScratch("labels.csv", AsText(data, size));
  ExpectReadOrInputError([&] { (void)cost_learning::ReadSegmentLabelsCsv(fixed.queries, path); });
}

// The labelling page's queue folder: a query file, then after a line "--log" labels.log, replayed
// on opening.
inline void LabelQueueTarget(const std::uint8_t* data, std::size_t size) {
  const auto [queries, log] = SplitAt(AsText(data, size), "\n--log\n");
  const std::string dir = ScratchDir() + "/queue";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteScratch("queue/iteration_1_queries.csv", queries);
  WriteScratch("queue/labels.log", log);
  ExpectReadOrInputError([&] {
    std::ostringstream warnings;
    web::LabelQueue queue(dir, &warnings);
    (void)queue.progress();
    (void)queue.snapshot();
  });
}

// Cost model files: the whole file as `rlsf fit-cost` writes it (header, checksum) and, since a
// checksum stops nearly every mutation at the door, the model's own stream behind it.
inline void ModelFileTarget(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes = AsText(data, size);
  const std::string path = WriteScratch("model.bin", bytes);
  ExpectReadOrInputError([&] { (void)cost_learning::LoadCostModel(path); });
  ExpectReadOrInputError([&] {
    std::istringstream in{std::string(bytes)};
    (void)cost_learning::ReadCostModelSection(in, "fuzz");
  });
  ExpectReadOrInputError([&] {
    std::istringstream in{std::string(bytes)};
    (void)cost_learning::ReadCostModel(in);
  });
}

// Checkpoints: the file as a resume reads it, into a PPO-Lagrangian or an RLSF loop on
// pendulum_constrained (small networks; the input's first byte picks the loop). A version-1 file
// has no checksum, so mutations reach the loops' own sections.
inline void CheckpointTarget(const std::uint8_t* data, std::size_t size) {
  const auto make = [](const std::string& algorithm) {
    config::Source source;
    source.AddYamlFile(std::string(RLSF_SOURCE_DIR) + "/configs/pendulum_constrained_" + algorithm +
                       ".yaml");
    for (const char* o : {"env.num_envs=2", "env.steps_per_env=50", "policy.hidden_sizes=[4]",
                          "critic.hidden_sizes=[4]", "threads=1"}) {
      source.AddOverride(o);
    }
    return algorithms::ConfigureTrainer(source).trainer->MakeLoop();
  };
  static const std::unique_ptr<algorithms::TrainingLoop> loops[2] = {make("ppo_lag"), make("rlsf")};
  if (size == 0) return;
  algorithms::TrainingLoop* loop = loops[data[0] % 2].get();
  const std::string path = WriteScratch("iteration_1.ckpt", AsText(data + 1, size - 1));
  ExpectReadOrInputError([&] { (void)algorithms::ReadCheckpointFile(path, loop); });
}

// A run folder as `rlsf export` reads it: metrics.csv, then after a line "--summary"
// summary.json, then after a line "--config" config.yaml.
inline void RunFolderTarget(const std::uint8_t* data, std::size_t size) {
  const auto [metrics, rest] = SplitAt(AsText(data, size), "\n--summary\n");
  const auto [summary, config] = SplitAt(rest, "\n--config\n");
  const std::string dir = ScratchDir() + "/run";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  WriteScratch("run/metrics.csv", metrics);
  if (!summary.empty()) WriteScratch("run/summary.json", summary);
  if (!config.empty()) WriteScratch("run/config.yaml", config);
  ExpectReadOrInputError([&] { (void)notebooks_export::ReadRun(dir); });
}

// A replay file (cost_learning/replay_file.h), hand-made (no checksum file) as a person might
// leave one; with the page's server built (RLSF_FUZZ_LABEL_SERVER), one that reads is then put
// beside a fixed query file (trajectory 0: steps [0, 3) and [3, 6); trajectory 1: [0, 2)) and
// the page's frames are replayed from it (web/segment_frames.h: the task it names, stepped with
// its actions).
inline void ReplayFileTarget(const std::uint8_t* data, std::size_t size) {
  const std::string dir = ScratchDir() + "/replay_queue";
  std::filesystem::create_directories(dir);
  const std::string path = WriteScratch("replay_queue/queries.replay.json", AsText(data, size));
  std::filesystem::remove(ChecksumPath(path));
  ExpectReadOrInputError([&] { (void)cost_learning::ReadReplayFile(path); });
#ifdef RLSF_FUZZ_LABEL_SERVER
  struct Queue {
    explicit Queue(const std::string& dir) {
      std::vector<cost_learning::Trajectory> trajectories(2);
      for (int i = 0; i < 2; ++i) {
        trajectories[i].dimension = 3;
        trajectories[i].features.assign(3 * (i == 0 ? 6 : 2), 0.25f);
        trajectories[i].true_costs.assign(i == 0 ? 6 : 2, 0.0);
      }
      const std::vector<int> all = {0, 1};
      cost_learning::WriteSegmentQueriesCsv(
          cost_learning::MakeSegmentQueries(trajectories, all, 3, 0), dir + "/queries.csv");
    }
  };
  static const Queue queue(dir);
  ExpectReadOrInputError([&] {
    const web::LabelQueue labels(dir);
    const web::SegmentFrames frames(labels);
    for (const web::QueueSegment& segment : labels.segments()) {
      if (frames.has(segment.id)) (void)web::FramesJson(frames.Frames(segment)).dump();
    }
  });
#endif
}

// The targets by name (the folder names of corpus/ and regressions/).
struct NamedTarget {
  const char* name;
  void (*run)(const std::uint8_t*, std::size_t);
};
inline const std::vector<NamedTarget>& Targets() {
  static const std::vector<NamedTarget> targets = {
      {"config_fuzz", ConfigTarget},
      {"feedback_csv_fuzz", FeedbackCsvTarget},
      {"label_file_fuzz", LabelFileTarget},
      {"label_queue_fuzz", LabelQueueTarget},
      {"model_file_fuzz", ModelFileTarget},
      {"checkpoint_fuzz", CheckpointTarget},
      {"run_folder_fuzz", RunFolderTarget},
      {"replay_file_fuzz", ReplayFileTarget},
#ifdef RLSF_FUZZ_LABEL_SERVER
      {"label_server_fuzz", LabelServerTarget},
#endif
  };
  return targets;
}

}  // namespace rlsf::fuzz
