#include "experiments/run_state.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "algorithms/trainers.h"
#include "core/error.h"
#include "core/run_dir.h"

namespace rlsf::experiments {

namespace fs = std::filesystem;

OrderedJson ReadJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "unreadable", "a JSON file");
  try {
    return OrderedJson::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path, "invalid JSON", std::string("JSON (") + e.what() + ")");
  }
}

std::optional<OrderedJson> FinishedSummary(const std::string& run_path) {
  const std::string path = run_path + "/summary.json";
  std::error_code error;
  if (!fs::exists(path, error)) return std::nullopt;
  // A summary changed or truncated since it was written is an error, not an unfinished run.
  VerifyFileChecksum(path, {kRunSummaryFormat});
  try {
    OrderedJson summary = ReadJsonFile(path);
    if (summary.is_object() && summary.value("finished", false) == true) return summary;
  } catch (const InputError&) {
  }
  return std::nullopt;
}

RunState Classify(const std::string& run_path) {
  std::error_code error;
  if (!fs::exists(run_path, error)) return RunState::kNew;
  if (FinishedSummary(run_path)) return RunState::kDone;
  if (fs::is_directory(run_path, error) && fs::exists(run_path + "/config.yaml", error)) {
    const RunDirectory run = RunDirectory::OpenExisting(run_path, "run");
    if (run.LatestCheckpointIteration()) return RunState::kResume;
  }
  return RunState::kRestart;
}

const char* StateName(RunState state) {
  switch (state) {
    case RunState::kDone:
      return "done";
    case RunState::kResume:
      return "resume";
    case RunState::kRestart:
      return "restart";
    case RunState::kNew:
      return "new";
  }
  return "?";
}

References FolderReferences(const SweepSpec& spec, const std::vector<Cell>& cells, const Cell& cell,
                            std::uint64_t seed, const std::string& out) {
  const auto folder = [&spec, &cells, &cell, seed, out](const std::string& name) {
    const Cell& other = cells[ReferencedCell(spec, cells, cell, name)];
    return fs::absolute(fs::path(out) / "runs" / other.name / ("seed_" + std::to_string(seed)))
        .lexically_normal()
        .string();
  };
  References references;
  references.run_path = folder;
  references.summary = [folder](const std::string& name, const std::string& key) {
    const std::string run = folder(name);
    const std::optional<OrderedJson> summary = FinishedSummary(run);
    if (!summary) throw InputError("{summary:" + name + ":" + key + "}", run, "a finished run");
    const auto it = summary->find(key);
    if (it == summary->end() || !it->is_number()) {
      throw InputError("{summary:" + name + ":" + key + "}", run + "/summary.json",
                       "a summary with a number " + key);
    }
    if (it->is_number_integer()) return std::to_string(it->get<std::int64_t>());
    return FormatCsvNumber(it->get<double>());
  };
  return references;
}

void CheckRunConfig(const SweepSpec& spec, const std::vector<Cell>& cells, const Cell& cell,
                    const RunSpec& run, const std::string& out) {
  const std::string run_path = out + "/" + run.name;
  std::error_code error;
  if (!fs::exists(run_path + "/config.yaml", error)) return;
  // A run that exists started after what it refers to had finished; if that is gone, the run
  // cannot be checked (nor resumed as this sweep would start it): it starts again.
  References references = FolderReferences(spec, cells, cell, run.seed, out);
  for (const std::string& name : CellNeeds(spec, cell)) {
    if (!FinishedSummary(references.run_path(name))) return;
  }
  config::Source stored_source;
  stored_source.AddYamlFile(run_path + "/config.yaml");
  const algorithms::ConfiguredTrainer stored = algorithms::ConfigureTrainer(stored_source);
  const algorithms::ConfiguredTrainer given =
      algorithms::ConfigureTrainer(RunSource(spec, cell, run.seed, &references));
  if (stored.ResolvedYaml() == given.ResolvedYaml()) return;
  std::vector<std::string> differing = algorithms::DifferingKeys(stored, given);
  if (differing.empty()) {
    // Only keys a resumed run may change differ. Those that leave the results alone (the thread
    // count, checkpoints, progress) are accepted: the run goes on with its config.yaml. A
    // different budget is not: the sweep's finished runs would not have the budget it names.
    const config::Field* stored_iterations = stored.schema->Find("run.iterations");
    const config::Field* given_iterations = given.schema->Find("run.iterations");
    if (stored_iterations == nullptr || given_iterations == nullptr ||
        stored_iterations->Format() == given_iterations->Format()) {
      return;
    }
    differing.push_back("run.iterations");
  }
  throw InputError(run_path + "/config.yaml", "other values of " + JoinNames(differing),
                   "the configuration this sweep gives the run (did " + CellConfigPath(spec, cell) +
                       " change since the sweep started?); choose another --out");
}

SweepLock::SweepLock(const std::string& out) {
  const std::string path = out + "/.sweep.lock";
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) {
    throw InputError("--out", out,
                     "a folder this user can write (" + path + ": " + std::strerror(errno) + ")");
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    throw InputError("--out", out,
                     "a sweep folder no other sweep is using: another rlsf sweep, or a run it "
                     "started, holds " +
                         path + "; wait for it to end or stop it");
  }
}

SweepLock::~SweepLock() { ::close(fd_); }

}  // namespace rlsf::experiments
