// WriteFileAtomically on a full disk: the error names the file, the old content stays whole and
// readable, no temporary file is left. The disk is made full with RLIMIT_FSIZE (writes beyond the
// limit fail as ENOSPC does, EFBIG, with SIGXFSZ ignored), which needs no mount and no root.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "core/error.h"
#include "core/io.h"
#include "core/run_dir.h"
#include "tests/testing/error_of.h"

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

// Writes `content` to `path` as it is (no checksum file touched): a damaged copy.
void Overwrite(const std::string& path, const std::string& content) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << content;
}

using ::rlsf::testing::ErrorOf;

TEST_F(IoTest, AChecksummedFileRefusesEveryFlippedByteAndATruncation) {
  const std::string path = (dir_ / "feedback.csv").string();
  const std::string content = "segment_id,unsafe,true_cost,x0\n0,1,1,0.25\n0,1,0,-3.5\n1,0,0,7\n";
  WriteFileWithChecksum(path, kFeedbackFileFormat, [&](std::ostream& out) { out << content; });
  EXPECT_EQ(ReadTextFile(path), content);  // the file itself is the plain CSV
  EXPECT_TRUE(VerifyFileChecksum(path, {kFeedbackFileFormat}));
  for (std::size_t i = 0; i < content.size(); ++i) {
    std::string flipped = content;
    flipped[i] = static_cast<char>(flipped[i] ^ 0x01);
    Overwrite(path, flipped);
    const std::string error = ErrorOf([&] { VerifyFileChecksum(path, {kFeedbackFileFormat}); });
    EXPECT_NE(error.find(path), std::string::npos) << "byte " << i << ": " << error;
    EXPECT_NE(error.find("changed since rlsf wrote it"), std::string::npos) << error;
  }
  for (const std::size_t size : {std::size_t{0}, content.size() / 2, content.size() - 1}) {
    Overwrite(path, content.substr(0, size));
    const std::string error = ErrorOf([&] { VerifyFileChecksum(path, {kFeedbackFileFormat}); });
    EXPECT_NE(
        error.find(path + ": truncated since rlsf wrote it (" + std::to_string(size) + " bytes"),
        std::string::npos)
        << error;
  }
  Overwrite(path, content + "2,0,0,1\n");  // a row added by hand
  EXPECT_NE(ErrorOf([&] { VerifyFileChecksum(path, {kFeedbackFileFormat}); }), "");
  // Deleting the checksum file accepts the edit: the file reads as a hand-made one.
  std::filesystem::remove(ChecksumPath(path));
  EXPECT_FALSE(VerifyFileChecksum(path, {kFeedbackFileFormat}));
}

TEST_F(IoTest, AChecksumFileOfANewerVersionOrAnotherFormatIsRefused) {
  const std::string path = (dir_ / "summary.json").string();
  const FileFormat newer{kRunSummaryFormat.name, kRunSummaryFormat.version + 1};
  WriteFileWithChecksum(path, newer, [](std::ostream& out) { out << "{}\n"; });
  std::string error = ErrorOf([&] { VerifyFileChecksum(path, {kRunSummaryFormat}); });
  EXPECT_NE(error.find(path), std::string::npos) << error;
  EXPECT_NE(error.find("version " + std::to_string(newer.version)), std::string::npos) << error;
  EXPECT_NE(error.find("newer rlsf"), std::string::npos) << error;

  WriteFileWithChecksum(path, kRunConfigFormat, [](std::ostream& out) { out << "{}\n"; });
  error = ErrorOf([&] { VerifyFileChecksum(path, {kRunSummaryFormat, kSweepConfigFormat}); });
  EXPECT_NE(error.find("a run-config file"), std::string::npos) << error;
  EXPECT_NE(error.find("a run-summary or a sweep-config file"), std::string::npos) << error;
  // A format the caller reads as edited by people is not checked.
  Overwrite(path, "{\"edited\": true}\n");
  EXPECT_FALSE(VerifyFileChecksum(path, {kRunSummaryFormat}, {kRunConfigFormat.name}));

  Overwrite(ChecksumPath(path), "rlsf-checksum 1\nformat run-config one\n");
  error = ErrorOf([&] { VerifyFileChecksum(path, {kRunConfigFormat}); });
  EXPECT_NE(error.find(ChecksumPath(path)), std::string::npos) << error;
  EXPECT_NE(error.find("not a checksum file"), std::string::npos) << error;
}

TEST_F(IoTest, RewritingAChecksummedFileLeavesNoStaleChecksum) {
  const std::string path = (dir_ / "config.yaml").string();
  WriteFileWithChecksum(path, kRunConfigFormat, [](std::ostream& out) { out << "seed: 1\n"; });
  WriteFileWithChecksum(path, kRunConfigFormat, [](std::ostream& out) { out << "seed: 22\n"; });
  EXPECT_TRUE(VerifyFileChecksum(path, {kRunConfigFormat}));
  EXPECT_EQ(ReadTextFile(path), "seed: 22\n");
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_), {}), 2);  // file and .sum
}

}  // namespace
}  // namespace rlsf
