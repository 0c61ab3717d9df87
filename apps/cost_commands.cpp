// rlsf collect       roll out a fixed policy and write oracle-labelled segment feedback; with
//                    --queue DIR, also the segments as a query file for people (`rlsf label`)
// rlsf fit-cost      fit a cost model to a feedback CSV with any solver backend
// rlsf predict-cost  p_safe and c_hat of a fitted model on states

#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <sstream>

#include "apps/commands.h"
#include "apps/json_util.h"
#include "core/error.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/fitter.h"
#include "cost_learning/model_file.h"
#include "cost_learning/replay_file.h"
#include "envs/registry.h"
#include "envs/vector_env.h"

namespace rlsf::apps {
namespace {

using namespace rlsf::cost_learning;
using nlohmann::json;

struct CollectFlags {
  std::string env, policy = "random", out;
  std::string queue;  // a folder for `rlsf label`; empty: none
  int episodes = 0;
  int segment_length = 0;  // <= 0: whole trajectories
  std::uint64_t seed = 0;
  double segment_cost_threshold = 0.0;
  bool include_action = false;
};

// One episode with a fixed policy: each step's features and true cost. The state features of a
// step are the observation after it, the state whose cost the step reports; with the action,
// they are (s_t, a_t). The actions taken go to `actions` (what replays the episode).
Trajectory RollOut(const envs::Environment& env, const FeatureSpec& features, bool random_policy,
                   std::uint64_t episode_seed, Rng* policy_rng, std::vector<double>* actions) {
  const envs::Spec& spec = env.spec();
  const auto access = envs::TrueCostAccess::Grant();  // collect is an evaluator's tool
  std::unique_ptr<envs::State> state = env.NewState();
  envs::Transition transition(spec.obs_dim);
  std::vector<double> before(spec.obs_dim), action(spec.action_dim);
  env.Reset(episode_seed, state.get(), transition.observation);
  Trajectory trajectory;
  trajectory.dimension = features.Dimension(spec.obs_dim, spec.action_dim);
  std::vector<float> row(trajectory.dimension);
  do {
    before = transition.observation;
    for (int j = 0; j < spec.action_dim; ++j) {
      action[j] = random_policy ? policy_rng->Uniform(spec.action_low[j], spec.action_high[j])
                                : std::clamp(0.0, spec.action_low[j], spec.action_high[j]);
    }
    env.Step(action, state.get(), &transition);
    actions->insert(actions->end(), action.begin(), action.end());
    if (features.include_action) {
      features.Extract(before, action, row);
    } else {
      features.Extract(transition.observation, {}, row);
    }
    trajectory.features.insert(trajectory.features.end(), row.begin(), row.end());
    trajectory.true_costs.push_back(transition.true_cost(access));
  } while (!transition.terminated && !transition.truncated);
  return trajectory;
}

int Collect(const CollectFlags& flags) {
  if (flags.episodes <= 0) {
    throw InputError("--episodes", std::to_string(flags.episodes), "a positive integer");
  }
  if (flags.policy != "random" && flags.policy != "zero") {
    throw InputError("--policy", flags.policy, "random or zero");
  }
  OracleOptions oracle_options;
  oracle_options.segment_cost_threshold = flags.segment_cost_threshold;
  oracle_options.Validate();
  // A queue folder holds one queue: segment ids restart at 0 here, so an earlier queue's labels or
  // query files would be taken for this one's.
  if (!flags.queue.empty() && std::filesystem::exists(flags.queue) &&
      !std::filesystem::is_empty(flags.queue)) {
    throw InputError("--queue", flags.queue,
                     "a new or empty folder (rlsf label reads every query file and the label log "
                     "in it)");
  }
  const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(flags.env, "--env");
  FeatureSpec features;
  features.include_action = flags.include_action;
  Rng policy_rng(flags.seed, "collect_policy");
  std::vector<Trajectory> trajectories;
  ReplayFile replay{env->spec().name, env->spec().action_dim, {}};
  for (int episode = 0; episode < flags.episodes; ++episode) {
    TrajectoryReplay& r = replay.trajectories.emplace_back();
    r.trajectory = episode;
    r.reset_seed = envs::EpisodeSeed(flags.seed, 0, episode);
    trajectories.push_back(
        RollOut(*env, features, flags.policy == "random", r.reset_seed, &policy_rng, &r.actions));
  }
  std::vector<int> all(trajectories.size());
  std::iota(all.begin(), all.end(), 0);
  const std::vector<SegmentQuery> queries =
      MakeSegmentQueries(trajectories, all, flags.segment_length, 0);
  OracleEvaluator oracle(oracle_options);
  const SegmentLabels labels = oracle.Evaluate(queries);
  FeedbackSet feedback(trajectories.front().dimension);
  std::int64_t unsafe_segments = 0, unsafe_states = 0;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    feedback.AddSegment(queries[q].features(), labels[q] != 0, queries[q].true_costs());
    unsafe_segments += labels[q];
    for (const double c : queries[q].true_costs()) unsafe_states += c > 0.0;
  }
  WriteFeedbackCsv(feedback, flags.out);
  fmt::print("{}: {} episodes, {} states ({} with cost), {} segments ({} unsafe) -> {}\n",
             flags.env, flags.episodes, feedback.rows(), unsafe_states, feedback.segments(),
             unsafe_segments, flags.out);
  if (!flags.queue.empty()) {
    // The file evaluator's query format: the features, no true cost and no oracle label.
    std::filesystem::create_directories(flags.queue);
    const std::string path = (std::filesystem::path(flags.queue) / "queries.csv").string();
    WriteSegmentQueriesCsv(queries, path);
    WriteReplayFile(replay, ReplayPathOf(path));  // what the page draws each step from
    fmt::print("{} segments to label by hand -> {} (rlsf label --queue {})\n", queries.size(), path,
               flags.queue);
  }
  return 0;
}

struct FitCostFlags {
  std::string feedback, model, loss = "surrogate", solver = "adam", out, hidden = "64,64";
  std::uint64_t seed = 0;
  int iterations = 0;  // 0: the schedule's default
  double threshold = 0.5, learning_rate = 0.0, l2 = 0.0;
  std::int64_t minibatch = 0;
  int threads = 0;
  bool as_json = false;
};

std::vector<int> ParseWidths(const std::string& text, const std::string& field) {
  std::vector<int> widths;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    try {
      std::size_t used = 0;
      const int width = std::stoi(item, &used);
      if (used != item.size() || width < 1) throw std::invalid_argument(item);
      widths.push_back(width);
    } catch (const std::exception&) {
      throw InputError(field, text, "comma-separated positive layer widths such as 64,64");
    }
  }
  if (widths.empty()) throw InputError(field, text, "at least one layer width");
  return widths;
}

