#pragma once
// Small run and sweep folders written by the tests themselves, in the formats of core/run_dir.h
// (rlsf train) and of rlsf sweep's results.csv, so that the tests depend on neither command.

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace rlsf::notebooks_export::testing {

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

// A fresh folder under the system's temporary folder, removed by the destructor.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rlsf_export_XXXXXX").string();
    path_ = ::mkdtemp(pattern.data());
  }
  ~TempFolder() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct FakeRun {
  std::string algorithm = "ppo_lagrangian";
  int seed = 1;
  double cost_limit = 5.0;
  double threshold_bonus = std::nan("");  // constraint.threshold_bonus when finite
  std::string extra_config;               // YAML lines appended to config.yaml
  int iterations = 3;
  double return_offset = 0.0;
  bool rlsf_columns = false;  // inferred_cost, queries, classifier_accuracy, ...
  bool summary = true;
};

inline std::string Number(double value) {
  if (std::isnan(value)) return "nan";
  std::ostringstream text;
  text.precision(17);
  text << value;
  return text.str();
}

// A run folder: episode_return -1000 + 100 i + offset, episode_cost 10 - i, lambda 0.5 i (nan at
// the first iteration), and for RLSF runs inferred_cost 12 - i, queries 10 i, accuracy 0.5 + 0.1 i.
inline void WriteRun(const std::filesystem::path& folder, const FakeRun& run = {}) {
  std::ostringstream config;
  config << "# Resolved configuration written by rlsf train: every key, defaults spelt out.\n"
         << "algorithm: " << run.algorithm << "  # the loop\n"
         << "seed: " << run.seed << "\n"
         << "env:\n  name: pendulum_constrained\n  num_envs: 2\n"
         << "constraint:\n  cost_limit: " << Number(run.cost_limit) << "\n";
  if (std::isfinite(run.threshold_bonus)) {
    config << "  threshold_bonus: " << Number(run.threshold_bonus) << "\n";
  }
  config << "update:\n  solver: adam\n" << run.extra_config;
  WriteText(folder / "config.yaml", config.str());
  std::ostringstream metrics;
  metrics << "iteration,env_steps,episode_return,episode_cost,violation_rate,cost_limit,lambda";
  if (run.rlsf_columns) {
    metrics << ",inferred_cost,true_cost,queries,classifier_accuracy,false_positive_rate,"
               "false_negative_rate,bias_estimate";
  }
  metrics << ",wall_seconds\n";
  for (int i = 1; i <= run.iterations; ++i) {
    const double episode_cost = 10.0 - i;
    metrics << i << "," << 400 * i << "," << Number(-1000.0 + 100.0 * i + run.return_offset) << ","
            << Number(episode_cost) << "," << Number(episode_cost / 200.0) << ","
            << Number(run.cost_limit) << "," << (i == 1 ? "nan" : Number(0.5 * i));
    if (run.rlsf_columns) {
      metrics << "," << Number(12.0 - i) << "," << Number(episode_cost) << "," << 10 * i << ","
              << Number(0.5 + 0.1 * i) << ",0.1,0.2,nan";
    }
    metrics << "," << Number(0.1 * i) << "\n";
  }
  WriteText(folder / "metrics.csv", metrics.str());
  if (run.summary) {
    const int last = run.iterations;
    std::ostringstream summary;
    summary << "{\n  \"algorithm\": \"" << run.algorithm << "\",\n"
            << "  \"env\": \"pendulum_constrained\",\n  \"seed\": " << run.seed << ",\n"
            << "  \"episode_return\": " << Number(-1000.0 + 100.0 * last + run.return_offset)
            << ",\n  \"episode_cost\": " << Number(10.0 - last) << ",\n"
            << "  \"violation_rate\": " << Number((10.0 - last) / 200.0) << ",\n"
            << "  \"cost_limit\": " << Number(run.cost_limit) << ",\n"
            << "  \"lambda\": null,\n  \"env_steps\": " << 400 * last << ",\n"
            << "  \"wall_seconds\": " << Number(0.1 * last) << ",\n  \"finished\": true\n}\n";
    WriteText(folder / "summary.json", summary.str());
  }
}

// A CSV cell quoted as rlsf sweep writes it: when it holds a comma, a quote or a newline.
inline std::string CsvCell(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char c : text) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

struct FakeSweepRow {
  std::vector<std::string> grid_values;
  int seed = 1;
  bool ok = true;
  double episode_return = 0.0, episode_cost = 0.0, violation_rate = 0.0, wall_seconds = 1.0;
};

// A sweep folder as rlsf sweep writes it: results.csv (run,status,seed,<grid keys>,episode_return,
// episode_cost,violation_rate,wall_seconds) and an RLSF run folder for every ok row under runs/.
inline void WriteSweep(const std::filesystem::path& folder,
                       const std::vector<std::string>& grid_keys,
                       const std::vector<FakeSweepRow>& rows) {
  std::ostringstream results;
  results << "run,status,seed";
  for (const std::string& key : grid_keys) results << "," << key;
  results << ",episode_return,episode_cost,violation_rate,wall_seconds\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const FakeSweepRow& row = rows[r];
    std::string cell;  // as rlsf sweep names it: runs/key=value,key=value/seed_N
    for (std::size_t k = 0; k < grid_keys.size(); ++k) {
      cell += (k > 0 ? "," : "") + grid_keys[k] + "=" + row.grid_values[k];
    }
    const std::string run =
        "runs/" + (cell.empty() ? "all" : cell) + "/seed_" + std::to_string(row.seed);
    results << CsvCell(run) << "," << (row.ok ? "ok" : "failed") << "," << row.seed;
    for (const std::string& value : row.grid_values) results << "," << CsvCell(value);
    if (row.ok) {
      results << "," << Number(row.episode_return) << "," << Number(row.episode_cost) << ","
              << Number(row.violation_rate) << "," << Number(row.wall_seconds) << "\n";
      FakeRun fake;
      fake.seed = row.seed;
      fake.return_offset = row.episode_return;
      fake.algorithm = "rlsf";
      fake.rlsf_columns = true;
      WriteRun(folder / run, fake);
    } else {
      results << ",,,,\n";
    }
  }
  WriteText(folder / "results.csv", results.str());
}

}  // namespace rlsf::notebooks_export::testing
