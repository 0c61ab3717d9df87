#include "core/run_dir.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "core/error.h"

namespace rlsf {
namespace {

namespace fs = std::filesystem;

std::string FreshPath(const std::string& name) {
  const std::string path = ::testing::TempDir() + "/run_dir_test_" + name;
  fs::remove_all(path);
  return path;
}

TEST(RunDirectoryTest, CreatesLayoutAndRefusesAnExistingRun) {
  const std::string path = FreshPath("create");
  RunDirectory run = RunDirectory::CreateNew(path);
  EXPECT_TRUE(fs::is_directory(run.checkpoints_path()));
  run.WriteConfig("seed: 1\n");
  EXPECT_EQ(run.ReadConfig(), "seed: 1\n");
  try {
    RunDirectory::CreateNew(path);
    FAIL() << "an existing run must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--out"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("--resume"), std::string::npos);
  }
  EXPECT_EQ(run.ReadConfig(), "seed: 1\n") << "nothing overwritten";
  // An empty folder is fine; a file is not.
  const std::string empty = FreshPath("empty");
  fs::create_directories(empty);
  EXPECT_NO_THROW(RunDirectory::CreateNew(empty));
  const std::string file = FreshPath("file");
  std::ofstream(file) << "x";
  EXPECT_THROW(RunDirectory::CreateNew(file), InputError);
  EXPECT_THROW(RunDirectory::OpenExisting(FreshPath("missing")), InputError);
  EXPECT_NO_THROW(RunDirectory::OpenExisting(path));
  fs::remove_all(path);
  fs::remove_all(empty);
  fs::remove(file);
}

// One writer per run folder: a second lock is refused naming the holder's process id, the lock
// goes with its holder, and a folder holding only the lock of a run that died counts as empty.
TEST(RunLockTest, ASecondWriterIsRefusedUntilTheFirstIsGone) {
  const std::string dir = FreshPath("run_lock");
  RunDirectory::CreateNew(dir);
  {
    const RunLock first = RunLock::Acquire(dir);
    try {
      RunLock::Acquire(dir, "--out");
      ADD_FAILURE() << "a second writer was let in";
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("--out"), std::string::npos) << message;
      EXPECT_NE(message.find("process " + std::to_string(::getpid())), std::string::npos)
          << message;
    }
  }
  EXPECT_NO_THROW(RunLock::Acquire(dir));  // released with its holder
  std::filesystem::remove_all(dir);
  // A folder with only a dead run's lock file is a new run's.
  std::filesystem::create_directories(dir);
  { std::ofstream(dir + "/" + RunLock::kFileName) << "12345\n"; }
  EXPECT_NO_THROW(RunDirectory::CreateNew(dir));
  std::filesystem::remove_all(dir);
  EXPECT_THROW(RunLock::Acquire(dir + "/missing/sub"), InputError);
}

TEST(RunDirectoryTest, CheckpointsAreNumberedAndPruned) {
  const std::string path = FreshPath("checkpoints");
  RunDirectory run = RunDirectory::CreateNew(path);
  EXPECT_FALSE(run.LatestCheckpointIteration().has_value());
  for (int iteration : {5, 10, 15, 20}) {
    run.WriteCheckpoint(
        iteration, [&](std::ostream& out) { out << iteration; }, 2);
  }
  EXPECT_EQ(run.CheckpointIterations(), (std::vector<std::int64_t>{15, 20}));
  EXPECT_EQ(run.LatestCheckpointIteration().value(), 20);
  EXPECT_EQ(ReadTextFile(run.CheckpointPath(20)), "20");
  // A failed write leaves the previous checkpoints as they were.
  EXPECT_THROW(run.WriteCheckpoint(
                   25, [](std::ostream&) { throw InputError("x", "y", "z"); }, 2),
               InputError);
  EXPECT_EQ(run.CheckpointIterations(), (std::vector<std::int64_t>{15, 20}));
  fs::remove_all(path);
}

TEST(MetricsLogTest, AppendsRowsAndResumesAfterTheCheckpointRows) {
  const std::string path = FreshPath("metrics.csv");
  {
    MetricsLog log = MetricsLog::Create(path);
    for (int i = 1; i <= 4; ++i) {
      log.Append(MetricsRow().Add("iteration", i).Add("value", 0.1 * i).Add("nan", std::nan("")));
    }
    EXPECT_EQ(log.rows(), 4);
  }
  EXPECT_EQ(ReadTextFile(path),
            "iteration,value,nan\n1,0.1,nan\n2,0.2,nan\n3,0.30000000000000004,nan\n4,0.4,nan\n");
  std::ofstream(path, std::ios::app) << "5,0.5";  // a torn row from a crash
  {
    MetricsLog log = MetricsLog::Resume(path, 2);
    EXPECT_EQ(log.rows(), 2);
    log.Append(MetricsRow().Add("iteration", 3).Add("value", -1.5).Add("nan", 1e300));
  }
  EXPECT_EQ(ReadTextFile(path), "iteration,value,nan\n1,0.1,nan\n2,0.2,nan\n3,-1.5,1e+300\n");
  EXPECT_THROW(MetricsLog::Resume(path, 9), InputError);
  EXPECT_THROW(MetricsLog::Create(path), InputError);
  {
    // A run resumed by a version whose rows have other columns: refused, naming them, and the
    // file keeps its rows.
    MetricsLog log = MetricsLog::Resume(path, 3);
    try {
      log.Append(MetricsRow().Add("iteration", 4).Add("value", 0.0).Add("gradient", 1.0));
      ADD_FAILURE() << "a row with other columns was accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("does not write: nan"), std::string::npos) << what;
      EXPECT_NE(what.find("new here: gradient"), std::string::npos) << what;
    }
  }
  EXPECT_EQ(ReadTextFile(path), "iteration,value,nan\n1,0.1,nan\n2,0.2,nan\n3,-1.5,1e+300\n");
  fs::remove(path);
}

TEST(MetricsLogTest, NumbersReadBackExactly) {
  for (double v : {0.0, 1.0, -3.0, 0.1, 1.0 / 3.0, -1234.5678, 1e-12, 4503599627370497.0}) {
    EXPECT_EQ(std::stod(FormatCsvNumber(v)), v) << FormatCsvNumber(v);
  }
  EXPECT_EQ(FormatCsvNumber(1024.0), "1024");
  EXPECT_EQ(FormatCsvNumber(std::numeric_limits<double>::infinity()), "inf");
}

TEST(JsonObjectTest, DumpsNestedObjectsAndNulls) {
  JsonObject inner;
  inner.Add("a", 1);
  JsonObject json;
  json.Add("x", 0.5)
      .Add("name", "q\"uote")
      .Add("n", std::nan(""))
      .Add("inner", inner)
      .Add("flag", true);
  EXPECT_EQ(json.Dump(),
            "{\n  \"x\": 0.5,\n  \"name\": \"q\\\"uote\",\n  \"n\": null,\n  \"inner\": {\n    "
            "\"a\": 1\n  },\n  \"flag\": true\n}\n");
  EXPECT_EQ(JsonObject().Dump(), "{}\n");
}

}  // namespace
}  // namespace rlsf
