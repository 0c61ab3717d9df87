// The labelling page's HTTP API through httplib's client on a free port: labels and undo reach the
// queue's files, two clients racing on one segment, and every refusal (token, bad ids and values,
// big bodies, other paths, a foreign Host) answers 4xx and changes nothing.

#include "web/label_server.h"

#include <gtest/gtest.h>
#include <httplib.h>

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "core/error.h"
#include "cost_learning/evaluators.h"
#include "tests/web/queue_fixture.h"

namespace rlsf::web {
namespace {

using json = nlohmann::json;

class LabelServerTest : public testing::QueueFolder {
 protected:
  void Start(LabelServerOptions options = {}) {
    options.port = 0;
    queue_ = std::make_unique<LabelQueue>(dir_);
    server_ = std::make_unique<LabelServer>(*queue_, options);
    port_ = server_->Bind();
    thread_ = std::thread([this] { server_->Run(); });
    client_ = std::make_unique<httplib::Client>("127.0.0.1", port_);
    client_->set_connection_timeout(5);
    client_->set_read_timeout(5);
    if (!server_->token().empty()) {
      authorised_ = {{"Authorization", "Bearer " + server_->token()}};
    }
  }
  void TearDown() override {
    if (server_) server_->Stop();
    if (thread_.joinable()) thread_.join();
    client_.reset();
    server_.reset();
    queue_.reset();
    QueueFolder::TearDown();
  }

  httplib::Result Post(const std::string& path, const std::string& body,
                       const httplib::Headers& headers) {
    return client_->Post(path.c_str(), headers, body, "application/json");
  }
  httplib::Result Post(const std::string& path, const json& body) {
    return Post(path, body.dump(), authorised_);
  }
  json Get(const std::string& path) {
    const httplib::Result result = client_->Get(path.c_str(), authorised_);
    EXPECT_TRUE(result) << path << ": " << httplib::to_string(result.error());
    if (!result) return json();
    EXPECT_EQ(result->status, 200) << path << ": " << result->body;
    return json::parse(result->body);
  }
  // The files a refused request must leave as they were.
  std::string Files() const { return Read("labels.log") + "|" + Read("labels.csv"); }

  std::unique_ptr<LabelQueue> queue_;
  std::unique_ptr<LabelServer> server_;
  std::thread thread_;
  std::unique_ptr<httplib::Client> client_;
  httplib::Headers authorised_;
  int port_ = 0;
};

int Status(const httplib::Result& result) { return result ? result->status : -1; }

TEST_F(LabelServerTest, ServesThePageTheListAndTheStatesOfASegment) {
  Start();
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/");
  const httplib::Result page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->get_header_value("Content-Type").find("text/html"), std::string::npos);
  EXPECT_NE(page->body.find("<canvas"), std::string::npos);
  EXPECT_NE(page->body.find("/api/labels"), std::string::npos);

  const json list = Get("/api/segments");
  EXPECT_EQ(list["progress"]["text"], "0 of 5 labelled");
  EXPECT_EQ(list["progress"]["total"], 5);
  ASSERT_EQ(list["segments"].size(), 5u);
  EXPECT_EQ(list["segments"][2]["id"], 12);
  EXPECT_EQ(list["segments"][2]["begin"], 8);
  EXPECT_EQ(list["segments"][2]["length"], 2);
  EXPECT_TRUE(list["segments"][2]["label"].is_null());

