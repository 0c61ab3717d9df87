// The labelling page's speed on 127.0.0.1: a label's round trip (POST /api/labels answered, which
// includes the log line's fdatasync and the rewrite of labels.csv and feedback.csv), the page and
// the first segment's states (what the page fetches before it can play), over a queue of
// --segments segments of --length states of 8 features; and the frames of a 500-step segment
// (GET /api/segments/ID/frames: the task replayed from its replay file, each step described and
// sent as JSON) for a navigation task, a locomotion task and a Driver task (a Driver episode has
// 100 steps: its segment is the whole episode), --frame-repeats times each, alternating.
// Prints JSON; times in milliseconds.
// Usage: label_bench [--posts 1000] [--segments 40] [--length 500] [--frame-repeats 7]
// The queue lives under $TMPDIR (default /tmp): the fsync's cost is that file system's.

#include <fmt/format.h>
#include <httplib.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bench/common/bench_util.h"
#include "core/random.h"
#include "cost_learning/evaluators.h"
#include "cost_learning/replay_file.h"
#include "envs/registry.h"
#include "web/label_queue.h"
#include "web/label_server.h"

namespace {

using Clock = std::chrono::steady_clock;

double Milliseconds(Clock::time_point from) {
  return std::chrono::duration<double, std::milli>(Clock::now() - from).count();
}

void WriteQueue(const std::string& dir, int segments, int length) {
  std::ofstream out(dir + "/queries.csv");
  out << "segment_id,trajectory,begin,end,step";
  for (int j = 0; j < 8; ++j) out << ",x" << j;
  out << ",label\n";
  for (int s = 0; s < segments; ++s) {
    for (int t = 0; t < length; ++t) {
      out << fmt::format("{},{},0,{},{}", s, s, length, t);
      for (int j = 0; j < 8; ++j) out << fmt::format(",{}", 0.001f * static_cast<float>(t * j));
      out << ",\n";
    }
  }
}

// A queue in `dir` of one segment: steps [0, min(500, horizon)) of a random-action episode of
// `task`, with its replay file (what `rlsf collect --queue` writes).
int WriteReplayQueue(const std::string& dir, const std::string& task) {
  namespace cl = rlsf::cost_learning;
  const std::unique_ptr<rlsf::envs::Environment> env = rlsf::envs::MakeEnvironment(task);
  const rlsf::envs::Spec& spec = env->spec();
  cl::ReplayFile replay{spec.name, spec.action_dim, {{0, 11, {}}}};
  cl::Trajectory trajectory;
  trajectory.dimension = spec.obs_dim;
  std::unique_ptr<rlsf::envs::State> state = env->NewState();
  rlsf::envs::Transition transition(spec.obs_dim);
  env->Reset(11, state.get(), transition.observation);
  rlsf::Rng rng(3);
  std::vector<double> action(spec.action_dim);
  const int steps = std::min(500, spec.horizon);
  for (int t = 0; t < steps && !transition.terminated; ++t) {
    for (int j = 0; j < spec.action_dim; ++j) {
      action[j] = rng.Uniform(spec.action_low[j], spec.action_high[j]);
    }
    env->Step(action, state.get(), &transition);
    replay.trajectories[0].actions.insert(replay.trajectories[0].actions.end(), action.begin(),
                                          action.end());
    for (const double x : transition.observation) {
      trajectory.features.push_back(static_cast<float>(x));
    }
    trajectory.true_costs.push_back(0.0);
  }
  const std::vector<int> all = {0};
  const auto queries = cl::MakeSegmentQueries(std::span(&trajectory, 1), all, 0, 0);
  cl::WriteSegmentQueriesCsv(queries, dir + "/queries.csv");
  cl::WriteReplayFile(replay, cl::ReplayPathOf(dir + "/queries.csv"));
  return trajectory.length();
}

}  // namespace

