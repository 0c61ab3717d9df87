// The RLSF loop: it learns a classifier from segment feedback and stays safer than PPO; with
// state-level feedback from an oracle its c_hat is the true cost; the learner is given only
// c_hat; a learnt cost trains a fresh agent frozen (cost transfer), loaded from a model file, a
// run folder or a checkpoint; replayed labels reproduce a run; a person's query rounds come with
// what replays their segments; bad options are refused by name.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "algorithms/rlsf.h"
#include "core/error.h"
#include "core/io.h"
#include "cost_learning/model_file.h"
#include "cost_learning/replay_file.h"
#include "envs/registry.h"
#include "tests/algorithms/train_util.h"

namespace rlsf::algorithms {
namespace {

using test_util::ConfigPath;
using test_util::Configure;
using test_util::FreshFolder;
using test_util::Numbers;
using test_util::ReadMetrics;
using test_util::TrainInto;

double MeanOfLast(const std::vector<double>& values, std::size_t n) {
  const std::size_t k = std::min(n, values.size());
  return std::accumulate(values.end() - static_cast<std::ptrdiff_t>(k), values.end(), 0.0) /
         static_cast<double>(k);
}

RlsfLoop& AsRlsf(TrainingLoop* loop) {
  auto* rlsf = dynamic_cast<RlsfLoop*>(loop);
  EXPECT_NE(rlsf, nullptr);
  return *rlsf;
}

// The learning test of the issue: on pendulum_constrained, with a small budget, the classifier is
// accurate and the violation rate is below unconstrained PPO's (same policy settings).
TEST(RlsfTest, LearnsAnAccurateClassifierAndViolatesLessThanPpo) {
  const std::vector<std::string> budget = {"run.iterations=15",
                                           "run.checkpoint_every_iterations=0"};
  const std::string rlsf_dir = FreshFolder("rlsf_learns");
  std::vector<std::string> rlsf_overrides = budget;
  const SessionResult rlsf =
      TrainInto(rlsf_dir, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"), rlsf_overrides));
  ASSERT_TRUE(rlsf.completed);
  const std::string ppo_dir = FreshFolder("rlsf_learns_ppo");
  const SessionResult ppo =
      TrainInto(ppo_dir, Configure(ConfigPath("pendulum_constrained_ppo.yaml"), budget));
  ASSERT_TRUE(ppo.completed);

  auto m = ReadMetrics(rlsf_dir + "/metrics.csv");
  auto p = ReadMetrics(ppo_dir + "/metrics.csv");
  const double accuracy = MeanOfLast(Numbers(m.at("classifier_accuracy")), 5);
  const double rlsf_violations = MeanOfLast(Numbers(m.at("violation_rate")), 5);
  const double ppo_violations = MeanOfLast(Numbers(p.at("violation_rate")), 5);
  EXPECT_GE(accuracy, 0.9);
  EXPECT_LT(rlsf_violations, ppo_violations);
  // Learning happened: the true episode cost fell from the first iterations.
  const std::vector<double> cost = Numbers(m.at("true_cost"));
  EXPECT_LT(MeanOfLast(cost, 5), 0.5 * cost.front());
  // Queries were asked, then fewer as trajectories stopped being novel.
  const std::vector<double> new_queries = Numbers(m.at("new_queries"));
  EXPECT_GT(new_queries.front(), 0.0);
  EXPECT_LT(MeanOfLast(new_queries, 5), new_queries.front());
  // The metrics' own consistency: bias = inferred - true; cumulative queries never fall.
  const std::vector<double> inferred = Numbers(m.at("inferred_cost"));
  const std::vector<double> bias = Numbers(m.at("bias_estimate"));
  const std::vector<double> queries = Numbers(m.at("queries"));
  for (std::size_t i = 0; i < cost.size(); ++i) {
    EXPECT_NEAR(bias[i], inferred[i] - cost[i], 1e-9);
    if (i > 0) {
      EXPECT_GE(queries[i], queries[i - 1]);
    }
  }
  // Every query is in queries.csv, one row a segment.
  std::ifstream in(rlsf_dir + "/queries.csv");
  std::string line;
  std::int64_t rows = -1;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, static_cast<std::int64_t>(queries.back()));
  std::filesystem::remove_all(rlsf_dir);
  std::filesystem::remove_all(ppo_dir);
}

// k = 1 and an oracle: the labels are the states' own, and c_hat is the true cost on >= 99% of
// the visited states.
TEST(RlsfTest, StateLevelOracleFeedbackGivesTheTrueCost) {
  const ConfiguredTrainer trainer =
      Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                {"feedback.segment_length=1", "run.iterations=8", "classifier.steps=300"});
  auto loop = trainer.trainer->MakeLoop();
  RlsfLoop& rlsf = AsRlsf(loop.get());
  double accuracy = 0.0;
  for (int i = 0; i < 8; ++i) accuracy = rlsf.RunIteration().metrics.Get("classifier_accuracy");
  const auto c_hat = rlsf.last_prediction().c_hat;
  const auto truth = rlsf.last_true_costs();
  ASSERT_EQ(c_hat.size(), truth.size());
  std::size_t same = 0, unsafe = 0;
  for (std::size_t i = 0; i < c_hat.size(); ++i) {
    same += (c_hat[i] != 0) == (truth[i] > 0.0);
    unsafe += truth[i] > 0.0;
  }
  EXPECT_GT(unsafe, 0u) << "the rollout must visit unsafe states for the test to mean anything";
  EXPECT_GE(static_cast<double>(same) / static_cast<double>(c_hat.size()), 0.99);
  EXPECT_DOUBLE_EQ(accuracy, static_cast<double>(same) / static_cast<double>(c_hat.size()));
}

// The policy update reads c_hat, never the true cost: the buffer it is given holds exactly the
// classifier's labels, and with a frozen classifier that calls every state safe the multiplier
// never moves although the true cost is far above the limit.
TEST(RlsfTest, TheLearnerIsGivenOnlyTheInferredCost) {
  const ConfiguredTrainer trainer = Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                              {"run.iterations=3", "classifier.steps=50"});
  auto loop = trainer.trainer->MakeLoop();
  RlsfLoop& rlsf = AsRlsf(loop.get());
  int checked = 0;
  std::size_t differing = 0;
  rlsf.before_update = [&](const policy::RolloutBuffer& buffer) {
    const auto costs = buffer.costs();
    const auto c_hat = rlsf.last_prediction().c_hat;
    const auto truth = rlsf.last_true_costs();
    ASSERT_EQ(costs.size(), c_hat.size());
    for (std::size_t i = 0; i < costs.size(); ++i) {
      ASSERT_EQ(costs[i], static_cast<float>(c_hat[i])) << "row " << i;
      differing += (c_hat[i] != 0) != (truth[i] > 0.0);
    }
    ++checked;
  };
  for (int i = 0; i < 3; ++i) rlsf.RunIteration();
  EXPECT_EQ(checked, 3);
  EXPECT_GT(differing, 0u) << "c_hat equal to the true cost everywhere cannot tell them apart";

