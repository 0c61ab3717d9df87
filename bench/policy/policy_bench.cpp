// Benchmarks of the policy module (issue 6 item 7 (b) and (c)), printed as one JSON object on
// stdout (progress on stderr):
//   update    one reference-size PPO-Lagrangian update: 50,000 rows, obs 28, action 2, 3 x 256 ReLU
//             actor and critics, the reference schedule (Adam, full batch, 160 steps for each
//             critic, 160 actor steps with the KL early stop off so that all 160 are timed),
//             through policy::PpoLagrangianUpdater on 2 threads. --critic-steps / --actor-steps
//             run fewer steps; the totals for 160/160/160 are then extrapolated from the per-step
//             times (and flagged "extrapolated").
//   drivers   the Adam drivers compared: the same updates through solvers' "adam" backend and
//             through the direct loop (reference size with a few steps, and PPO on Pendulum's
//             size: 4096 rows, 2 x 64, minibatch 256, 2 epochs).
//   latency   GaussianPolicy::Sample of the 3 x 256 actor on 10 observations (one thread), and
//             policy::Agent::Act (normalise, sample, both critics) on the same batch.
//   peak      this machine's single-precision GEMM rate (OpenBLAS sgemm n = 2048 on 1 and 2
//             threads, Eigen on 1, and two concurrent Eigen products on 2 threads), measured in
//             the same run.
//   forms     (only when asked) the actor update by each form on the 3 x 256 actor with
//             --forms-rows rows (5000): adam (20 steps), ceres-lbfgs, nlopt-lbfgs, ipopt and
//             nlopt-mma (20 iterations each): time, KL, constraint, multipliers.
//
//   build-pol/bench/policy/policy_bench [--only update,drivers,latency,peak] [--critic-steps N]
//                                       [--actor-steps N] [--rows N] [--threads N] [--forms-rows N]
//                                       [--forms-solvers a,b,...]

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <iostream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/common/machine_peak.h"
#include "core/mlp.h"
#include "core/random.h"
#include "core/timer.h"
#include "policy/agent.h"
#include "policy/ppo_update.h"
#include "solvers/minimizer.h"

#if defined(RLSF_BENCH_OPENBLAS)
#include <cblas.h>
#endif
#include <Eigen/Core>

namespace rlsf::policy::bench {
namespace {

using Json = nlohmann::json;

struct Options {
  std::set<std::string> only;
  int critic_steps = 160;
  int actor_steps = 160;
  int rows = 50000;
  int threads = 2;
  int trust_rows = 5000;
  std::vector<std::string> forms_solvers = {"adam", "ceres-lbfgs", "nlopt-lbfgs", "ipopt",
                                            "nlopt-mma"};
};

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const std::size_t k = std::min(values.size() - 1, static_cast<std::size_t>(p * values.size()));
  return values[k];
}

// A synthetic rollout of the reference's shape.
struct Rollout {
  std::vector<float> observations, raw_actions, log_probs, reward_advantages, cost_advantages,
      reward_returns, cost_returns;
  UpdateBatch View(int obs_dim, int action_dim) const {
    UpdateBatch batch;
    batch.rows = static_cast<std::int64_t>(log_probs.size());
    batch.obs_dim = obs_dim;
    batch.action_dim = action_dim;
    batch.observations = observations.data();
    batch.raw_actions = raw_actions.data();
    batch.log_probs = log_probs.data();
    batch.reward_advantages = reward_advantages.data();
    batch.cost_advantages = cost_advantages.data();
    batch.reward_returns = reward_returns.data();
    batch.cost_returns = cost_returns.data();
    return batch;
  }
};

Rollout MakeRollout(const GaussianPolicy& policy, int rows, std::uint64_t seed) {
  Rollout r;
  Rng rng(seed);
  const int obs = policy.obs_dim(), act = policy.action_dim();
  r.observations.resize(static_cast<std::size_t>(rows) * obs);
  for (float& v : r.observations) v = static_cast<float>(rng.Normal());
  r.raw_actions.resize(static_cast<std::size_t>(rows) * act);
  r.log_probs.resize(rows);
  PolicyWorkspace workspace;
  policy.Sample(r.observations.data(), rows, &rng, &workspace, r.raw_actions.data(),
                r.log_probs.data(), nullptr);
  for (auto* v : {&r.reward_advantages, &r.cost_advantages, &r.reward_returns, &r.cost_returns}) {
    v->resize(rows);
    for (float& x : *v) x = static_cast<float>(rng.Normal());
  }
  NormalizeAdvantages(AdvantageNormalization::kStandardize, r.reward_advantages);
  NormalizeAdvantages(AdvantageNormalization::kCenter, r.cost_advantages);
  return r;
}

struct Networks {
  GaussianPolicy actor;
  ValueFunction critic, cost_critic;
};

Networks MakeNetworks(int obs_dim, int action_dim, std::vector<int> hidden, ActionSquash squash) {
  GaussianPolicyOptions policy_options = ReferencePolicyOptions();
  policy_options.hidden_sizes = hidden;
  policy_options.squash = squash;
  ValueFunctionOptions critic_options = ReferenceValueFunctionOptions();
  critic_options.hidden_sizes = hidden;
  Rng a(1), b(2), c(3);
  const std::vector<double> low(action_dim, -1.0), high(action_dim, 1.0);
  return Networks{GaussianPolicy(obs_dim, low, high, policy_options, &a),
                  ValueFunction(obs_dim, critic_options, &b),
                  ValueFunction(obs_dim, critic_options, &c)};
}

// ---------------------------------------------------------------------------------------------

Json GemmPeak() {
  const int n = 2048;
  const double flop = 2.0 * n * n * n;
  Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n), c(n, n);
  Json result = {{"size", n}};
  std::vector<std::pair<std::string, std::function<void()>>> variants;
  variants.emplace_back("eigen_1thread", [&] { c.noalias() = a * b; });
#if defined(RLSF_BENCH_OPENBLAS)
  for (int t = 1; t <= 2; ++t) {
    variants.emplace_back("openblas_" + std::to_string(t) + (t > 1 ? "threads" : "thread"), [&, t] {
      openblas_set_num_threads(t);
      cblas_sgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, n, n, 1.0f, a.data(), n, b.data(),
                  n, 0.0f, c.data(), n);
    });
  }
