// WriteFileAtomically on a full disk: the error names the file, the old content stays whole and
// readable, no temporary file is left. The disk is made full with RLIMIT_FSIZE (writes beyond the
// limit fail as ENOSPC does, EFBIG, with SIGXFSZ ignored), which needs no mount and no root.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <string>

#include "core/error.h"
#include "core/io.h"
#include "core/run_dir.h"

namespace rlsf {
namespace {

// Lowers the file-size limit for its lifetime.
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    previous_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    ::getrlimit(RLIMIT_FSIZE, &previous_);
    rlimit limit = previous_;
    limit.rlim_cur = bytes;
    ::setrlimit(RLIMIT_FSIZE, &limit);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &previous_);
    std::signal(SIGXFSZ, previous_handler_);
  }

 private:
  rlimit previous_{};
  void (*previous_handler_)(int) = nullptr;
};

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("rlsf_io_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path dir_;
};

TEST_F(IoTest, WritesAndReplacesWholeFiles) {
  const std::string path = (dir_ / "a.txt").string();
  WriteFileAtomically(path, [](std::ostream& out) { out << "first"; });
  EXPECT_EQ(ReadTextFile(path), "first");
  WriteFileAtomically(path, [](std::ostream& out) { out << "second"; });
  EXPECT_EQ(ReadTextFile(path), "second");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1);
}

TEST_F(IoTest, AFullDiskIsAClearErrorAndKeepsThePreviousFile) {
  const std::string path = (dir_ / "checkpoint.ckpt").string();
  const std::string previous(3000, 'p');
  WriteFileAtomically(path, [&](std::ostream& out) { out << previous; });
  try {
    const FileSizeLimit limit(16 * 1024);
    WriteFileAtomically(path, [](std::ostream& out) { out << std::string(256 * 1024, 'n'); });
    FAIL() << "a write beyond the disk's room did not fail";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("room"), std::string::npos) << message;
  }
  EXPECT_EQ(ReadTextFile(path), previous);  // whole, as it was
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 1)
      << "a temporary file was left behind";
}

TEST_F(IoTest, AFullDiskLeavesTheLastCheckpointLoadable) {
  const RunDirectory run = RunDirectory::CreateNew((dir_ / "run").string());
  run.WriteCheckpoint(
      1, [](std::ostream& out) { out << std::string(2000, 'a'); }, 2);
  try {
    const FileSizeLimit limit(8 * 1024);
    run.WriteCheckpoint(
        2, [](std::ostream& out) { out << std::string(64 * 1024, 'b'); }, 2);
    FAIL() << "a checkpoint beyond the disk's room was written";
  } catch (const InputError&) {
  }
  EXPECT_EQ(run.LatestCheckpointIteration(), 1);
  EXPECT_EQ(ReadTextFile(run.CheckpointPath(1)), std::string(2000, 'a'));
}

}  // namespace
}  // namespace rlsf
