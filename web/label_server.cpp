#include "web/label_server.h"

#include <fmt/format.h>
#include <httplib.h>
#include <sys/socket.h>

#include <algorithm>
#include <cctype>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>

#include "core/error.h"
#include "web/segment_frames.h"

namespace rlsf::web {
namespace {

using json = nlohmann::json;

constexpr const char* kJson = "application/json";

json ProgressJson(const QueueProgress& progress) {
  return {{"total", progress.total}, {"labelled", progress.labelled}, {"skipped", progress.skipped},
          {"safe", progress.safe},   {"unsafe", progress.unsafe},     {"text", progress.Text()}};
}

json EventJson(const LabelEvent& event) {
  json out = {{"seq", event.sequence},
              {"segment", event.segment_id},
              {"label", event.label},
              {"client", event.client},
              {"time", event.time}};
  if (event.label == "undo") out["undoes"] = event.undoes;
  return out;
}

json SegmentSummaryJson(const QueueSegment& segment, const std::optional<CurrentLabel>& current) {
  json out = {{"id", segment.id},   {"trajectory", segment.trajectory}, {"begin", segment.begin},
              {"end", segment.end}, {"length", segment.length()},       {"file", segment.file}};
  if (current) {
    out["label"] = SegmentLabelName(current->label);
    out["seq"] = current->sequence;
    out["client"] = current->client;
  } else {
    out["label"] = nullptr;
  }
  return out;
}

void Reply(httplib::Response& response, int status, const json& body) {
  response.status = status;
  response.set_content(body.dump(), kJson);
}

void Fail(httplib::Response& response, int status, const std::string& message) {
  Reply(response, status, json{{"error", message}});
}

// Compares without stopping at the first difference (the time says nothing of the token).
bool SameToken(const std::string& given, const std::string& token) {
  if (given.size() != token.size()) return false;
  unsigned char difference = 0;
  for (std::size_t i = 0; i < token.size(); ++i) {
    difference |= static_cast<unsigned char>(given[i] ^ token[i]);
  }
  return difference == 0;
}

// "host:port" without the port, brackets kept off an IPv6 address.
std::string HostOfHeader(const std::string& header) {
  if (!header.empty() && header.front() == '[') {
    const std::size_t close = header.find(']');
    return close == std::string::npos ? header : header.substr(1, close - 1);
  }
  return header.substr(0, header.find(':'));
}

// The JSON object of a POST body; a 4xx answer (and nullopt) when it is not one.
std::optional<json> JsonBody(const httplib::Request& request, httplib::Response& response) {
  const std::string type = request.get_header_value("Content-Type");
  if (type.rfind(kJson, 0) != 0) {
    Fail(response, 415,
         fmt::format("Content-Type: got '{}', expected application/json", type.substr(0, 64)));
    return std::nullopt;
  }
  json body = json::parse(request.body, nullptr, /*allow_exceptions=*/false);
  if (body.is_discarded() || !body.is_object()) {
    Fail(response, 400, "body: expected a JSON object");
    return std::nullopt;
  }
  return body;
}

// body["client"] as a string ("" when absent); false and a 400 answer when it is not a string.
bool ClientOf(const json& body, httplib::Response& response, std::string* client) {
  const auto found = body.find("client");
  if (found == body.end()) return true;
  if (!found->is_string()) {
    Fail(response, 400, "client: got " + found->dump().substr(0, 64) + ", expected a string");
    return false;
  }
  *client = found->get<std::string>();
  return true;
}

}  // namespace

bool IsLoopbackHost(const std::string& host) {
  return host == "localhost" || host == "::1" || host == "[::1]" || host.rfind("127.", 0) == 0;
}

std::string RandomToken() {
  std::random_device device;
  std::string token;
  for (int i = 0; i < 4; ++i) token += fmt::format("{:08x}", device());
  return token;
}

struct LabelServer::Impl {
  httplib::Server server;
  std::unique_ptr<SegmentFrames> frames;  // the segments that have a replay file
};

LabelServer::LabelServer(LabelQueue& queue, LabelServerOptions options)
    : queue_(queue), options_(std::move(options)), impl_(std::make_unique<Impl>()) {
  impl_->frames = std::make_unique<SegmentFrames>(queue_);
  if (options_.port < 0 || options_.port > 65535) {
    throw InputError("--port", std::to_string(options_.port),
                     "a TCP port in [1, 65535] (0: any free port)");
  }
  if (options_.host.empty()) throw InputError("--host", "", "an address such as 127.0.0.1");
  if (!options_.token.empty()) {
    const bool allowed = std::all_of(options_.token.begin(), options_.token.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
    });
    if (!allowed || options_.token.size() < 16 || options_.token.size() > 128) {
      throw InputError("--token", "(" + std::to_string(options_.token.size()) + " characters)",
                       "16 to 128 letters, digits, - or _");
    }
  } else if (!IsLoopbackHost(options_.host)) {
    options_.token = RandomToken();
    token_generated_ = true;
  }

