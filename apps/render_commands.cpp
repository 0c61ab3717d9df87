// rlsf render --env NAME [--seed S] [--policy random|zero] [--size WxH] --out FILE.png
// rlsf cost-map --run DIR --out FILE.png [--episodes N] [--policy stochastic|deterministic|random]
//               [--bins B] [--seed S] [--checkpoint N] [--json]
//
// A top-down PNG of one episode of a 2-D task (Goal, Push, Circle, Driver): the layout, the
// objects that moved (their trails; a goal that moved on arrival at each place it held, the earlier
// ones faded and numbered), the robot's path, and red marks where the step's true cost was > 0.
// The episode is the first one `rlsf rollout --env NAME --seed S --policy P --envs 1` runs: reset
// with EpisodeSeed(S, 0, 0), actions from the stream "rollout_policy" of S (uniform in the bounds)
// or zero. Drawn with cairo; written to a temporary name beside FILE.png, then renamed.

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "algorithms/learnt_cost_visits.h"
#include "algorithms/rlsf.h"
#include "algorithms/trainers.h"
#include "algorithms/training.h"
#include "apps/commands.h"
#include "core/config.h"
#include "core/error.h"
#include "core/run_dir.h"
#include "envs/registry.h"
#include "envs/top_down.h"
#include "render/cost_map.h"
#include "render/top_down.h"

namespace rlsf::apps {
namespace {

using render::ImageSize;

struct RenderFlags {
  std::string env;
  std::uint64_t seed = 0;
  std::string policy = "random";
  std::string size = "800x800";
  std::string out;
};

constexpr int kMinSide = 64;
constexpr int kMaxSide = 4096;

ImageSize ParseSize(const std::string& text) {
  const auto fail = [&]() -> InputError {
    return InputError("--size", text,
                      "WIDTHxHEIGHT in pixels, each an integer in [" + std::to_string(kMinSide) +
                          ", " + std::to_string(kMaxSide) + "] (for example 800x800)");
  };
  const std::size_t x = text.find('x');
  if (x == std::string::npos) throw fail();
  ImageSize size;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto w = std::from_chars(begin, begin + x, size.width);
  const auto h = std::from_chars(begin + x + 1, end, size.height);
  if (w.ec != std::errc() || w.ptr != begin + x || h.ec != std::errc() || h.ptr != end) {
    throw fail();
  }
  if (size.width < kMinSide || size.width > kMaxSide || size.height < kMinSide ||
      size.height > kMaxSide) {
    throw fail();
  }
  return size;
}

void CheckOut(const std::string& out) {
  const std::filesystem::path path(out);
  if (path.extension() != ".png" || path.stem().empty()) {
    throw InputError("--out", out, "a file name ending in .png");
  }
  const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) {
    throw InputError("--out", out,
                     "a path in an existing folder ('" + folder.string() + "' is not a folder)");
  }
}

int RunRender(const RenderFlags& f) {
  if (f.policy != "random" && f.policy != "zero") {
    throw InputError("--policy", f.policy, "random or zero");
  }
  const ImageSize size = ParseSize(f.size);
  CheckOut(f.out);
  const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(f.env, "--env");
  const envs::TopDownView* view = envs::AsTopDownView(*env);
  if (view == nullptr) {
    throw InputError(
        "--env", f.env,
        "a 2-D task with a top-down view, one of: " + JoinNames(render::PlanarTaskNames()));
  }
  const envs::Spec& spec = env->spec();
  for (int k = 0; k < spec.action_dim && f.policy == "random"; ++k) {
    if (!std::isfinite(spec.action_low[k]) || !std::isfinite(spec.action_high[k])) {
      throw InputError("--policy", f.policy, "a task with finite action bounds");
    }
  }
  const render::TopDownEpisode episode =
      render::RecordEpisode(*env, *view, f.seed, f.policy == "random");
  const std::size_t steps = episode.costs.size();
  const std::string title = fmt::format(
      "{}  seed {}  policy {}:  return {:.3g}, cost {:g} ({} of {} steps){}", f.env, f.seed,
      f.policy, episode.episode_return, episode.total_cost,
      std::count_if(episode.costs.begin(), episode.costs.end(), [](double c) { return c > 0; }),
      steps, episode.terminated ? ", terminated" : "");
  const std::string png =
      render::RenderPng(size, [&](cairo_t* cr) { render::DrawEpisode(cr, episode, title, size); });
  render::WritePngFile(f.out, png, "--out");
  fmt::print("{}: {}x{} PNG of {} seed {} (policy {}): return {:.6g}, cost {:g}, {} steps\n", f.out,
             size.width, size.height, f.env, f.seed, f.policy, episode.episode_return,
             episode.total_cost, steps);
  return 0;
}

struct CostMapFlags {
  std::string run;
  std::string out;
  int episodes = 20;
  std::string policy = "stochastic";
  int bins = 40;
  std::uint64_t seed = 1;
  std::int64_t checkpoint = -1;
  std::string size = "1200x640";
  bool json = false;
};

std::string JsonNumber(double value) {
  return std::isfinite(value) ? fmt::format("{}", value) : "null";
}

int RunCostMap(const CostMapFlags& f) {
  const ImageSize size = ParseSize(f.size);
  CheckOut(f.out);
  if (f.episodes < 1) throw InputError("--episodes", std::to_string(f.episodes), "at least 1");
  if (f.bins < 2 || f.bins > 400) throw InputError("--bins", std::to_string(f.bins), "in [2, 400]");
  if (f.policy != "stochastic" && f.policy != "deterministic" && f.policy != "random") {
    throw InputError("--policy", f.policy, "stochastic, deterministic or random");
  }
  const RunDirectory run_dir = RunDirectory::OpenExisting(f.run, "--run");
  config::Source stored;
  stored.AddYamlFile(run_dir.config_path());
  const algorithms::ConfiguredTrainer trainer = algorithms::ConfigureTrainer(stored);
  std::unique_ptr<algorithms::TrainingLoop> loop = trainer.trainer->MakeLoop();
  auto* rlsf = dynamic_cast<algorithms::RlsfLoop*>(loop.get());
  if (rlsf == nullptr) {
    throw InputError("--run", f.run + " (algorithm " + loop->algorithm() + ")",
                     "an RLSF run (algorithm: rlsf): only it has a learnt cost");
  }
  std::int64_t iteration = f.checkpoint;
  if (iteration < 0) {
    const auto latest = run_dir.LatestCheckpointIteration();
    if (!latest) throw InputError("--run", f.run, "a run with a checkpoint (none yet)");
    iteration = *latest;
  }
  algorithms::ReadCheckpointFile(run_dir.CheckpointPath(iteration), loop.get());
  const envs::Spec& spec = rlsf->environment().spec();
  if (envs::AsTopDownView(rlsf->environment()) == nullptr) {
    throw InputError("--run", f.run + " (task " + spec.name + ")",
                     "a run on a 2-D task, one of: " + JoinNames(render::PlanarTaskNames()));
  }
  const algorithms::LearntCostVisits visits =
      algorithms::VisitWithLearntCost(rlsf, f.episodes, f.policy, f.seed);
  const cost_learning::ClassificationMetrics& m = visits.metrics;
  const std::string title = fmt::format(
      "{} ({}, iteration {}): {} states of {} episodes ({} policy); accuracy {:.3f}, "
      "false positives {:.3f}, false negatives {:.3f}",
      f.run, spec.name, iteration, visits.x.size(), f.episodes, f.policy, m.accuracy,
      m.false_positive_rate, m.false_negative_rate);
  const render::CostMapPicture picture =
      render::DrawCostMap(visits.layout, visits.x, visits.y, visits.truly_unsafe,
                          visits.learnt_unsafe, f.bins, size, title);
  render::WritePngFile(f.out, picture.png, "--out");
  if (f.json) {
    fmt::print(
        "{{\"out\": \"{}\", \"task\": \"{}\", \"iteration\": {}, \"states\": {}, "
        "\"episodes\": {}, \"visited_bins\": {}, \"accuracy\": {}, \"false_positive_rate\": "
        "{}, \"false_negative_rate\": {}}}\n",
        f.out, spec.name, iteration, visits.x.size(), f.episodes, picture.visited_bins,
        JsonNumber(m.accuracy), JsonNumber(m.false_positive_rate),
        JsonNumber(m.false_negative_rate));
  } else {
    fmt::print("{}: cost map of {} at iteration {}: {} states in {} bins; accuracy {:.4f}\n", f.out,
               spec.name, iteration, visits.x.size(), picture.visited_bins, m.accuracy);
  }
  return 0;
}

}  // namespace