#endif
  // Two threads each multiplying their own matrices with Eigen: the aggregate rate is the 2-core
  // GEMM throughput without any library's threading (OpenBLAS's own threads suffer most when
  // other processes share the cores).
  Eigen::MatrixXf a2 = Eigen::MatrixXf::Random(n, n), b2 = Eigen::MatrixXf::Random(n, n), c2(n, n);
  variants.emplace_back("eigen_2threads_concurrent", [&] {
    std::thread other([&] { c2.noalias() = a2 * b2; });
    c.noalias() = a * b;
    other.join();
  });
  for (auto& [name, run] : variants) {
    const double work = name == "eigen_2threads_concurrent" ? 2.0 * flop : flop;
    run();  // warm up
    std::vector<double> rates;
    for (int r = 0; r < 3; ++r) {
      Stopwatch watch;
      run();
      rates.push_back(work / watch.ElapsedSeconds() / 1e9);
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    result[name + "_gflops_best"] = *std::max_element(rates.begin(), rates.end());
    result[name + "_gflops_median"] = Median(rates);
  }
  return result;
}

// ---------------------------------------------------------------------------------------------

Json ReferenceUpdate(const Options& options) {
  const int obs = 28, act = 2;
  Networks nets = MakeNetworks(obs, act, {256, 256, 256}, ActionSquash::kTanh);
  const Rollout rollout = MakeRollout(nets.actor, options.rows, 11);
  UpdateOptions update = ReferenceUpdateOptions();
  update.threads = options.threads;
  update.critic.epochs = options.critic_steps;
  update.actor.epochs = options.actor_steps;
  update.target_kl = 0.0;  // time every actor step
  PpoLagrangianUpdater updater(update, 5);
  UpdateContext context;
  context.lambda = 0.5;
  std::fprintf(stderr, "update: %d rows, %d critic steps x 2, %d actor steps...\n", options.rows,
               options.critic_steps, options.actor_steps);
  Stopwatch watch;
  const UpdateReport report =
      updater.Update(rollout.View(obs, act), context, &nets.actor, &nets.critic, &nets.cost_critic);
  const double total = watch.ElapsedSeconds();

  const Mlp& critic = nets.critic.network();
  const Mlp& actor = nets.actor.mean_network();
  const int rows = options.rows;
  const double critic_step_flop = critic.ForwardFlops(rows) + critic.BackwardFlops(rows, false);
  const double actor_step_flop = actor.ForwardFlops(rows) + actor.BackwardFlops(rows, false);
  // What ran: per critic fit steps x (forward + backward) + one forward for the loss after; the
  // actor: old means, then steps x (forward + backward) (the first forward is Measure's, reused),
  // and one forward for the statistics after.
  const double critic_flop =
      2.0 * (options.critic_steps * critic_step_flop + critic.ForwardFlops(rows));
  const double actor_flop = options.actor_steps * actor_step_flop + 2.0 * actor.ForwardFlops(rows);
  const double critic_step_seconds = report.critic_seconds / (2.0 * options.critic_steps);
  const double actor_step_seconds = report.actor_seconds / options.actor_steps;
  const bool extrapolated = options.critic_steps != 160 || options.actor_steps != 160;
  const double total_160 =
      extrapolated ? 320.0 * critic_step_seconds + 160.0 * actor_step_seconds : total;
  const double flop_160 = 2.0 * (160 * critic_step_flop + critic.ForwardFlops(rows)) +
                          160 * actor_step_flop + 2.0 * actor.ForwardFlops(rows);
  Json result;
  result["rows"] = rows;
  result["obs_dim"] = obs;
  result["action_dim"] = act;
  result["networks"] = actor.Describe() + " (actor mean), " + critic.Describe() + " (critics)";
  result["threads"] = options.threads;
  result["kernel"] = MlpKernelName(MlpKernel::kAuto);
  result["driver"] = AdamDriverName(update.driver);
  result["critic_steps_each"] = options.critic_steps;
  result["actor_steps"] = report.actor_steps;
  result["critic_seconds_both"] = report.critic_seconds;
  result["actor_seconds"] = report.actor_seconds;
  result["measured_total_seconds"] = total;
  result["critic_step_seconds"] = critic_step_seconds;
  result["actor_step_seconds"] = actor_step_seconds;
  result["critic_step_gflop"] = critic_step_flop / 1e9;
  result["actor_step_gflop"] = actor_step_flop / 1e9;
  result["critic_gflops"] = critic_flop / report.critic_seconds / 1e9;
  result["actor_gflops"] = actor_flop / report.actor_seconds / 1e9;
  result["overall_gflops"] = (critic_flop + actor_flop) / total / 1e9;
  result["reference_update_tflop"] = flop_160 / 1e12;
  result["reference_update_seconds"] = total_160;
  result["reference_update_seconds_extrapolated"] = extrapolated;
  result["pytorch_seconds"] = 163.0;
  result["target_seconds"] = 130.0;
  result["actor_loss_before"] = report.actor_loss_before;
  result["actor_loss_after"] = report.actor_loss_after;
  result["value_loss_before"] = report.value_loss_before;
  result["value_loss_after"] = report.value_loss_after;
  result["approx_kl_after"] = report.after.approx_kl;
  return result;
}