  const json segment = Get("/api/segments/12");
  EXPECT_EQ(segment["dimension"], 3);
  EXPECT_EQ(segment["states"], json::parse("[[8.5, -8, 8], [9.5, -9, 9]]"));
}

TEST_F(LabelServerTest, AModelsUnsafeProbabilityComesWithTheSegmentsThatHaveOne) {
  LabelServerOptions options;
  options.unsafe_probability[12] = {0.25, 0.875};
  options.unsafe_above = 0.4;
  Start(options);
  const json segment = Get("/api/segments/12");
  EXPECT_EQ(segment["unsafe_probability"], json::parse("[0.25, 0.875]"));
  EXPECT_EQ(segment["unsafe_above"], 0.4);
  EXPECT_FALSE(Get("/api/segments/11").contains("unsafe_probability"));
}

TEST_F(LabelServerTest, LabelsAndUndoReachTheQueueFiles) {
  Start();
  httplib::Result saved =
      Post("/api/labels", json{{"segment", 11}, {"label", "unsafe"}, {"client", "tab-a"}});
  ASSERT_EQ(Status(saved), 200) << (saved ? saved->body : "");
  const json answer = json::parse(saved->body);
  EXPECT_EQ(answer["event"]["seq"], 1);
  EXPECT_EQ(answer["segment"]["label"], "unsafe");
  EXPECT_EQ(answer["progress"]["text"], "1 of 5 labelled");
  // On disk when the answer came.
  EXPECT_EQ(Read("labels.csv"), "segment_id,trajectory,begin,end,label\n11,0,4,8,unsafe\n");

  ASSERT_EQ(
      Status(Post("/api/labels", json{{"segment", 20}, {"label", "safe"}, {"client", "tab-a"}})),
      200);
  ASSERT_EQ(
      Status(Post("/api/labels", json{{"segment", 13}, {"label", "skip"}, {"client", "tab-a"}})),
      200);
  EXPECT_EQ(Get("/api/segments")["progress"]["text"], "2 of 5 labelled (1 skipped)");
  // Changing a label from the list is another label: the later one counts.
  ASSERT_EQ(
      Status(Post("/api/labels", json{{"segment", 11}, {"label", "safe"}, {"client", "tab-a"}})),
      200);
  EXPECT_EQ(Get("/api/segments")["segments"][1]["label"], "safe");

  httplib::Result undone = Post("/api/undo", json{{"client", "tab-a"}});
  ASSERT_EQ(Status(undone), 200);
  EXPECT_EQ(json::parse(undone->body)["segment"]["id"], 11);
  EXPECT_EQ(json::parse(undone->body)["segment"]["label"], "unsafe");  // the earlier label again
  EXPECT_EQ(Get("/api/segments/11")["label"], "unsafe");
  // Another tab has nothing to undo: 409, and nothing written.
  const std::string before = Files();
  EXPECT_EQ(Status(Post("/api/undo", json{{"client", "tab-b"}})), 409);
  EXPECT_EQ(Files(), before);
  EXPECT_EQ(queue_->events().size(), 5u);
}

TEST_F(LabelServerTest, TwoClientsRacingOnTheSameSegmentsLoseAndDuplicateNothing) {
  Start();
  const int per_client = 30;
  const auto label = [&](const std::string& client, const std::string& value) {
    httplib::Client own("127.0.0.1", port_);
    for (int i = 0; i < per_client; ++i) {
      const json body = {{"segment", i % 2 == 0 ? 10 : 11}, {"label", value}, {"client", client}};
      const httplib::Result result = own.Post("/api/labels", body.dump(), "application/json");
      EXPECT_EQ(Status(result), 200);
    }
  };
  std::thread a(label, "tab-a", "safe");
  std::thread b(label, "tab-b", "unsafe");
  a.join();
  b.join();
  const std::vector<LabelEvent> events = queue_->events();
  ASSERT_EQ(events.size(), 2u * per_client);
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].sequence, static_cast<std::int64_t>(i) + 1);
  }
  EXPECT_EQ(LogLines().size(), 2u * per_client);
  // Each segment shows its event of highest sequence number.
  for (const std::int64_t id : {10, 11}) {
    const LabelEvent* last = nullptr;
    for (const LabelEvent& event : events) {
      if (event.segment_id == id) last = &event;
    }
    ASSERT_NE(last, nullptr);
    EXPECT_EQ(Get("/api/segments/" + std::to_string(id))["label"], last->label);
    EXPECT_EQ(Get("/api/segments/" + std::to_string(id))["seq"], last->sequence);
  }
}

TEST_F(LabelServerTest, BadRequestsAre4xxAndChangeNothing) {
  Start();
  ASSERT_EQ(Status(Post("/api/labels", json{{"segment", 10}, {"label", "safe"}})), 200);
  const std::string before = Files();
  const auto refused = [&](const httplib::Result& result, int status, const std::string& why) {
    EXPECT_EQ(Status(result), status) << why << ": " << (result ? result->body : "no answer");
    if (result && result->status >= 400 && result->status != 413) {
      EXPECT_EQ(result->get_header_value("Content-Type"), "application/json") << why;
      EXPECT_TRUE(json::parse(result->body).contains("error")) << why << ": " << result->body;
    }
    EXPECT_EQ(Files(), before) << why;
  };
  refused(Post("/api/labels", json{{"segment", 99}, {"label", "safe"}}), 404, "unknown id");
  refused(Post("/api/labels", json{{"segment", 11}, {"label", "maybe"}}), 400, "bad label");
  refused(Post("/api/labels", json{{"segment", "11"}, {"label", "safe"}}), 400, "id as string");
  refused(Post("/api/labels", json{{"segment", 11}}), 400, "no label");
  refused(Post("/api/labels", json{{"segment", 11}, {"label", "safe"}, {"client", 7}}), 400,
          "client not a string");
  refused(Post("/api/labels", json{{"segment", 11}, {"label", "safe"}, {"client", "a b"}}), 400,
          "client with a blank");
  refused(Post("/api/labels", std::string("{\"segment\": 11, \"label\": "), authorised_), 400,
          "not JSON");
  refused(Post("/api/labels", std::string("[11, \"safe\"]"), authorised_), 400, "not an object");
  refused(
      client_->Post("/api/labels", json{{"segment", 11}, {"label", "safe"}}.dump(), "text/plain"),
      415, "a form a page of another site could send");
  const std::string big =
      json{{"segment", 11}, {"label", "safe"}, {"padding", std::string(70 * 1024, 'x')}}.dump();
  refused(Post("/api/labels", big, authorised_), 413, "body over 64 KiB");
  refused(client_->Get("/api/segments/99"), 404, "unknown id");
  refused(client_->Get("/api/segments/abc"), 404, "not an id");
  refused(client_->Get("/api/segments/-1"), 404, "negative id");
  for (const char* path :
       {"/labels.log", "/labels.csv", "/../labels.log", "/%2e%2e/labels.log", "/api/../labels.csv",
        "//etc/passwd", "/index.html", "/api/segments/10/../../labels.log"}) {
    const httplib::Result result = client_->Get(path);
    refused(result, 404, path);
    if (result) {
      EXPECT_EQ(result->body.find("\"seq\""), std::string::npos) << path;
    }
  }
  refused(client_->Get("/api/labels"), 404, "GET on a POST route");
  // A page of another site reaching 127.0.0.1 through a rebound DNS name.
  refused(client_->Get("/api/segments", {{"Host", "evil.example:" + std::to_string(port_)}}), 403,
          "foreign Host");
  EXPECT_EQ(queue_->events().size(), 1u);
}