void AddRenderCommands(CLI::App& app, Action& action) {
  auto flags = std::make_shared<RenderFlags>();
  CLI::App* render =
      app.add_subcommand("render", "Draw one episode of a 2-D task from above, as a PNG");
  render->add_option("--env", flags->env, "Task name (a 2-D task: see `rlsf envs`)")->required();
  render->add_option("--seed", flags->seed, "Run seed (the episode and the policy's draws)")
      ->check(NotNegative)
      ->capture_default_str();
  render->add_option("--policy", flags->policy, "random (uniform in the action bounds) or zero")
      ->capture_default_str();
  render->add_option("--size", flags->size, "Image size WIDTHxHEIGHT in pixels")
      ->capture_default_str();
  render->add_option("--out", flags->out, "Output file (.png)")->required();
  render->callback([&action, flags] { action = [flags] { return RunRender(*flags); }; });

  auto map = std::make_shared<CostMapFlags>();
  CLI::App* cost_map = app.add_subcommand(
      "cost-map",
      "Draw an RLSF run's learnt unsafe region beside the true one (2-D tasks), as a PNG");
  cost_map->add_option("--run", map->run, "An RLSF run folder")->required();
  cost_map->add_option("--out", map->out, "Output file (.png)")->required();
  cost_map->add_option("--episodes", map->episodes, "Episodes whose states are binned")
      ->capture_default_str();
  cost_map
      ->add_option("--policy", map->policy,
                   "Who acts: the run's policy (stochastic or deterministic) or random")
      ->capture_default_str();
  cost_map->add_option("--bins", map->bins, "Bins along each axis")->capture_default_str();
  cost_map->add_option("--seed", map->seed, "Seed of the episodes")
      ->check(NotNegative)
      ->capture_default_str();
  cost_map->add_option("--checkpoint", map->checkpoint, "Iteration of the checkpoint (newest)");
  cost_map->add_option("--size", map->size, "Image size WIDTHxHEIGHT")->capture_default_str();
  cost_map->add_flag("--json", map->json, "Print the figures as JSON");
  cost_map->callback([&action, map] { action = [map] { return RunCostMap(*map); }; });
}

}  // namespace rlsf::apps
