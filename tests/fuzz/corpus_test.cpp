// Every fuzz target's seed corpus and every input a fuzzer once failed on
// (tests/fuzz/corpus/TARGET, tests/fuzz/regressions/TARGET) through the target's body
// (targets.h): each must be read or refused with an InputError, on every `make test` and in the
// sanitized suite, with no libFuzzer needed.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "core/run_dir.h"
#include "tests/fuzz/targets.h"

namespace rlsf::fuzz {
namespace {

std::vector<std::string> Inputs(const std::string& folder) {
  std::vector<std::string> files;
  if (!std::filesystem::is_directory(folder)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file()) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  return files;
}

class CorpusTest : public ::testing::TestWithParam<NamedTarget> {};

TEST_P(CorpusTest, EverySeedAndRegressionInputIsReadOrRefused) {
  const NamedTarget& target = GetParam();
  const std::string root = std::string(RLSF_SOURCE_DIR) + "/tests/fuzz/";
  const std::vector<std::string> seeds = Inputs(root + "corpus/" + target.name);
  EXPECT_FALSE(seeds.empty()) << "no seed corpus in tests/fuzz/corpus/" << target.name;
  std::vector<std::string> inputs = seeds;
  for (const std::string& f : Inputs(root + "regressions/" + target.name)) inputs.push_back(f);
  for (const std::string& path : inputs) {
    const std::string bytes = ReadTextFile(path);
    try {
      target.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      ADD_FAILURE() << path << ": " << e.what();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Targets, CorpusTest, ::testing::ValuesIn(Targets()),
                         [](const ::testing::TestParamInfo<NamedTarget>& param) {
                           return std::string(param.param.name);
                         });

}  // namespace
}  // namespace rlsf::fuzz