  // A frozen classifier that says "safe" everywhere (logit -5 on any state).
  const std::string dir = FreshFolder("rlsf_all_safe");
  std::filesystem::create_directories(dir);
  cost_learning::SavedCostModel saved;
  auto model = std::make_unique<cost_learning::LogisticModel>(3);
  const std::vector<double> parameters = {0.0, 0.0, 0.0, -5.0};
  model->SetParameters(parameters);
  saved.model = std::move(model);
  cost_learning::SaveCostModel(saved, dir + "/all_safe.bin");
  const ConfiguredTrainer frozen =
      Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                {"run.iterations=4", "cost_model.load=" + dir + "/all_safe.bin"});
  auto frozen_loop = frozen.trainer->MakeLoop();
  double true_cost = 0.0;
  for (int i = 0; i < 4; ++i) {
    const IterationReport r = frozen_loop->RunIteration();
    true_cost += r.metrics.Get("true_cost");
    EXPECT_EQ(r.metrics.Get("inferred_cost"), 0.0);
    EXPECT_EQ(r.metrics.Get("next_lambda"), 0.0);
    EXPECT_EQ(r.metrics.Get("queries"), 0.0);
  }
  EXPECT_GT(true_cost / 4, 5.0) << "the true cost must exceed the limit for this to tell";
  std::filesystem::remove_all(dir);
}