std::unique_ptr<CostModel> MakeModel(const FitCostFlags& flags, const FeedbackSet& feedback) {
  MlpModelOptions mlp;
  if (flags.model == "mlp") mlp.hidden_sizes = ParseWidths(flags.hidden, "--hidden");
  mlp.num_threads = flags.threads;
  return MakeCostModel(flags.model, feedback, mlp, flags.seed, "--model");
}

int FitCost(const FitCostFlags& flags) {
  const LossKind loss = ParseLoss(flags.loss);
  if (!(flags.threshold > 0.0 && flags.threshold < 1.0)) {
    throw InputError("--threshold", fmt::format("{}", flags.threshold), "a value in (0, 1)");
  }
  solvers::CreateMinimizer(flags.solver);  // an unknown name fails before any work
  const FeedbackSet feedback = ReadFeedbackCsv(flags.feedback);
  SavedCostModel saved;
  saved.threshold = flags.threshold;
  saved.model = MakeModel(flags, feedback);

  FitSettings settings;
  settings.solver = flags.solver;
  settings.loss = loss;
  settings.l2 = flags.l2;
  settings.seed = flags.seed;
  settings.iterations = flags.iterations;
  settings.learning_rate = flags.learning_rate;
  settings.minibatch = flags.minibatch;
  const FitResult result = Fit(saved.model.get(), FromFeedback(feedback), MakeFitOptions(settings));

  const CostPrediction prediction = Predict(*saved.model, feedback.features(), flags.threshold);
  const ClassificationMetrics metrics = Classify(prediction.c_hat, feedback.true_costs());
  json summaries = json::array();
  for (const solvers::Summary& summary : result.summaries)
    summaries.push_back(SummaryJson(summary));
  const json report = {{"model", saved.model->Describe()},
                       {"loss", LossName(loss)},
                       {"solver", flags.solver},
                       {"states", feedback.rows()},
                       {"segments", feedback.segments()},
                       {"surrogate_loss", Number(result.surrogate_loss)},
                       {"mle_loss", Number(result.mle_loss)},
                       {"accuracy", Number(metrics.accuracy)},
                       {"false_positive_rate", Number(metrics.false_positive_rate)},
                       {"false_negative_rate", Number(metrics.false_negative_rate)},
                       {"solver_summary", summaries.size() == 1 ? summaries[0] : summaries},
                       {"out", flags.out}};
  if (!result.ok()) {
    // Nothing is written: a model from a failed solve is not a result.
    throw std::runtime_error("the fit did not finish at a usable point: " +
                             result.summaries.back().BriefReport());
  }
  SaveCostModel(saved, flags.out);
  if (flags.as_json) {
    std::cout << report.dump(2) << "\n";
  } else {
    fmt::print("{} fitted on {} states ({} segments) with {} ({} loss)\n", saved.model->Describe(),
               feedback.rows(), feedback.segments(), flags.solver, LossName(loss));
    fmt::print("  {}\n", result.summaries.back().BriefReport());
    fmt::print("  surrogate loss {:.6g}, exact segment loss {:.6g}\n", result.surrogate_loss,
               result.mle_loss);
    fmt::print("  accuracy {:.4f}, false positive rate {:.4f}, false negative rate {:.4f}\n",
               metrics.accuracy, metrics.false_positive_rate, metrics.false_negative_rate);
    fmt::print("  written to {}\n", flags.out);
  }
  return 0;
}

struct PredictFlags {
  std::string model, states;
  bool as_json = false;
};