  httplib::Server& server = impl_->server;
  server.set_payload_max_length(options_.max_body_bytes);
  // httplib's default sets SO_REUSEPORT, with which a second server binds the same port and the
  // kernel shares the connections between the two: a busy port must be refused instead.
  server.set_socket_options([](int socket) {
    int yes = 1;
    ::setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
  });
  server.set_keep_alive_timeout(2);
  // Small answers: without TCP_NODELAY each one waits for the client's delayed ACK (40 ms).
  server.set_tcp_nodelay(true);

  server.set_pre_routing_handler(
      [this](const httplib::Request& request, httplib::Response& response) {
        if (!options_.token.empty()) {
          std::string given;
          const std::string authorization = request.get_header_value("Authorization");
          if (authorization.rfind("Bearer ", 0) == 0) {
            given = authorization.substr(7);
          } else if (request.has_param("token")) {
            given = request.get_param_value("token");
          }
          if (!SameToken(given, options_.token)) {
            Fail(response, 401, "a token is required: open the URL `rlsf label` printed");
            return httplib::Server::HandlerResponse::Handled;
          }
        } else if (!IsLoopbackHost(HostOfHeader(request.get_header_value("Host")))) {
          Fail(response, 403, "Host: expected a loopback address (127.0.0.1 or localhost)");
          return httplib::Server::HandlerResponse::Handled;
        }
        return httplib::Server::HandlerResponse::Unhandled;
      });