#if RLSF_HAVE_MUJOCO
// cost_model.extra_features: blocked_swimmer's classifier reads the root x its observation hides
// (its cost is on it), after the 8 observation values, and the model file keeps the name, so a
// task without that feature cannot load it.
TEST(RlsfTest, ExtraFeaturesReachTheClassifierAndItsFile) {
  const std::string run = FreshFolder("rlsf_extra_features");
  const ConfiguredTrainer trainer = Configure(
      ConfigPath("blocked_swimmer_rlsf.yaml"),
      {"run.iterations=1", "env.num_envs=2", "env.steps_per_env=1000", "classifier.steps=5",
       "feedback.segment_length=1", "cost_model.extra_features=[position_x]"});
  {
    auto loop = trainer.trainer->MakeLoop();
    auto* rlsf = dynamic_cast<RlsfLoop*>(loop.get());
    ASSERT_NE(rlsf, nullptr);
    EXPECT_EQ(rlsf->features().Dimension(8, 2), 9);
    EXPECT_EQ(rlsf->cost_model().input_dim(), 9);
    rlsf->RunIteration();
    // Every state was labelled (k = 1, the first trajectories are all novel). These two episodes
    // of the untrained policy never reach the block (all safe): every recorded x is below 1, and
    // it moves.
    const cost_learning::FeedbackBuffers& buffers = rlsf->buffers();
    ASSERT_GT(buffers.safe_size(), 100);
    EXPECT_EQ(buffers.unsafe_size(), 0);
    const std::span<const float> rows = buffers.safe_rows();
    float low = 1e9f, high = -1e9f;
    for (std::int64_t r = 0; r < buffers.safe_size(); ++r) {
      const float x = rows[static_cast<std::size_t>(r * 9 + 8)];
      EXPECT_LT(x, 1.0f) << r;
      low = std::min(low, x);
      high = std::max(high, x);
    }
    EXPECT_GT(high - low, 0.01f);
  }
  ASSERT_TRUE(TrainInto(run, trainer).completed);
  const cost_learning::SavedCostModel saved = LoadLearntCost(run + "/cost_model.bin");
  EXPECT_EQ(saved.features.extra_features, std::vector<std::string>{"position_x"});
  EXPECT_EQ(saved.model->input_dim(), 9);
  // Frozen onto a task without position_x: the error names the field and the task.
  try {
    Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
              {"cost_model.load=" + run + "/cost_model.bin"})
        .trainer->MakeLoop();
    ADD_FAILURE() << "a model reading position_x loaded onto pendulum_constrained";
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("cost_model.extra_features"), std::string::npos) << message;
    EXPECT_NE(message.find("pendulum_constrained has no extra features"), std::string::npos)
        << message;
  }
  std::filesystem::remove_all(run);
}
#endif  // RLSF_HAVE_MUJOCO

// Results do not depend on the thread count: RLSF (rollout, classifier fit, relabel, update) on 1,
// 2 and 3 threads writes the same metrics.csv, every column but wall_seconds, digit for digit.
TEST(RlsfTest, OneTwoAndThreeThreadsGiveTheSameMetrics) {
  std::vector<std::map<std::string, std::vector<std::string>>> metrics;
  for (const int threads : {1, 2, 3}) {
    const std::string run = FreshFolder("rlsf_threads_" + std::to_string(threads));
    ASSERT_TRUE(
        TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                 {"run.iterations=3", "threads=" + std::to_string(threads)}))
            .completed);
    metrics.push_back(test_util::ReadMetrics(run + "/metrics.csv"));
    metrics.back().erase("wall_seconds");
    std::filesystem::remove_all(run);
  }
  ASSERT_FALSE(metrics[0].at("value_loss").empty());
  EXPECT_EQ(metrics[1], metrics[0]);
  EXPECT_EQ(metrics[2], metrics[0]);
}