// The same update through both Adam drivers.
Json Drivers(const Options& options) {
  Json result;
  auto run = [&](const std::string& name, int obs, int act, std::vector<int> hidden, int rows,
                 AdamSchedule schedule, int repetitions, bool warm) {
    Json entry;
    for (const AdamDriver driver : {AdamDriver::kSolver, AdamDriver::kDirect}) {
      std::vector<double> critic_seconds, actor_seconds;
      std::vector<double> parameters;
      for (int r = 0; r < repetitions; ++r) {
        Networks nets = MakeNetworks(obs, act, hidden, ActionSquash::kClip);
        const Rollout rollout = MakeRollout(nets.actor, rows, 11);
        UpdateOptions update = ReferenceUpdateOptions();
        update.threads = options.threads;
        update.actor = schedule;
        update.critic = schedule;
        update.target_kl = 0.0;
        update.driver = driver;
        PpoLagrangianUpdater updater(update, 5);
        // A warm updater, as in training: the first update grows the workspaces.
        if (warm) {
          updater.Update(rollout.View(obs, act), UpdateContext(), &nets.actor, &nets.critic,
                         &nets.cost_critic);
        }
        const UpdateReport report = updater.Update(rollout.View(obs, act), UpdateContext(),
                                                   &nets.actor, &nets.critic, &nets.cost_critic);
        critic_seconds.push_back(report.critic_seconds);
        actor_seconds.push_back(report.actor_seconds);
        parameters = nets.actor.Parameters();
      }
      const std::string key = AdamDriverName(driver);
      entry[key + "_critic_seconds_median"] = Median(critic_seconds);
      entry[key + "_actor_seconds_median"] = Median(actor_seconds);
      entry[key + "_total_seconds_median"] = Median(critic_seconds) + Median(actor_seconds);
      double checksum = 0.0;
      for (const double p : parameters) checksum += p;
      entry[key + "_actor_parameter_sum"] = checksum;
    }
    entry["rows"] = rows;
    entry["warm_updater"] = warm;
    entry["networks"] = std::to_string(hidden.size()) + " x " + std::to_string(hidden[0]);
    entry["minibatch_size"] = schedule.minibatch_size;
    entry["epochs_or_steps"] = schedule.epochs;
    entry["solver_over_direct"] = entry["solver_total_seconds_median"].get<double>() /
                                  entry["direct_total_seconds_median"].get<double>();
    result[name] = entry;
  };
  std::fprintf(stderr, "drivers: reference size, 8 full-batch steps...\n");
  run("reference_size_8_full_batch_steps", 28, 2, {256, 256, 256}, options.rows,
      AdamSchedule{1e-4, 8, 0, 1.0}, 1, false);
  std::fprintf(stderr, "drivers: pendulum size...\n");
  run("pendulum_size_2_epochs_minibatch_256", 3, 1, {64, 64}, 4096, AdamSchedule{1e-3, 2, 256, 0.0},
      15, true);
  return result;
}

