#pragma once
// The labelling page's server: one page and a JSON API over a LabelQueue (cpp-httplib).
//
//   web::LabelQueue queue(dir);
//   web::LabelServer server(queue, options);  // host 127.0.0.1, port 8080 by default
//   server.Bind();                  // InputError when the address cannot be had
//   std::cout << server.url();      // http://127.0.0.1:8080/ (with ?token=... when there is one)
//   server.Run();                   // until Stop(), from another thread or a signal thread
//
// ROUTES (all answers JSON but the page; an error is {"error": "..."} with its status)
//   GET  /                    the page (HTML, CSS and JS in the binary)
//   GET  /api/segments        {"progress": {total, labelled, skipped, safe, unsafe, text},
//                              "segments": [{id, trajectory, begin, end, length, file,
//                                            label: "safe"|"unsafe"|"skip"|null, seq, client}]}
//   GET  /api/segments/ID     one segment with "dimension" and "states": [[x0, ...], ...],
//                             "frames": whether it has frames, and with a model
//                             "unsafe_probability": [p, ...] and "unsafe_above"
//   GET  /api/segments/ID/frames  the simulator's picture of each of its steps, replayed from the
//                             replay file beside its query file (web/segment_frames.h:
//                             FramesJson); 404 when it has none
//   POST /api/labels          {"segment": ID, "label": "safe"|"unsafe"|"skip", "client": "..."}
//                             -> {"event": {...}, "segment": {...}, "progress": {...}}, once the
//                             label is on disk (LabelQueue::Label)
//   POST /api/undo            {"client": "..."} -> the undo event, the segment it changed, progress
//   Anything else is 404; POST bodies must be application/json (415: a browser cannot send that
//   across origins without asking first), at most max_body_bytes (413). An unknown segment is 404,
//   a bad body or value 400, an undo with nothing to undo 409: none of them changes anything.
//
// SECURITY
//   The default host is 127.0.0.1. With a token, every request must carry it (header
//   "Authorization: Bearer T", or ?token=T in the URL, which the page then sends as the header)
//   or gets 401. Any host that is not loopback requires a token: when none is given a random one
//   is made (token_generated()) and is part of url(). Without a token (loopback only) the Host
//   header must name the loopback address, so that a page of another site cannot reach the API
//   through a DNS name rebound to 127.0.0.1.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "web/label_queue.h"

namespace rlsf::web {

struct LabelServerOptions {
  std::string host = "127.0.0.1";
  int port = 8080;    // 0: any free port (Bind() returns it)
  std::string token;  // empty: none on loopback, a random one elsewhere
  std::size_t max_body_bytes = 64 * 1024;
  // A classifier's view, drawn on the page's timeline: per segment id, P(unsafe) of each state
  // (1 - p_safe; computed once by the caller, e.g. `rlsf label --model`); empty: no model. A
  // state is called unsafe when P(unsafe) > unsafe_above (1 - the model's threshold tau).
  std::unordered_map<std::int64_t, std::vector<double>> unsafe_probability;
  double unsafe_above = 0.5;
};

// 127.0.0.1 (any 127.x.y.z), ::1 and localhost.
bool IsLoopbackHost(const std::string& host);
// 32 hexadecimal digits from std::random_device.
std::string RandomToken();

class LabelServer {
 public:
  // InputError naming the field for a port outside [0, 65535], an empty host, or a token that is
  // not 16 to 128 letters, digits, - or _; naming the file for a bad replay file in the queue.
  LabelServer(LabelQueue& queue, LabelServerOptions options);
  ~LabelServer();
  LabelServer(const LabelServer&) = delete;
  LabelServer& operator=(const LabelServer&) = delete;

  // Binds the address; returns the port. InputError naming --host/--port when it cannot.
  int Bind();
  // Serves until Stop(); Bind() first.
  void Run();
  // Safe from any thread; Run() returns soon after.
  void Stop();

  const std::string& token() const { return options_.token; }
  bool token_generated() const { return token_generated_; }
  int port() const { return port_; }
  std::string url() const;

 private:
  struct Impl;
  LabelQueue& queue_;
  LabelServerOptions options_;
  bool token_generated_ = false;
  int port_ = -1;
  std::unique_ptr<Impl> impl_;
};

// The page (label_page.cpp).
const char* LabelPageHtml();

}  // namespace rlsf::web