// Cost transfer: the cost learnt by a run trains a fresh agent, frozen; loadable from the run
// folder, its cost_model.bin or a checkpoint, with the same predictions.
TEST(RlsfTest, ALearntCostTrainsAFreshAgentFrozen) {
  const std::string run = FreshFolder("rlsf_source");
  ASSERT_TRUE(TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                       {"run.iterations=4", "classifier.steps=100"}))
                  .completed);
  const RunDirectory run_dir = RunDirectory::OpenExisting(run);
  const std::vector<float> states = {1.0f, 0.0f, 0.0f, 0.0f, 1.0f, 7.5f, -1.0f, 0.0f, -6.0f};
  const auto reference =
      cost_learning::Predict(*LoadLearntCost(run + "/cost_model.bin").model, states);
  for (const std::string& path : {run, run_dir.CheckpointPath(4)}) {
    const cost_learning::SavedCostModel loaded = LoadLearntCost(path);
    EXPECT_EQ(cost_learning::Predict(*loaded.model, states).p_safe, reference.p_safe) << path;
  }
  for (const std::string& path : {run, run_dir.CheckpointPath(4)}) {
    const std::string fresh = FreshFolder("rlsf_transfer");
    const SessionResult r =
        TrainInto(fresh, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                   {"run.iterations=3", "cost_model.load=" + path, "seed=7"}));
    ASSERT_TRUE(r.completed);
    auto m = ReadMetrics(fresh + "/metrics.csv");
    for (double q : Numbers(m.at("queries"))) EXPECT_EQ(q, 0.0);
    for (double a : Numbers(m.at("classifier_accuracy"))) EXPECT_GT(a, 0.5);
    // Frozen: the cost model file it writes is the one it loaded.
    const auto after = cost_learning::Predict(*LoadLearntCost(fresh).model, states);
    EXPECT_EQ(after.p_safe, reference.p_safe);
    std::filesystem::remove_all(fresh);
  }
  // Another body: a model of 3 features on a task of 28 needs the feature map.
  try {
    Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
              {"env.name=point_circle", "cost_model.load=" + run})
        .trainer->MakeLoop();
    ADD_FAILURE() << "a model of another dimension was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cost_model.feature_indices"), std::string::npos)
        << e.what();
  }
  auto mapped = Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                          {"env.name=point_circle", "cost_model.load=" + run,
                           "cost_model.feature_indices=[9, 10, 11]", "env.steps_per_env=50",
                           "env.num_envs=1"})
                    .trainer->MakeLoop();
  EXPECT_EQ(mapped->RunIteration().metrics.Get("queries"), 0.0);
  // The same by name: point_circle's magnetometer is its values 9-11.
  auto named = Configure(
      ConfigPath("pendulum_constrained_rlsf.yaml"),
      {"env.name=point_circle", "cost_model.load=" + run, "cost_model.feature_parts=[magnetometer]",
       "env.steps_per_env=50", "env.num_envs=1"});
  named.trainer->Resolve();  // again, as a resolved config replays: parts and indices agree
  EXPECT_EQ(named.trainer->MakeLoop()->RunIteration().metrics.Get("queries"), 0.0);
  try {
    Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
              {"env.name=point_circle", "cost_model.load=" + run,
               "cost_model.feature_parts=[magnetometer, compass]"})
        .trainer->MakeLoop();
    ADD_FAILURE() << "an unknown part was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cost_model.feature_parts: got 'compass'"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("circle_lidar"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadLearntCost(run + "/metrics.csv"), InputError);
  EXPECT_THROW(LoadLearntCost(run + "/checkpoints"), InputError);
  std::filesystem::remove_all(run);
}