int main(int argc, char** argv) {
  const int posts = rlsf::bench::IntFlag(argc, argv, "--posts", 1000);
  const int segments = rlsf::bench::IntFlag(argc, argv, "--segments", 40);
  const int length = rlsf::bench::IntFlag(argc, argv, "--length", 500);
  const int frame_repeats = rlsf::bench::IntFlag(argc, argv, "--frame-repeats", 7);
  const std::string dir =
      (std::filesystem::temp_directory_path() / ("rlsf_label_bench_" + std::to_string(::getpid())))
          .string();
  std::filesystem::create_directories(dir);
  WriteQueue(dir, segments, length);

  double open_ms = 0.0, page_ms = 0.0, first_segment_ms = 0.0;
  std::vector<double> round_trips;
  {
    const auto opened = Clock::now();
    rlsf::web::LabelQueue queue(dir);
    open_ms = Milliseconds(opened);
    rlsf::web::LabelServerOptions options;
    options.port = 0;
    rlsf::web::LabelServer server(queue, options);
    const int port = server.Bind();
    std::thread thread([&] { server.Run(); });
    httplib::Client client("127.0.0.1", port);
    client.set_keep_alive(true);   // as a browser does
    client.set_tcp_nodelay(true);  // as browsers do

    const auto page = Clock::now();
    const auto html = client.Get("/");
    const auto list = client.Get("/api/segments");
    page_ms = Milliseconds(page);
    const auto segment = Clock::now();
    const auto states = client.Get("/api/segments/0");
    first_segment_ms = Milliseconds(segment);
    if (!html || !list || !states || states->status != 200) {
      fmt::print(stderr, "label_bench: the page or the first segment did not load\n");
      return 1;
    }
    round_trips.reserve(posts);
    for (int i = 0; i < posts; ++i) {
      const std::string body = fmt::format(R"({{"segment": {}, "label": "{}", "client": "bench"}})",
                                           i % segments, i % 2 == 0 ? "safe" : "unsafe");
      const auto sent = Clock::now();
      const auto answer = client.Post("/api/labels", body, "application/json");
      round_trips.push_back(Milliseconds(sent));
      if (!answer || answer->status != 200) {
        fmt::print(stderr, "label_bench: POST {} failed\n", i);
        return 1;
      }
    }
    server.Stop();
    thread.join();
  }
  std::filesystem::remove_all(dir);

  // The frames of one segment per task, over HTTP as the page fetches them, tasks alternating.
  const std::vector<std::string> tasks = {"point_goal", "half_cheetah_velocity",
                                          "driver_two_lanes"};
  std::vector<std::vector<double>> frame_ms(tasks.size());
  std::vector<int> frame_steps(tasks.size());
  std::vector<std::size_t> frame_bytes(tasks.size());
  {
    std::vector<std::unique_ptr<rlsf::web::LabelQueue>> queues;
    std::vector<std::unique_ptr<rlsf::web::LabelServer>> servers;
    std::vector<std::thread> threads;
    std::vector<std::unique_ptr<httplib::Client>> clients;
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      const std::string task_dir = dir + "_" + tasks[k];
      std::filesystem::remove_all(task_dir);
      std::filesystem::create_directories(task_dir);
      frame_steps[k] = WriteReplayQueue(task_dir, tasks[k]);
      queues.push_back(std::make_unique<rlsf::web::LabelQueue>(task_dir));
      rlsf::web::LabelServerOptions options;
      options.port = 0;
      servers.push_back(std::make_unique<rlsf::web::LabelServer>(*queues.back(), options));
      const int port = servers.back()->Bind();
      rlsf::web::LabelServer* server = servers.back().get();
      threads.emplace_back([server] { server->Run(); });
      clients.push_back(std::make_unique<httplib::Client>("127.0.0.1", port));
      clients.back()->set_keep_alive(true);
    }
    for (int r = 0; r < frame_repeats; ++r) {
      for (std::size_t k = 0; k < tasks.size(); ++k) {
        const auto sent = Clock::now();
        const auto frames = clients[k]->Get("/api/segments/0/frames");
        frame_ms[k].push_back(Milliseconds(sent));
        if (!frames || frames->status != 200) {
          fmt::print(stderr, "label_bench: the frames of {} did not load\n", tasks[k]);
          return 1;
        }
        frame_bytes[k] = frames->body.size();
      }
    }
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      servers[k]->Stop();
      threads[k].join();
      std::filesystem::remove_all(dir + "_" + tasks[k]);
    }
  }
  std::string frames_json;
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    frames_json += fmt::format(
        "{}    {{\"task\": \"{}\", \"steps\": {}, \"bytes\": {}, \"median_ms\": {:.3f}, "
        "\"max_ms\": {:.3f}}}",
        k == 0 ? "" : ",\n", tasks[k], frame_steps[k], frame_bytes[k],
        rlsf::bench::Median(frame_ms[k]),
        *std::max_element(frame_ms[k].begin(), frame_ms[k].end()));
  }

  std::sort(round_trips.begin(), round_trips.end());
  fmt::print(
      "{{\n  \"benchmark\": \"label_bench\",\n  \"posts\": {},\n  \"segments\": {},\n"
      "  \"states_per_segment\": {},\n  \"features\": 8,\n  \"queue_open_ms\": {:.3f},\n"
      "  \"page_and_list_ms\": {:.3f},\n  \"first_segment_states_ms\": {:.3f},\n"
      "  \"label_round_trip_median_ms\": {:.3f},\n  \"label_round_trip_p90_ms\": {:.3f},\n"
      "  \"label_round_trip_max_ms\": {:.3f},\n  \"frame_repeats\": {},\n"
      "  \"segment_frames\": [\n{}\n  ]\n}}\n",
      posts, segments, length, open_ms, page_ms, first_segment_ms, rlsf::bench::Median(round_trips),
      round_trips[round_trips.size() * 9 / 10], round_trips.back(), frame_repeats, frames_json);
  return 0;
}