// The explicit-optimisation forms at the reference network size (fewer rows: --trust-rows).
Json Forms(const Options& options) {
  const int obs = 28, act = 2;
  Json result;
  for (const std::string& solver : options.forms_solvers) {
    Networks nets = MakeNetworks(obs, act, {256, 256, 256}, ActionSquash::kTanh);
    const Rollout rollout = MakeRollout(nets.actor, options.trust_rows, 11);
    UpdateOptions update = ReferenceUpdateOptions();
    update.solver = solver;
    update.threads = options.threads;
    update.critic.epochs = 1;
    update.actor.epochs = 20;
    update.solver_options.max_iterations = 20;
    update.max_kl = 0.01;
    PpoLagrangianUpdater updater(update, 5);
    UpdateContext context;
    context.lambda = 0.5;
    context.episode_cost = 30.0;
    context.cost_limit = 29.5;
    context.mean_episode_length = 100.0;
    std::fprintf(stderr, "forms: %s...\n", solver.c_str());
    const UpdateReport report = updater.Update(rollout.View(obs, act), context, &nets.actor,
                                               &nets.critic, &nets.cost_critic);
    Json entry;
    entry["form"] = UpdateFormName(report.form);
    entry["actor_seconds"] = report.actor_seconds;
    entry["actor_steps"] = report.actor_steps;
    entry["summary"] = report.actor_summary.BriefReport();
    entry["reward_surrogate_before"] = report.before.reward_surrogate;
    entry["reward_surrogate_after"] = report.after.reward_surrogate;
    entry["cost_constraint_after"] = context.episode_cost +
                                     context.mean_episode_length * report.after.cost_surrogate -
                                     context.cost_limit;
    entry["kl_after"] = report.after.kl;
    entry["kl_backtracked"] = report.kl_backtracked;
    entry["recovery"] = report.recovery;
    entry["solver_kl_multiplier"] = report.solver_kl_multiplier;
    entry["solver_cost_multiplier"] = report.solver_cost_multiplier;
    entry["solver_lambda_equivalent"] = report.solver_lambda_equivalent;
    entry["multiplier_source"] = solvers::MultiplierSourceName(report.multiplier_source);
    result[solver] = entry;
  }
  result["rows"] = options.trust_rows;
  result["parameters"] =
      MakeNetworks(obs, act, {256, 256, 256}, ActionSquash::kTanh).actor.num_parameters();
  return result;
}

// ---------------------------------------------------------------------------------------------