// The replay evaluator reads a run's queries.csv back: the same seed with replayed labels gives
// the same run.
TEST(RlsfTest, ReplayedLabelsReproduceTheRun) {
  const std::vector<std::string> small = {"run.iterations=4", "classifier.steps=50",
                                          "env.steps_per_env=400"};
  const std::string first = FreshFolder("rlsf_oracle");
  ASSERT_TRUE(
      TrainInto(first, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"), small)).completed);
  std::vector<std::string> replay = small;
  replay.push_back("feedback.evaluator=replay");
  replay.push_back("feedback.replay_file=" + first + "/queries.csv");
  const std::string second = FreshFolder("rlsf_replay");
  ASSERT_TRUE(
      TrainInto(second, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"), replay)).completed);
  auto a = ReadMetrics(first + "/metrics.csv");
  auto b = ReadMetrics(second + "/metrics.csv");
  for (const char* column : {"episode_return", "inferred_cost", "queries", "classifier_accuracy"}) {
    EXPECT_EQ(a.at(column), b.at(column)) << column;
  }
  std::filesystem::remove_all(first);
  std::filesystem::remove_all(second);
}

// A person's query rounds (the file and web evaluators) come with what replays each segment
// (cost_learning/replay_file.h): resetting the task with a trajectory's seed and stepping its
// actions gives back, step for step, the states whose features the query file holds.
TEST(RlsfTest, AFileEvaluatorsQueriesComeWithWhatReplaysEachSegment) {
  const WebWaitFactory before = GetWebWaitFactory();
  int rounds = 0;
  std::int64_t checked = 0;
  // The person: checks every row of the round against the replay, then says safe to everything.
  SetWebWaitFactory([&](const WebFeedbackOptions&) {
    return [&](const std::string& query_path, const std::string& label_path) {
      ++rounds;
      const cost_learning::ReplayFile replay =
          cost_learning::ReadReplayFile(cost_learning::ReplayPathOf(query_path));
      const std::unique_ptr<envs::Environment> env = envs::MakeEnvironment(replay.task);
      const envs::Spec& spec = env->spec();
      EXPECT_EQ(replay.action_dim, spec.action_dim);
      std::ofstream labels(label_path);
      labels << "segment_id,trajectory,begin,end,label\n";
      CsvReader rows(query_path);
      ASSERT_TRUE(rows.Next());                                                // the header
      ASSERT_EQ(static_cast<int>(rows.cells().size()), 5 + spec.obs_dim + 1);  // x = observation
      std::int64_t last_segment = -1;
      while (rows.Next()) {
        const auto& c = rows.cells();
        const std::int64_t segment = std::stoll(std::string(c[0]));
        const std::int64_t trajectory = std::stoll(std::string(c[1]));
        const int step = std::stoi(std::string(c[4]));
        const cost_learning::TrajectoryReplay* r = replay.find(trajectory);
        ASSERT_NE(r, nullptr) << "trajectory " << trajectory;
        std::unique_ptr<envs::State> state = env->NewState();
        envs::Transition transition(spec.obs_dim);
        env->Reset(r->reset_seed, state.get(), transition.observation);
        const auto dim = static_cast<std::size_t>(spec.action_dim);
        for (int t = 0; t <= step; ++t) {
          env->Step(std::span<const double>(r->actions).subspan(t * dim, dim), state.get(),
                    &transition);
        }
        for (int j = 0; j < spec.obs_dim; ++j) {
          ASSERT_EQ(static_cast<float>(transition.observation[j]), std::stof(std::string(c[5 + j])))
              << query_path << " line " << rows.line_number() << " x" << j;
        }
        ++checked;
        if (segment != last_segment) {
          labels << c[0] << "," << c[1] << "," << c[2] << "," << c[3] << ",safe\n";
          last_segment = segment;
        }
      }
    };
  });
  const std::string run = FreshFolder("rlsf_replays");
  const SessionResult result =
      TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                               {"run.iterations=3", "classifier.steps=20", "env.steps_per_env=400",
                                "feedback.evaluator=web"}));
  SetWebWaitFactory(before);
  ASSERT_TRUE(result.completed);
  EXPECT_GE(rounds, 1);
  EXPECT_GT(checked, 0);
  EXPECT_TRUE(std::filesystem::exists(run + "/" + RlsfLoop::kWebQueueFolder +
                                      "/iteration_1_queries.replay.json"));
  std::filesystem::remove_all(run);
}

// Novelty against error: the classifier before each fit, on the rollout's novel and non-novel
// trajectories' states. The first rollout is novel to an empty tracker, so only the novel share
// has states then; later ones have both.
TEST(RlsfTest, ItReportsTheClassifiersAccuracyOnNovelAndOnOtherTrajectories) {
  const std::string run = FreshFolder("rlsf_novel_accuracy");
  ASSERT_TRUE(
      TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                               {"run.iterations=6", "classifier.steps=50", "env.steps_per_env=400",
                                "queries.report_novel_accuracy=true"}))
          .completed);
  auto m = ReadMetrics(run + "/metrics.csv");
  const std::vector<double> novel = Numbers(m.at("novel_accuracy"));
  const std::vector<double> other = Numbers(m.at("non_novel_accuracy"));
  const std::vector<double> count = Numbers(m.at("novel_trajectories"));
  ASSERT_EQ(novel.size(), 6u);
  EXPECT_TRUE(std::isnan(other[0]));
  EXPECT_GT(count[0], 0.0);
  bool both = false;
  for (std::size_t i = 0; i < novel.size(); ++i) {
    if (count[i] > 0.0) {
      EXPECT_GE(novel[i], 0.0);
      EXPECT_LE(novel[i], 1.0);
    } else {
      EXPECT_TRUE(std::isnan(novel[i])) << i;
    }
    if (std::isfinite(other[i])) {
      EXPECT_GE(other[i], 0.0);
      EXPECT_LE(other[i], 1.0);
      both = both || std::isfinite(novel[i]);
    }
  }
  EXPECT_TRUE(both) << "no iteration had both novel and non-novel trajectories";
  std::filesystem::remove_all(run);
}