  // Every 4xx/5xx gets a JSON body (404 for unknown paths, 413 for big bodies come from httplib).
  server.set_error_handler(httplib::Server::HandlerWithResponse(
      [](const httplib::Request&, httplib::Response& response) {
        if (!response.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
        Fail(response, response.status,
             response.status == 404   ? "not found"
             : response.status == 413 ? "the body is too large"
                                      : "refused");
        return httplib::Server::HandlerResponse::Handled;
      }));
  server.set_exception_handler(
      [](const httplib::Request&, httplib::Response& response, std::exception_ptr error) {
        try {
          std::rethrow_exception(error);
        } catch (const InputError& e) {
          Fail(response, 400, e.what());
        } catch (const std::exception& e) {
          Fail(response, 500, e.what());
        } catch (...) {
          Fail(response, 500, "unknown error");
        }
      });

  server.Get("/", [](const httplib::Request&, httplib::Response& response) {
    response.set_header("Content-Security-Policy",
                        "default-src 'none'; script-src 'unsafe-inline'; style-src "
                        "'unsafe-inline'; connect-src 'self'; img-src 'self' data:");
    response.set_header("Referrer-Policy", "no-referrer");  // the token is in the URL
    response.set_header("X-Content-Type-Options", "nosniff");
    response.set_header("Cache-Control", "no-store");
    response.set_content(LabelPageHtml(), "text/html; charset=utf-8");
  });

  server.Get("/api/segments", [this](const httplib::Request&, httplib::Response& response) {
    const LabelQueue::Snapshot snapshot = queue_.snapshot();
    json segments = json::array();
    for (std::size_t i = 0; i < queue_.segments().size(); ++i) {
      segments.push_back(SegmentSummaryJson(queue_.segments()[i], snapshot.labels[i]));
    }
    Reply(response, 200,
          json{{"progress", ProgressJson(snapshot.progress)}, {"segments", std::move(segments)}});
  });

  server.Get(R"(/api/segments/(\d{1,15}))",
             [this](const httplib::Request& request, httplib::Response& response) {
               const std::int64_t id = std::stoll(request.matches[1].str());
               if (!queue_.contains(id)) {
                 Fail(response, 404,
                      fmt::format("segment: got {}, expected a segment_id of the "
                                  "queue",
                                  id));
                 return;
               }
               const QueueSegment& segment = queue_.segment(id);
               json out = SegmentSummaryJson(segment, queue_.label(id));
               out["dimension"] = segment.dimension;
               json states = json::array();
               for (int t = 0; t < segment.length(); ++t) {
                 const auto row = segment.features.begin() + t * segment.dimension;
                 states.push_back(std::vector<double>(row, row + segment.dimension));
               }
               out["states"] = std::move(states);
               out["frames"] = impl_->frames->has(id);
               const auto model = options_.unsafe_probability.find(id);
               if (model != options_.unsafe_probability.end()) {
                 out["unsafe_probability"] = model->second;
                 out["unsafe_above"] = options_.unsafe_above;
               }
               Reply(response, 200, out);
             });

  server.Get(R"(/api/segments/(\d{1,15})/frames)",
             [this](const httplib::Request& request, httplib::Response& response) {
               const std::int64_t id = std::stoll(request.matches[1].str());
               if (!queue_.contains(id) || !impl_->frames->has(id)) {
                 Fail(response, 404,
                      fmt::format("segment: got {}, expected a segment_id of the queue whose "
                                  "query file has a replay file",
                                  id));
                 return;
               }
               Reply(response, 200, FramesJson(impl_->frames->Frames(queue_.segment(id))));
             });

  server.Post("/api/labels", [this](const httplib::Request& request, httplib::Response& response) {
    const std::optional<json> body = JsonBody(request, response);
    if (!body) return;
    const auto segment = body->find("segment");
    if (segment == body->end() || !segment->is_number_integer()) {
      Fail(response, 400,
           "segment: got " + (segment == body->end() ? "nothing" : segment->dump().substr(0, 64)) +
               ", expected an integer segment_id");
      return;
    }
    const auto label = body->find("label");
    if (label == body->end() || !label->is_string()) {
      Fail(response, 400,
           "label: got " + (label == body->end() ? "nothing" : label->dump().substr(0, 64)) +
               ", expected one of safe, unsafe, skip");
      return;
    }
    std::string client;
    if (!ClientOf(*body, response, &client)) return;
    const std::int64_t id = segment->get<std::int64_t>();
    if (!queue_.contains(id)) {
      Fail(response, 404, fmt::format("segment: got {}, expected a segment_id of the queue", id));
      return;
    }
    const LabelEvent event = queue_.Label(id, label->get<std::string>(), client);
    Reply(response, 200,
          json{{"event", EventJson(event)},
               {"segment", SegmentSummaryJson(queue_.segment(id), queue_.label(id))},
               {"progress", ProgressJson(queue_.progress())}});
  });

  server.Post("/api/undo", [this](const httplib::Request& request, httplib::Response& response) {
    const std::optional<json> body = JsonBody(request, response);
    if (!body) return;
    std::string client;
    if (!ClientOf(*body, response, &client)) return;
    LabelEvent event;
    try {
      event = queue_.Undo(client);
    } catch (const InputError& e) {
      Fail(response, e.field() == "undo" ? 409 : 400, e.what());
      return;
    }
    Reply(response, 200,
          json{{"event", EventJson(event)},
               {"segment", SegmentSummaryJson(queue_.segment(event.segment_id),
                                              queue_.label(event.segment_id))},
               {"progress", ProgressJson(queue_.progress())}});
  });
}

LabelServer::~LabelServer() { Stop(); }

int LabelServer::Bind() {
  httplib::Server& server = impl_->server;
  if (options_.port == 0) {
    port_ = server.bind_to_any_port(options_.host);
  } else if (server.bind_to_port(options_.host, options_.port)) {
    port_ = options_.port;
  } else {
    port_ = -1;
  }
  if (port_ <= 0) {
    throw InputError(
        fmt::format("--host/--port: cannot listen on {} port {}: expected an address "
                    "of this machine and a port no other program uses",
                    options_.host, options_.port));
  }
  return port_;
}

void LabelServer::Run() {
  if (port_ <= 0) throw std::logic_error("LabelServer::Run before Bind");
  impl_->server.listen_after_bind();
}

void LabelServer::Stop() { impl_->server.stop(); }

std::string LabelServer::url() const {
  const std::string host =
      options_.host.find(':') != std::string::npos && options_.host.front() != '['
          ? "[" + options_.host + "]"
          : options_.host;
  std::string url = fmt::format("http://{}:{}/", host, port_);
  if (!options_.token.empty()) url += "?token=" + options_.token;
  return url;
}

}  // namespace rlsf::web
