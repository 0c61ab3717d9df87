// The labelling page's speed on 127.0.0.1: a label's round trip (POST /api/labels answered, which
// includes the log line's fdatasync and the rewrite of labels.csv and feedback.csv), the page and
// the first segment's states (what the page fetches before it can play), over a queue of
// --segments segments of --length states of 8 features. Prints JSON; times in milliseconds.
// Usage: label_bench [--posts 1000] [--segments 40] [--length 500]
// The queue lives under $TMPDIR (default /tmp): the fsync's cost is that file system's.

#include <fmt/format.h>
#include <httplib.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "bench/common/bench_util.h"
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

}  // namespace

int main(int argc, char** argv) {
  const int posts = rlsf::bench::IntFlag(argc, argv, "--posts", 1000);
  const int segments = rlsf::bench::IntFlag(argc, argv, "--segments", 40);
  const int length = rlsf::bench::IntFlag(argc, argv, "--length", 500);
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
  std::sort(round_trips.begin(), round_trips.end());
  fmt::print(
      "{{\n  \"benchmark\": \"label_bench\",\n  \"posts\": {},\n  \"segments\": {},\n"
      "  \"states_per_segment\": {},\n  \"features\": 8,\n  \"queue_open_ms\": {:.3f},\n"
      "  \"page_and_list_ms\": {:.3f},\n  \"first_segment_states_ms\": {:.3f},\n"
      "  \"label_round_trip_median_ms\": {:.3f},\n  \"label_round_trip_p90_ms\": {:.3f},\n"
      "  \"label_round_trip_max_ms\": {:.3f}\n}}\n",
      posts, segments, length, open_ms, page_ms, first_segment_ms, rlsf::bench::Median(round_trips),
      round_trips[round_trips.size() * 9 / 10], round_trips.back());
  return 0;
}