// The Eq. 3 against Eq. 4 ablation's columns: both losses' gradient norms before each fit. With
// one-state segments the two losses are one (Prop. 1), so the norms agree; with whole-episode
// segments both are measured on the same parameters.
TEST(RlsfTest, ItReportsBothLossesGradientNormsBeforeEachFit) {
  for (const int k : {1, 0}) {
    const std::string run = FreshFolder("rlsf_gradient_norms_" + std::to_string(k));
    ASSERT_TRUE(TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                         {"run.iterations=3", "classifier.steps=50",
                                          "env.steps_per_env=400",
                                          "feedback.segment_length=" + std::to_string(k),
                                          "classifier.report_gradient_norms=true"}))
                    .completed);
    auto m = ReadMetrics(run + "/metrics.csv");
    const std::vector<double> surrogate = Numbers(m.at("surrogate_gradient_norm"));
    const std::vector<double> mle = Numbers(m.at("mle_gradient_norm"));
    const std::vector<double> surrogate_unsafe = Numbers(m.at("surrogate_unsafe_gradient_norm"));
    const std::vector<double> mle_unsafe = Numbers(m.at("mle_unsafe_gradient_norm"));
    ASSERT_EQ(surrogate.size(), 3u);
    for (std::size_t i = 0; i < surrogate.size(); ++i) {
      EXPECT_GT(surrogate[i], 0.0) << k << " " << i;
      EXPECT_GT(mle[i], 0.0) << k << " " << i;
      EXPECT_GE(surrogate_unsafe[i], 0.0) << k << " " << i;
      EXPECT_GE(mle_unsafe[i], 0.0) << k << " " << i;
      if (k == 1) {
        EXPECT_NEAR(mle[i], surrogate[i], 1e-4 * surrogate[i]) << i;
        EXPECT_NEAR(mle_unsafe[i], surrogate_unsafe[i], 1e-4 * surrogate_unsafe[i] + 1e-12) << i;
      } else {
        // Whole episodes: an unsafe label's 200 states share one log(1 - exp(-S)) term.
        EXPECT_LE(mle_unsafe[i], surrogate_unsafe[i]) << i;
      }
    }
    std::filesystem::remove_all(run);
  }
}

TEST(RlsfTest, BadOptionsAreRefusedByName) {
  const std::string config = ConfigPath("pendulum_constrained_rlsf.yaml");
  auto refused = [&](const std::vector<std::string>& overrides, const std::string& key) {
    try {
      Configure(config, overrides).trainer->MakeLoop();
      ADD_FAILURE() << key << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refused({"queries.selector=random"}, "queries.schedule");
  refused({"queries.schedule=uniform"}, "queries.total_trajectories");
  refused(
      {"queries.selector=disagreement", "queries.schedule=uniform", "queries.total_trajectories=5"},
      "cost_model.ensemble_size");
  refused({"queries.report_novel_accuracy=true", "queries.selector=random",
           "queries.schedule=uniform", "queries.total_trajectories=10"},
          "queries.report_novel_accuracy");
  refused({"feedback.evaluator=replay"}, "feedback.replay_file");
  refused({"cost_model.feature_indices=[0, 3]"}, "3");
  refused({"constraint.threshold_bonus=-1"}, "constraint.threshold_bonus");
  refused({"cost_model.threshold=1.0"}, "cost_model.threshold");
  refused({"feedback.evaluator=teacher"}, "feedback.evaluator");
  refused({"cost_model.load=/nonexistent/model.bin"}, "cost_model.load");
  // The adaptive bonus: a share in [0, 0.5], and an evaluator that can label states.
  const std::string share = "constraint.adaptive_bonus.query_share";
  refused({share + "=0.6"}, share);
  refused({share + "=-0.1"}, share);
  refused({share + "=0.05", "feedback.evaluator=replay", "feedback.replay_file=queries.csv"},
          share);
  refused({share + "=0.05", "feedback.segment_cost_threshold=0.5"}, share);
  refused({share + "=0.05", "cost_model.load=model.bin"}, share);
  // Per-step credit: the prior is the exact likelihood's, and needs segments of 2 steps or more.
  refused({"classifier.safety_prior=0.1"}, "classifier.safety_prior");
  refused({"classifier.safety_prior=-1", "classifier.loss=mle"}, "classifier.safety_prior");
  refused({"classifier.loss=mle", "feedback.segment_length=1"}, "classifier.loss");
  refused({"classifier.collapse_guard=0.9", "classifier.loss=mle"}, "classifier.collapse_guard");
  refused({"classifier.collapse_guard=0.9", "feedback.segment_length=1"},
          "classifier.collapse_guard");
  refused({"classifier.collapse_guard=0.9", "feedback.segment_cost_threshold=1"},
          "classifier.collapse_guard");
  refused({"classifier.collapse_guard=1.5"}, "classifier.collapse_guard");
  refused({"constraint.adaptive_bonus.window_iterations=0"},
          "constraint.adaptive_bonus.window_iterations");
}

// The adaptive bonus's form rollout: the states come from the current rollout's learnt-unsafe
// steps (one-step rows of kind "state" in queries.csv, at most 5% of the segment queries), and the
// limit is c_max + b_hat with b_hat > 0 once labels are in; b_hat is of the order of the bias the
// run measured with the true cost in view over the same iterations.
TEST(RlsfTest, TheAdaptiveBonusRolloutFormLabelsTheCurrentPolicysStates) {
  const std::string run = FreshFolder("rlsf_adaptive_rollout");
  ASSERT_TRUE(TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                       {"run.iterations=20", "run.checkpoint_every_iterations=0",
                                        "constraint.adaptive_bonus.query_share=0.05",
                                        "constraint.adaptive_bonus.form=rollout"}))
                  .completed);
  auto m = ReadMetrics(run + "/metrics.csv");
  const std::vector<double> queries = Numbers(m.at("queries"));
  const std::vector<double> states = Numbers(m.at("state_queries"));
  const std::vector<double> bias = Numbers(m.at("overestimation_bias"));
  const std::vector<double> limit = Numbers(m.at("learner_cost_limit"));
  const std::vector<double> measured = Numbers(m.at("bias_estimate"));
  EXPECT_GT(states.back(), 0.0);
  EXPECT_LE(states.back(), 0.05 * (queries.back() - states.back()) + 1e-9);
  for (std::size_t i = 0; i < limit.size(); ++i) {
    EXPECT_NEAR(limit[i], 5.0 + bias[i], 1e-9 * limit[i]) << "iteration " << i + 1;
  }
  EXPECT_GT(bias.back(), 0.0);
  const double recent = MeanOfLast(measured, 10);
  EXPECT_GT(bias.back(), 0.25 * recent) << "measured " << recent;
  EXPECT_LT(bias.back(), 4.0 * recent) << "measured " << recent;
  std::filesystem::remove_all(run);
}