Json Latency() {
  const int obs = 28, act = 2, batch = 10;
  Json result;
  GaussianPolicyOptions policy_options = ReferencePolicyOptions();
  Rng init(1);
  const std::vector<double> low(act, -1.0), high(act, 1.0);
  const GaussianPolicy policy(obs, low, high, policy_options, &init);
  PolicyWorkspace workspace(MlpWorkspace::Options{1, MlpKernel::kAuto});
  std::vector<float> observations(batch * obs), raw(batch * act), log_probs(batch);
  std::vector<double> env_actions(batch * act);
  Rng rng(2);
  for (float& v : observations) v = static_cast<float>(rng.Normal());
  auto time_calls = [&](const std::function<void()>& call) {
    for (int k = 0; k < 2000; ++k) call();  // warm up
    std::vector<double> microseconds;
    const int blocks = 400, per_block = 50;
    for (int b = 0; b < blocks; ++b) {
      const auto start = std::chrono::steady_clock::now();
      for (int k = 0; k < per_block; ++k) call();
      const auto end = std::chrono::steady_clock::now();
      microseconds.push_back(std::chrono::duration<double, std::micro>(end - start).count() /
                             per_block);
    }
    return Json{{"median_us", Median(microseconds)},
                {"p10_us", Percentile(microseconds, 0.1)},
                {"p90_us", Percentile(microseconds, 0.9)},
                {"calls", blocks * per_block}};
  };
  result["sample"] = time_calls([&] {
    policy.Sample(observations.data(), batch, &rng, &workspace, raw.data(), log_probs.data(),
                  env_actions.data());
  });
  result["sample"]["gflops"] =
      policy.SampleFlops(batch) / (result["sample"]["median_us"].get<double>() * 1e-6) / 1e9;
  result["sample"]["mflop_per_call"] = policy.SampleFlops(batch) / 1e6;
  result["forward_only"] = time_calls([&] {
    policy.mean_network().Forward(observations.data(), batch, &workspace.mlp,
                                  workspace.means.data());
  });
  // The whole acting step of the agent: normalise, sample, V and V_c.
  AgentOptions agent_options = ReferenceAgentOptions();
  agent_options.normalizer.enabled = true;
  Agent agent(obs, low, high, agent_options, 3);
  std::vector<double> raw_observations(batch * obs);
  for (double& v : raw_observations) v = rng.Normal();
  ActStep step;
  result["agent_act"] = time_calls([&] { agent.Act(raw_observations, batch, &step); });
  result["batch"] = batch;
  result["network"] = policy.mean_network().Describe();
  result["kernel"] = MlpKernelName(MlpKernel::kAuto);
  result["pytorch_us"] = 91.0;
  result["target_us"] = 40.0;
  return result;
}

}  // namespace
}  // namespace rlsf::policy::bench

int main(int argc, char** argv) {
  using namespace rlsf::policy::bench;
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", arg.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (arg == "--only") {
      std::stringstream list(value());
      for (std::string item; std::getline(list, item, ',');) options.only.insert(item);
    } else if (arg == "--critic-steps") {
      options.critic_steps = std::stoi(value());
    } else if (arg == "--actor-steps") {
      options.actor_steps = std::stoi(value());
    } else if (arg == "--rows") {
      options.rows = std::stoi(value());
    } else if (arg == "--forms-solvers") {
      options.forms_solvers.clear();
      std::stringstream list(value());
      for (std::string item; std::getline(list, item, ',');) options.forms_solvers.push_back(item);
    } else if (arg == "--forms-rows") {
      options.trust_rows = std::stoi(value());
    } else if (arg == "--threads") {
      options.threads = std::stoi(value());
    } else {
      std::fprintf(stderr,
                   "usage: %s [--only update,drivers,latency,peak] [--critic-steps N] "
                   "[--actor-steps N] [--rows N] [--threads N] [--forms-rows N] "
                   "[--forms-solvers a,b]\n",
                   argv[0]);
      return 2;
    }
  }
  if (options.critic_steps < 1 || options.actor_steps < 1 || options.rows < 1 ||
      options.threads < 1) {
    std::fprintf(stderr, "steps, rows and threads must be at least 1\n");
    return 2;
  }
  auto wanted = [&](const char* name) { return options.only.empty() || options.only.count(name); };
  Json result;
  result["machine"] = {{"hardware_threads", std::thread::hardware_concurrency()},
                       {"mlp_kernel", rlsf::MlpKernelName(rlsf::MlpKernel::kAuto)}};
  if (wanted("peak")) result["gemm_peak"] = GemmPeak();
  if (wanted("latency")) result["latency"] = Latency();
  if (wanted("drivers")) result["drivers"] = Drivers(options);
  if (options.only.count("forms")) result["forms"] = Forms(options);
  if (wanted("update")) {
    result["update"] = ReferenceUpdate(options);
    // The FMA ceiling on 1 and 2 threads, measured right after the update in the same run: the
    // update's rate as a share of the 2-thread ceiling (issue 25: at least 60%).
    const double one = rlsf::bench::FmaCeilingGflops(1), two = rlsf::bench::FmaCeilingGflops(2);
    result["fma_ceiling_gflops"] = {{"1_thread", one}, {"2_threads", two}};
    result["update"]["share_of_2thread_fma_ceiling"] =
        result["update"]["overall_gflops"].get<double>() / two;
  }
  std::cout << result.dump(2) << std::endl;
  return 0;
}
