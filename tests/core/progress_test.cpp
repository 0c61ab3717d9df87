#include "core/progress.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/run_dir.h"

namespace rlsf {
namespace {

namespace fs = std::filesystem;

TEST(ProgressTest, PlainLinesWhenNotATerminal) {
  const std::string path = ::testing::TempDir() + "/progress_test.txt";
  std::FILE* file = std::fopen(path.c_str(), "w");
  ASSERT_NE(file, nullptr);
  {
    ProgressDisplay progress(ProgressMode::kAuto, file);
    EXPECT_FALSE(progress.is_bar());
    progress.Start(0, 3);
    for (int i = 1; i <= 3; ++i) {
      ProgressStatus status;
      status.iteration = i;
      status.env_steps = 1000 * i;
      status.episode_return = -100.0 * i;
      status.episode_cost = 0.5;
      progress.Update(status);
    }
    progress.Message("checkpoint written");
  }
  std::fclose(file);
  const std::string text = ReadTextFile(path);
  EXPECT_NE(text.find("iter 1/3  steps 1000  return -100.0  cost 0.50  elapsed"), std::string::npos)
      << text;
  EXPECT_NE(text.find("iter 3/3  steps 3000  return -300.0"), std::string::npos) << text;
  EXPECT_EQ(text.find("lambda"), std::string::npos) << "NaN values are not shown";
  EXPECT_EQ(text.find('\r'), std::string::npos) << "no bar escape codes in a file";
  EXPECT_NE(text.find("checkpoint written\n"), std::string::npos);
  fs::remove(path);
}

TEST(ProgressTest, BarFitsTheWidth) {
  ProgressDisplay progress(ProgressMode::kBar, stderr);
  progress.Start(10, 20);
  ProgressStatus status;
  status.iteration = 15;
  status.env_steps = 123456;
  status.lambda = 0.25;
  const std::string text = progress.StatusText(status, true, 100);
  EXPECT_LE(text.size(), 100u);
  EXPECT_EQ(text.front(), '[');
  EXPECT_NE(text.find("] 15/20  123k steps  lam 0.250  0:00<"), std::string::npos) << text;
  progress.Finish();
}

}  // namespace
}  // namespace rlsf