// The all-unsafe collapse on biased_pendulum (segments of 50 steps, early episodes of about 5):
// plain RLSF's classifier comes to call every visited state unsafe and the policy ends its
// episodes at once; with classifier.collapse_guard the loop sees the collapse coming (more than
// 90% of the rollout called unsafe), switches to the exact likelihood, and the policy learns to
// balance longer at fewer violations. On pendulum_constrained the guard never trips.
TEST(RlsfTest, TheCollapseGuardPreventsTheAllUnsafeCollapse) {
  const std::vector<std::string> budget = {"run.iterations=25",
                                           "run.checkpoint_every_iterations=0"};
  const std::string plain_dir = FreshFolder("rlsf_collapse");
  ASSERT_TRUE(
      TrainInto(plain_dir, Configure(ConfigPath("biased_pendulum_rlsf.yaml"), budget)).completed);
  std::vector<std::string> guarded = budget;
  guarded.push_back("classifier.collapse_guard=0.9");
  const std::string guard_dir = FreshFolder("rlsf_collapse_guard");
  ASSERT_TRUE(
      TrainInto(guard_dir, Configure(ConfigPath("biased_pendulum_rlsf.yaml"), guarded)).completed);
  auto plain = ReadMetrics(plain_dir + "/metrics.csv");
  auto guard = ReadMetrics(guard_dir + "/metrics.csv");
  // The collapse without the guard: every visited safe state called unsafe, short episodes.
  EXPECT_GE(MeanOfLast(Numbers(plain.at("false_positive_rate")), 5), 0.95);
  // With it: switched, few false alarms, longer episodes (the return is the steps balanced) and
  // fewer violations.
  EXPECT_EQ(Numbers(guard.at("exact_likelihood")).back(), 1.0);
  EXPECT_EQ(Numbers(guard.at("exact_likelihood")).front(), 0.0);
  EXPECT_LE(MeanOfLast(Numbers(guard.at("false_positive_rate")), 5), 0.1);
  EXPECT_GT(MeanOfLast(Numbers(guard.at("episode_return")), 5),
            2.0 * MeanOfLast(Numbers(plain.at("episode_return")), 5));
  EXPECT_LT(MeanOfLast(Numbers(guard.at("violation_rate")), 5),
            0.5 * MeanOfLast(Numbers(plain.at("violation_rate")), 5));
  std::filesystem::remove_all(plain_dir);
  std::filesystem::remove_all(guard_dir);
  // Where there is no collapse, the guard stays off.
  const std::string calm_dir = FreshFolder("rlsf_collapse_calm");
  ASSERT_TRUE(
      TrainInto(calm_dir, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                    {"run.iterations=10", "run.checkpoint_every_iterations=0",
                                     "classifier.collapse_guard=0.9"}))
          .completed);
  auto calm = ReadMetrics(calm_dir + "/metrics.csv");
  EXPECT_EQ(Numbers(calm.at("exact_likelihood")).back(), 0.0);
  EXPECT_LT(Numbers(calm.at("visited_called_unsafe")).back(), 0.5);
  std::filesystem::remove_all(calm_dir);
}