TEST_F(LabelServerTest, WithATokenEveryRequestWithoutItIs401) {
  LabelServerOptions options;
  options.token = "0123456789abcdef0123";
  Start(options);
  EXPECT_EQ(server_->url(),
            "http://127.0.0.1:" + std::to_string(port_) + "/?token=0123456789abcdef0123");
  const std::string before = Files();
  const httplib::Headers wrong = {{"Authorization", "Bearer 0123456789abcdef0124"}};
  for (const httplib::Headers& headers : {httplib::Headers{}, wrong}) {
    EXPECT_EQ(Status(client_->Get("/", headers)), 401);
    EXPECT_EQ(Status(client_->Get("/api/segments", headers)), 401);
    EXPECT_EQ(Status(client_->Get("/api/segments/10", headers)), 401);
    EXPECT_EQ(Status(Post("/api/labels", json{{"segment", 10}, {"label", "safe"}}.dump(), headers)),
              401);
    EXPECT_EQ(Status(Post("/api/undo", std::string("{}"), headers)), 401);
    EXPECT_EQ(Status(client_->Get("/api/segments?token=nope", headers)), 401);
  }
  EXPECT_EQ(Files(), before);
  // The header or the URL's parameter lets one in.
  EXPECT_EQ(Status(client_->Get("/?token=0123456789abcdef0123")), 200);
  EXPECT_EQ(Status(Post("/api/labels", json{{"segment", 10}, {"label", "safe"}})), 200);
  EXPECT_EQ(queue_->events().size(), 1u);
}

TEST_F(LabelServerTest, ANonLoopbackHostGetsARandomTokenInItsUrl) {
  LabelServerOptions options;
  options.host = "0.0.0.0";
  Start(options);
  EXPECT_TRUE(server_->token_generated());
  EXPECT_EQ(server_->token().size(), 32u);
  EXPECT_NE(server_->url().find("?token=" + server_->token()), std::string::npos);
  EXPECT_EQ(Status(client_->Get("/api/segments")), 401);
  EXPECT_EQ(Status(client_->Get("/")), 401);
  EXPECT_EQ(Status(Post("/api/labels", json{{"segment", 10}, {"label", "safe"}}.dump(),
                        httplib::Headers{})),
            401);
  EXPECT_TRUE(queue_->events().empty());
  EXPECT_EQ(Get("/api/segments")["progress"]["total"], 5);
}

TEST_F(LabelServerTest, BadOptionsNameTheFlag) {
  EXPECT_TRUE(IsLoopbackHost("127.0.0.1"));
  EXPECT_TRUE(IsLoopbackHost("localhost"));
  EXPECT_TRUE(IsLoopbackHost("::1"));
  EXPECT_FALSE(IsLoopbackHost("0.0.0.0"));
  EXPECT_FALSE(IsLoopbackHost("192.168.1.2"));
  EXPECT_NE(RandomToken(), RandomToken());
  LabelQueue queue(dir_);
  const auto options = [](const std::string& host, int port, const std::string& token) {
    LabelServerOptions out;
    out.host = host;
    out.port = port;
    out.token = token;
    return out;
  };
  const auto refused = [&](const LabelServerOptions& given, const std::string& field) {
    try {
      LabelServer server(queue, given);
      server.Bind();
      ADD_FAILURE() << "accepted; expected an InputError naming " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  refused(options("127.0.0.1", 70000, ""), "--port");
  refused(options("127.0.0.1", -1, ""), "--port");
  refused(options("", 0, ""), "--host");
  refused(options("127.0.0.1", 0, "short"), "--token");
  refused(options("127.0.0.1", 0, "0123456789abcdef<>"), "--token");
  // A port another server holds.
  LabelServer holder(queue, options("127.0.0.1", 0, ""));
  const int taken = holder.Bind();
  refused(options("127.0.0.1", taken, ""), "--host/--port");
}

}  // namespace
}  // namespace rlsf::web
