// The wait of `feedback.evaluator: web` (web/web_feedback.h) in one process: the training's
// thread polls the queue while the page's server thread writes the labels a client posts, so
// ThreadSanitizer sees both threads (make tsan runs this test). A round waits for every segment
// of its own file (a skip is no label), writes the round's label file, and a stop while waiting
// keeps the labels given.

#include "web/web_feedback.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "tests/web/queue_fixture.h"

namespace rlsf::web {
namespace {

using json = nlohmann::json;

// What the wait reports: the page's address once, then the missing counts.
class Reports {
 public:
  void Add(const std::string& url, int missing) {
    std::lock_guard lock(mutex_);
    url_ = url;
    missing_.push_back(missing);
    changed_.notify_all();
  }
  std::string WaitForUrl() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return !url_.empty(); });
    return url_;
  }
  std::vector<int> missing() {
    std::lock_guard lock(mutex_);
    return missing_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::string url_;
  std::vector<int> missing_;
};

// "http://127.0.0.1:PORT/" -> PORT.
int PortOf(const std::string& url) {
  const std::size_t colon = url.rfind(':');
  return std::stoi(url.substr(colon + 1));
}

int Post(httplib::Client& client, std::int64_t segment, const std::string& label) {
  const json body = {{"segment", segment}, {"label", label}, {"client", "person"}};
  const httplib::Result result = client.Post("/api/labels", body.dump(), "application/json");
  return result ? result->status : -1;
}

class WebWaitTest : public testing::QueueFolder {
 protected:
  LabelServerOptions Options() const {
    LabelServerOptions options;
    options.port = 0;
    return options;
  }
  std::string Query() const { return dir_ + "/iteration_0_queries.csv"; }
  std::string Labels() const { return dir_ + "/iteration_0_queries_labels.csv"; }
};

TEST_F(WebWaitTest, ARoundWaitsForEachOfItsSegmentsWhileThePageWritesThem) {
  Reports reports;
  const auto wait = MakeWebWait(
      Options(), [&](const std::string& url, int missing) { reports.Add(url, missing); }, {});
  std::thread person([&] {
    httplib::Client client("127.0.0.1", PortOf(reports.WaitForUrl()));
    client.set_read_timeout(5);
    EXPECT_EQ(Post(client, 10, "unsafe"), 200);
    EXPECT_EQ(Post(client, 20, "safe"), 200);  // another round's segment: not waited for
    EXPECT_EQ(Post(client, 12, "safe"), 200);
    EXPECT_EQ(Post(client, 13, "unsafe"), 200);
    EXPECT_EQ(Post(client, 11, "skip"), 200);
    // A skip is no label: three polls later the round still waits.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    EXPECT_FALSE(std::filesystem::exists(Labels()));
    EXPECT_EQ(Post(client, 11, "unsafe"), 200);
  });
  wait(Query(), Labels());
  person.join();

  EXPECT_EQ(Read("iteration_0_queries_labels.csv"),
            "segment_id,trajectory,begin,end,label\n"
            "10,0,0,4,unsafe\n11,0,4,8,unsafe\n12,0,8,10,safe\n13,1,0,3,unsafe\n");
  const std::vector<int> missing = reports.missing();
  ASSERT_FALSE(missing.empty());
  EXPECT_EQ(missing.front(), 4);
  EXPECT_EQ(missing.back(), 0);
  for (std::size_t i = 1; i < missing.size(); ++i) EXPECT_LT(missing[i], missing[i - 1]);
}

TEST_F(WebWaitTest, AStopWhileWaitingThrowsKeepsTheLabelsGivenAndARetryGoesOnFromThem) {
  Reports reports;
  std::atomic<bool> stop = false;
  const auto wait = MakeWebWait(
      Options(), [&](const std::string& url, int missing) { reports.Add(url, missing); },
      [&] { return stop.load(); });
  std::thread person([&] {
    httplib::Client client("127.0.0.1", PortOf(reports.WaitForUrl()));
    client.set_read_timeout(5);
    EXPECT_EQ(Post(client, 10, "unsafe"), 200);
    EXPECT_EQ(Post(client, 11, "safe"), 200);
    stop = true;
  });
  EXPECT_THROW(wait(Query(), Labels()), StoppedWhileWaiting);
  person.join();
  EXPECT_EQ(LogLines().size(), 2u);
  EXPECT_FALSE(std::filesystem::exists(Labels()));

  // The resumed round serves again with two labels missing, not four.
  Reports again;
  const auto resumed = MakeWebWait(
      Options(), [&](const std::string& url, int missing) { again.Add(url, missing); }, {});
  std::thread rest([&] {
    httplib::Client client("127.0.0.1", PortOf(again.WaitForUrl()));
    client.set_read_timeout(5);
    EXPECT_EQ(Post(client, 12, "unsafe"), 200);
    EXPECT_EQ(Post(client, 13, "safe"), 200);
  });
  resumed(Query(), Labels());
  rest.join();
  EXPECT_EQ(again.missing().front(), 2);
  EXPECT_EQ(Read("iteration_0_queries_labels.csv"),
            "segment_id,trajectory,begin,end,label\n"
            "10,0,0,4,unsafe\n11,0,4,8,safe\n12,0,8,10,unsafe\n13,1,0,3,safe\n");
}

TEST_F(WebWaitTest, ARoundLabelledBeforeTheWaitGoesOnWithoutServing) {
  {
    LabelQueue queue(dir_);
    for (const std::int64_t id : {10, 11, 12, 13}) {
      queue.Label(id, "safe", "earlier");
    }
  }
  bool served = false;
  const auto wait = MakeWebWait(Options(), [&](const std::string&, int) { served = true; }, {});
  wait(Query(), Labels());
  EXPECT_FALSE(served);
  EXPECT_EQ(Read("iteration_0_queries_labels.csv"),
            "segment_id,trajectory,begin,end,label\n"
            "10,0,0,4,safe\n11,0,4,8,safe\n12,0,8,10,safe\n13,1,0,3,safe\n");
}

}  // namespace
}  // namespace rlsf::web