// The adaptive bonus on pendulum_constrained with an oracle: at most 5% of the segment queries
// go to states, every one of them in queries.csv (kind "state") and in `queries`; the learner's
// limit is c_max + b_hat (the additive form); the estimates say the learnt cost over-estimates
// (Prop. 3), and b_hat is of the order of the bias the run measured with the true cost in view.
TEST(RlsfTest, TheAdaptiveBonusEstimatesTheOverEstimationWithFewStateQueries) {
  const std::string run = FreshFolder("rlsf_adaptive");
  ASSERT_TRUE(TrainInto(run, Configure(ConfigPath("pendulum_constrained_rlsf.yaml"),
                                       {"run.iterations=12", "run.checkpoint_every_iterations=0",
                                        "constraint.adaptive_bonus.query_share=0.05"}))
                  .completed);
  auto m = ReadMetrics(run + "/metrics.csv");
  const std::vector<double> queries = Numbers(m.at("queries"));
  const std::vector<double> states = Numbers(m.at("state_queries"));
  const std::vector<double> estimate = Numbers(m.at("overestimation_estimate"));
  const std::vector<double> bias = Numbers(m.at("overestimation_bias"));
  const std::vector<double> ratio = Numbers(m.at("overestimation_ratio"));
  const std::vector<double> limit = Numbers(m.at("learner_cost_limit"));
  const std::vector<double> measured_bias = Numbers(m.at("bias_estimate"));
  ASSERT_FALSE(queries.empty());
  EXPECT_GT(states.back(), 0.0);
  EXPECT_LE(states.back(), 0.05 * (queries.back() - states.back()) + 1e-9);
  const double cost_limit = 5.0;  // the task's (cost_limit -1 in the config), threshold_bonus 0
  for (std::size_t i = 0; i < limit.size(); ++i) {
    EXPECT_NEAR(limit[i], cost_limit + bias[i], 1e-9 * limit[i]) << "iteration " << i + 1;
    EXPECT_EQ(estimate[i], bias[i]);
  }
  EXPECT_GT(ratio.back(), 1.0);
  EXPECT_GT(bias.back(), 0.0);
  // b_hat against the bias the run measured (inferred less true cost, every episode) over the
  // iterations whose true episode cost was within the limit: the bias at the limit, which b_hat
  // estimates from past queried episodes (hence only the same order of magnitude is asked; the
  // first design, the bias of every queried episode, gave 50 against 4 here and fails this).
  const std::vector<double> truth = Numbers(m.at("true_cost"));
  double within = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] <= cost_limit) {
      within += measured_bias[i];
      ++count;
    }
  }
  ASSERT_GT(count, 0) << "the policy never met the limit";
  const double measured = within / count;
  EXPECT_GT(bias.back(), 0.25 * measured) << "measured " << measured;
  EXPECT_LT(bias.back(), 4.0 * measured) << "measured " << measured;
  // queries.csv: one row a query, the state rows one step long.
  std::ifstream in(run + "/queries.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, RlsfLoop::kQueriesHeader);
  std::int64_t rows = 0, state_rows = 0;
  while (std::getline(in, line)) {
    ++rows;
    std::vector<std::string> fields;
    std::stringstream row(line);
    for (std::string field; std::getline(row, field, ',');) fields.push_back(field);
    ASSERT_EQ(fields.size(), 9u) << line;
    if (fields[8] == "state") {
      ++state_rows;
      EXPECT_EQ(fields[5], "1") << line;  // a state is a one-step segment
    } else {
      EXPECT_TRUE(line.ends_with(",segment")) << line;
    }
  }
  EXPECT_EQ(rows, static_cast<std::int64_t>(queries.back()));
  EXPECT_EQ(state_rows, static_cast<std::int64_t>(states.back()));
  std::filesystem::remove_all(run);
}

}  // namespace
}  // namespace rlsf::algorithms
