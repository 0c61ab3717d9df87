#include "algorithms/training.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "core/check.h"
#include "core/error.h"
#include "core/serialize.h"
#include "core/timer.h"

namespace rlsf::algorithms {
namespace {

// 3: a "logs" section before "end" (the digests of metrics.csv and queries.csv); 2 (read still):
// the file ends in a checksum trailer (tag "rlsf-checksum", the size of what precedes it, and its
// FNV-1a); 1 (read still): no trailer.
constexpr std::uint32_t kCheckpointVersion = 3;
constexpr const char* kRunLogs[] = {"metrics.csv", "queries.csv"};

}  // namespace

bool TrainingLoop::Train(std::int64_t total_iterations, const IterationCallback& callback) {
  while (iteration() < total_iterations) {
    const IterationReport report = RunIteration();
    if (callback && callback(report) == LoopControl::kStop) return iteration() >= total_iterations;
  }
  return true;
}

std::vector<LogDigest> DigestRunLogs(const RunDirectory& run_dir) {
  std::vector<LogDigest> logs;
  for (const char* name : kRunLogs) {
    const std::string path = run_dir.path() + "/" + name;
    std::error_code error;
    if (!std::filesystem::exists(path, error)) continue;
    const std::string content = ReadTextFile(path);
    logs.push_back({name, content.size(), Fnv1a64(content.data(), content.size())});
  }
  return logs;
}

void VerifyRunLogs(const RunDirectory& run_dir, const std::vector<LogDigest>& logs,
                   const std::string& checkpoint_path) {
  for (const LogDigest& log : logs) {
    const std::string path = run_dir.path() + "/" + log.name;
    std::error_code error;
    const std::string content =
        std::filesystem::exists(path, error) ? ReadTextFile(path) : std::string();
    const std::string what_to_do =
        "; restore it, or delete the run's checkpoints to train it again from the start "
        "(nothing was changed)";
    if (content.size() < log.bytes) {
      throw InputError(path + ": truncated since " + checkpoint_path + " was written (" +
                       std::to_string(content.size()) + " bytes where the checkpoint vouches for " +
                       std::to_string(log.bytes) + ")" + what_to_do);
    }
    if (Fnv1a64(content.data(), log.bytes) != log.fnv1a64) {
      throw InputError(path + ": changed since " + checkpoint_path + " was written (its first " +
                       std::to_string(log.bytes) +
                       " bytes, the rows the checkpoint vouches for, do not match its checksum)" +
                       what_to_do);
    }
  }
}

void WriteCheckpointFile(const TrainingLoop& loop, double wall_seconds, std::ostream& file,
                         const std::vector<LogDigest>& logs) {
  std::ostringstream out;  // the payload, then its checksum
  BinaryWriter writer(out);
  writer.Tag("rlsf-checkpoint");
  writer.Pod<std::uint32_t>(kCheckpointVersion);
  writer.String(loop.algorithm());
  writer.Pod<std::int64_t>(loop.iteration());
  writer.Pod<double>(wall_seconds);
  loop.WriteCheckpoint(out);
  writer.Tag("logs");
  writer.Pod<std::uint64_t>(logs.size());
  for (const LogDigest& log : logs) {
    writer.String(log.name);
    writer.Pod<std::uint64_t>(log.bytes);
    writer.Pod<std::uint64_t>(log.fnv1a64);
  }
  writer.Tag("end");
  const std::string payload = out.str();
  file.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  const std::string trailer = ChecksumTrailer(payload);
  file.write(trailer.data(), static_cast<std::streamsize>(trailer.size()));
}

std::string ReadCheckpointBytes(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(path, "cannot be opened", "a checkpoint written by rlsf train");
  std::string bytes((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  std::istringstream header(bytes);
  BinaryReader reader(header, "checkpoint " + path);
  reader.ExpectTag("rlsf-checkpoint");
  const auto version = reader.Pod<std::uint32_t>("version");
  if (version == 1) return bytes;  // before the checksum
  if (version < 1 || version > kCheckpointVersion) {
    reader.Corrupt("version", std::to_string(version) + " (this build reads 1 to " +
                                  std::to_string(kCheckpointVersion) + ")");
  }
  return WithoutChecksumTrailer(bytes, "checkpoint " + path,
                                "a checkpoint as rlsf train wrote it (this one was changed or "
                                "truncated since; resume from an earlier one, or delete it)");
}

double ReadCheckpointFile(const std::string& path, TrainingLoop* loop,
                          std::vector<LogDigest>* logs) {
  std::istringstream in(ReadCheckpointBytes(path));
  BinaryReader reader(in, "checkpoint " + path);
  reader.ExpectTag("rlsf-checkpoint");
  const auto version = reader.Pod<std::uint32_t>("version");  // checked by ReadCheckpointBytes
  const std::string algorithm = reader.String("algorithm");
  if (algorithm != loop->algorithm()) {
    throw InputError(path, "a checkpoint of " + algorithm,
                     "a checkpoint of " + loop->algorithm() + " (the run's config.yaml)");
  }
  const auto iteration = reader.Pod<std::int64_t>("iteration");
  const auto wall_seconds = reader.Pod<double>("wall_seconds");
  loop->ReadCheckpoint(in);
  std::vector<LogDigest> digests;
  if (version >= 3) {
    reader.ExpectTag("logs");
    const auto count = reader.Pod<std::uint64_t>("log count");
    if (count > std::size(kRunLogs)) reader.Corrupt("log count", std::to_string(count));
    for (std::uint64_t i = 0; i < count; ++i) {
      LogDigest log;
      log.name = reader.String("log name");
      if (std::find(std::begin(kRunLogs), std::end(kRunLogs), log.name) == std::end(kRunLogs)) {
        reader.Corrupt("log name", "'" + log.name + "'");
      }
      log.bytes = reader.Pod<std::uint64_t>("log bytes");
      log.fnv1a64 = reader.Pod<std::uint64_t>("log checksum");
      digests.push_back(std::move(log));
    }
  }
  reader.ExpectTag("end");
  if (loop->iteration() != iteration) {
    reader.Corrupt("iteration", std::to_string(loop->iteration()) + " in the loop's section, " +
                                    std::to_string(iteration) + " in the header");
  }
  if (logs != nullptr) *logs = std::move(digests);
  return wall_seconds;
}

SessionResult RunTrainingSession(TrainingLoop* loop, const RunDirectory& run_dir,
                                 const SessionOptions& options) {
  RLSF_CHECK(loop != nullptr);
  const RunOptions& run = options.run;
  SessionResult result;
  double wall_seconds_before = 0.0;  // training time of earlier sessions
  MetricsLog metrics;
  if (options.resume) {
    if (const auto latest = run_dir.LatestCheckpointIteration()) {
      const std::string path = run_dir.CheckpointPath(*latest);
      std::vector<LogDigest> logs;
      wall_seconds_before = ReadCheckpointFile(path, loop, &logs);
      VerifyRunLogs(run_dir, logs, path);  // before anything of the run is rewritten
    }
    const std::int64_t keep = loop->iteration();
    metrics = std::filesystem::exists(run_dir.metrics_path()) || keep > 0
                  ? MetricsLog::Resume(run_dir.metrics_path(), keep)
                  : MetricsLog::Create(run_dir.metrics_path());
  } else {
    metrics = MetricsLog::Create(run_dir.metrics_path());
  }
  result.start_iteration = loop->iteration();
  loop->AttachRunDirectory(run_dir);

  ProgressDisplay progress(run.progress, options.progress_stream, run.progress_line_seconds);
  progress.Start(loop->iteration(), run.iterations);
  const Stopwatch clock;
  auto wall_seconds = [&] { return wall_seconds_before + clock.ElapsedSeconds(); };
  std::int64_t checkpointed = -1;
  auto checkpoint = [&] {
    if (checkpointed == loop->iteration()) return;
    const double seconds = wall_seconds();
    run_dir.WriteCheckpoint(
        loop->iteration(),
        [&](std::ostream& out) {
          WriteCheckpointFile(*loop, seconds, out, DigestRunLogs(run_dir));
        },
        run.keep_checkpoints);
    checkpointed = loop->iteration();
    result.checkpoint_path = run_dir.CheckpointPath(loop->iteration());
  };
  auto summary = [&](bool finished) {
    JsonObject json = loop->Summary();
    json.Add("iterations", loop->iteration());
    json.Add("wall_seconds", wall_seconds());
    json.Add("finished", finished);
    run_dir.WriteSummary(json);
    result.summary = json;
  };

  // A fault names where NaN or Inf sits and the last good checkpoint; `when` is "in iteration
  // N" (found after it) or "before iteration N" (in the state the session started from).
  auto fault_error = [&](const std::string& fault, const std::string& when) {
    const auto good = run_dir.LatestCheckpointIteration();
    const std::string last =
        good ? run_dir.CheckpointPath(*good) + " (iteration " + std::to_string(*good) + ")"
             : std::string("none (start again with other settings)");
    return NumericFaultError("numeric fault " + when + ": " + fault +
                             " holds NaN or Inf (a diverging update, or non-finite data from the "
                             "task or the feedback); the run stops and writes nothing of this "
                             "iteration; last good checkpoint: " +
                             last);
  };
  if (const std::string fault = loop->NumericFault(); !fault.empty()) {
    throw fault_error(fault, "before iteration " + std::to_string(loop->iteration() + 1));
  }

  bool stop = false;
  bool completed = false;
  try {
    completed = loop->Train(run.iterations, [&](const IterationReport& report) {
      if (const std::string fault = loop->NumericFault(); !fault.empty()) {
        throw fault_error(fault, "in iteration " + std::to_string(report.iteration));
      }
      MetricsRow row = report.metrics;
      row.Add("wall_seconds", wall_seconds());
      metrics.Append(row);
      progress.Update(report.status);
      const bool user_stop = options.callback && options.callback(report) == LoopControl::kStop;
      const bool interrupted = options.stop_requested && options.stop_requested();
      stop = user_stop || interrupted;
      const bool last = report.iteration >= run.iterations;
      if (stop || (run.checkpoint_every_iterations > 0 &&
                   report.iteration % run.checkpoint_every_iterations == 0)) {
        if (!last) checkpoint();
      }
      return stop ? LoopControl::kStop : LoopControl::kContinue;
    });
  } catch (const InputError&) {
    // NaN in the learner shows first as a non-finite action the task refuses: say where it sits.
    if (const std::string fault = loop->NumericFault(); !fault.empty()) {
      throw fault_error(fault, "in iteration " + std::to_string(loop->iteration() + 1));
    }
    throw;
  }
  checkpoint();
  summary(completed);
  progress.Finish();
  result.completed = completed;
  result.stopped = stop && !completed;
  result.iteration = loop->iteration();
  return result;
}

}  // namespace rlsf::algorithms
