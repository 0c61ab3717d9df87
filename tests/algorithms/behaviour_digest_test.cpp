// Behaviour unchanged: short runs of the shipped configs (PPO-Lagrangian and RLSF on point_circle,
// MuJoCo; SIM on driver_two_lanes, Box2D) must give, to the bit, the metrics.csv (every column but
// wall_seconds), queries.csv and cost_model.bin whose digest is stored in behaviour_digests.txt.
// A refactoring that changes a number anywhere in the loop fails here.
//
// Floating-point results depend on the compiler and on the instruction set the build targets
// (the MLP kernels and Eigen's products sum in vector-width blocks), so the file keeps one digest
// per build kind (BuildKind below). A build kind with no stored digest fails too, printing what
// it measured: add the line only after checking that behaviour did not change (resume_test,
// the learning tests, and the same digest from the commit before on that machine).

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/run_dir.h"
#include "core/serialize.h"
#include "cost_learning/model_file.h"
#include "tests/algorithms/train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;
using test_util::TrainInto;

std::string BuildKind() {
  std::string kind;
#if defined(__clang__)
  kind = "clang" + std::to_string(__clang_major__);
#elif defined(__GNUC__)
  kind = "gcc" + std::to_string(__GNUC__);
#else
  kind = "cxx";
#endif
#if defined(__AVX512F__)
  kind += "-avx512";
#elif defined(__AVX2__) && defined(__FMA__)
  kind += "-avx2fma";
#elif defined(__x86_64__)
  kind += "-x86_64";
#else
  kind += "-other";
#endif
#if !defined(__OPTIMIZE__)
  kind += "-unoptimized";
#endif
  return kind;
}

// metrics.csv without its wall_seconds column (the only one that may differ between two runs).
std::string MetricsWithoutWallTime(const std::string& path) {
  std::ifstream in(path);
  std::string line, out;
  int wall_column = -1;
  bool header = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
    if (header) {
      for (std::size_t i = 0; i < cells.size(); ++i) {
        if (cells[i] == "wall_seconds") wall_column = static_cast<int>(i);
      }
      header = false;
    }
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (static_cast<int>(i) == wall_column) continue;
      out += cells[i];
      out += ',';
    }
    out += '\n';
  }
  return out;
}

std::string Hex(std::uint64_t value) {
  char buffer[17];
  std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(value));
  return buffer;
}

// The digest of a finished run folder: metrics (no wall time), then RLSF's files where present.
std::string RunDigest(const std::string& dir, int* rows) {
  const std::string metrics = MetricsWithoutWallTime(dir + "/metrics.csv");
  *rows = static_cast<int>(std::count(metrics.begin(), metrics.end(), '\n')) - 1;
  std::uint64_t hash = Fnv1a64(metrics.data(), metrics.size());
  for (const char* file : {"queries.csv", "cost_model.bin"}) {
    const std::string path = dir + "/" + file;
    if (!std::filesystem::exists(path)) continue;
    // The model's own bytes, without the file's header and checksum.
    const std::string bytes = std::string(file) == "cost_model.bin"
                                  ? cost_learning::ReadCostModelFileSection(path)
                                  : ReadTextFile(path);
    hash = Fnv1a64(file, std::char_traits<char>::length(file), hash);
    hash = Fnv1a64(bytes.data(), bytes.size(), hash);
  }
  return Hex(hash);
}

// behaviour_digests.txt: "<build kind> <case> <digest>" lines; '#' starts a comment.
std::string StoredDigest(const std::string& kind, const std::string& name) {
  std::ifstream in(std::string(RLSF_SOURCE_DIR) + "/tests/algorithms/behaviour_digests.txt");
  EXPECT_TRUE(in.good()) << "tests/algorithms/behaviour_digests.txt is missing";
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::stringstream ss(line);
    std::string k, n, d;
    ss >> k >> n >> d;
    if (k == kind && n == name) return d;
  }
  return "";
}

struct DigestCase {
  std::string name;
  std::string config;
  std::vector<std::string> overrides;
};

void PrintTo(const DigestCase& c, std::ostream* out) { *out << c.name; }

class BehaviourDigestTest : public ::testing::TestWithParam<DigestCase> {};

TEST_P(BehaviourDigestTest, ShortRunMatchesTheStoredDigest) {
  const DigestCase& c = GetParam();
  std::vector<std::string> overrides = {"threads=1",
                                        "env.num_envs=2",
                                        "env.steps_per_env=300",
                                        "run.iterations=4",
                                        "run.checkpoint_every_iterations=0",
                                        "policy.hidden_sizes=[16, 16]",
                                        "critic.hidden_sizes=[16, 16]",
                                        "update.actor.minibatch_size=100",
                                        "update.critic.minibatch_size=100"};
  overrides.insert(overrides.end(), c.overrides.begin(), c.overrides.end());
  const std::string dir = FreshFolder("digest_" + c.name);
  ASSERT_TRUE(TrainInto(dir, Configure(ConfigPath(c.config), overrides)).completed);
  int rows = 0;
  const std::string measured = RunDigest(dir, &rows);
  ASSERT_EQ(rows, 4) << "metrics.csv should hold one row an iteration";
  if (c.name.find("rlsf") != std::string::npos) {
    ASSERT_TRUE(std::filesystem::exists(dir + "/queries.csv")) << "the RLSF run asked nothing";
  }
  const std::string kind = BuildKind();
  const std::string stored = StoredDigest(kind, c.name);
  ASSERT_FALSE(stored.empty()) << "no stored digest for build kind " << kind << ", case " << c.name
                               << " (measured " << measured
                               << "); see the comment at the top of this test";
  EXPECT_EQ(measured, stored) << "behaviour changed: " << c.name << " on " << kind;
  std::filesystem::remove_all(dir);
}

const std::string kGoodBad = "good_bad.classifier.hidden_sizes=[16, 16]";

INSTANTIATE_TEST_SUITE_P(
    ShippedConfigs, BehaviourDigestTest,
    ::testing::Values(DigestCase{"point_circle_ppo_lag", "point_circle_ppo_lag.yaml", {}},
                      DigestCase{"point_circle_rlsf", "point_circle_rlsf.yaml", {}},
                      DigestCase{
                          "driver_two_lanes_sim",
                          "driver_two_lanes_ppo_lag.yaml",
                          {"algorithm=sim", kGoodBad, "good_bad.classifier.steps=10",
                           "good_bad.classifier.minibatch_size=256", "good_bad.dynamic_good=true",
                           "good_bad.min_good=1e9", "good_bad.max_bad=1e8"}}),
    [](const ::testing::TestParamInfo<DigestCase>& param) { return param.param.name; });

}  // namespace
}  // namespace rlsf::algorithms