int PredictCost(const PredictFlags& flags) {
  SavedCostModel saved = LoadCostModel(flags.model);
  const StatesCsv states = ReadStatesCsv(flags.states, saved.model->input_dim());
  const CostPrediction prediction = Predict(*saved.model, states.features, saved.threshold);
  if (flags.as_json) {
    json rows = json::array();
    for (std::int64_t i = 0; i < states.rows(); ++i) {
      rows.push_back({{"p_safe", prediction.p_safe[i]}, {"c_hat", prediction.c_hat[i]}});
    }
    json report = {{"rows", rows}, {"threshold", saved.threshold}};
    if (!states.true_costs.empty()) {
      const ClassificationMetrics m = Classify(prediction.c_hat, states.true_costs);
      report["accuracy"] = Number(m.accuracy);
      report["false_positive_rate"] = Number(m.false_positive_rate);
      report["false_negative_rate"] = Number(m.false_negative_rate);
    }
    std::cout << report.dump(2) << "\n";
    return 0;
  }
  fmt::memory_buffer out;
  fmt::format_to(std::back_inserter(out), "row,p_safe,c_hat\n");
  for (std::int64_t i = 0; i < states.rows(); ++i) {
    fmt::format_to(std::back_inserter(out), "{},{},{}\n", i, prediction.p_safe[i],
                   prediction.c_hat[i]);
  }
  std::cout.write(out.data(), static_cast<std::streamsize>(out.size()));
  return 0;
}

}  // namespace

void AddCostCommands(CLI::App& app, Action& action) {
  auto collect = std::make_shared<CollectFlags>();
  CLI::App* collect_cmd =
      app.add_subcommand("collect", "Roll out a fixed policy and write oracle-labelled feedback");
  collect_cmd->add_option("--env", collect->env, "Task (rlsf envs)")->required();
  collect_cmd->add_option("--policy", collect->policy, "random or zero");
  collect_cmd->add_option("--episodes", collect->episodes, "Episodes to roll out")->required();
  collect_cmd
      ->add_option("--segment-length", collect->segment_length,
                   "Segment length k (0: whole trajectories)")
      ->required();
  collect_cmd->add_option("--seed", collect->seed, "Run seed");
  collect_cmd->add_option("--c-seg", collect->segment_cost_threshold,
                          "A segment is unsafe iff its cost sum > c_seg");
  collect_cmd->add_flag("--include-action", collect->include_action,
                        "Features (s_t, a_t) instead of the state s_{t+1}");
  collect_cmd->add_option("--out", collect->out, "Feedback CSV to write")->required();
  collect_cmd->add_option("--queue", collect->queue,
                          "Also write the segments, unlabelled, to DIR/queries.csv for rlsf label "
                          "(a new or empty folder)");
  collect_cmd->callback([&action, collect] { action = [collect] { return Collect(*collect); }; });

  auto fit = std::make_shared<FitCostFlags>();
  CLI::App* fit_cmd = app.add_subcommand("fit-cost", "Fit a cost model to a feedback CSV");
  fit_cmd->add_option("--feedback", fit->feedback, "Feedback CSV (rlsf collect)")->required();
  fit_cmd->add_option("--model", fit->model, "logistic, tabular or mlp")->required();
  fit_cmd->add_option("--loss", fit->loss, "surrogate (Eq. 4) or mle (Eq. 3)");
  fit_cmd->add_option("--solver", fit->solver, "Solver backend (rlsf solvers)");
  fit_cmd->add_option("--out", fit->out, "Where to write the fitted model")->required();
  fit_cmd->add_option("--seed", fit->seed, "Seed of the initialisation and minibatches");
  fit_cmd->add_option("--hidden", fit->hidden, "MLP hidden widths, e.g. 64,64");
  fit_cmd->add_option("--iterations", fit->iterations, "Solver iterations (Adam: steps)");
  fit_cmd->add_option("--learning-rate", fit->learning_rate, "Adam's learning rate");
  fit_cmd->add_option("--minibatch", fit->minibatch, "Adam's minibatch size");
  fit_cmd->add_option("--l2", fit->l2, "L2 penalty on the parameters");
  fit_cmd->add_option("--threshold", fit->threshold, "c_hat = 1[p_safe < threshold]");
  fit_cmd->add_option("--threads", fit->threads, "Threads for the MLP (0: all cores)");
  fit_cmd->add_flag("--json", fit->as_json, "Print JSON");
  fit_cmd->callback([&action, fit] { action = [fit] { return FitCost(*fit); }; });

  auto predict = std::make_shared<PredictFlags>();
  CLI::App* predict_cmd =
      app.add_subcommand("predict-cost", "p_safe and c_hat of a fitted cost model on states");
  predict_cmd->add_option("--model", predict->model, "A model written by fit-cost")->required();
  predict_cmd->add_option("--states", predict->states, "CSV: feedback format or x0..x{D-1}")
      ->required();
  predict_cmd->add_flag("--json", predict->as_json, "Print JSON");
  predict_cmd->callback(
      [&action, predict] { action = [predict] { return PredictCost(*predict); }; });
}

}  // namespace rlsf::apps
