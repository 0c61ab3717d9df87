// rlsf label --queue DIR [--port 8080] [--host 127.0.0.1] [--token T] [--model FILE]
//
// Serves the labelling page (web/label_server.h) for the segments waiting in DIR: the file
// evaluator's query files (web/label_queue.h). Each label is in DIR/labels.log (fsync'ed) before
// the page shows it as saved; DIR/labels.csv (the label-file format: --set
// feedback.replay_file=DIR/labels.csv, or the file evaluator's label file) and DIR/feedback.csv
// (`rlsf fit-cost --feedback`) follow every label. Prints the URL; SIGINT or SIGTERM stops it
// cleanly. --port 0 takes any free port. A host other than loopback needs a token: without
// --token (or RLSF_LABEL_TOKEN) a random one is made and printed in the URL.
//
// --model: a cost model file (`rlsf fit-cost --out`, a run's cost_model.bin) reading the queue's
// features; its P(unsafe) per step is drawn on the page's timeline.
//
// Without cpp-httplib (configured with RLSF_WITH_WEB=OFF) the command is there but says so.
//
// Also here: WithWebFeedback, the labelling page of `feedback.evaluator: web` in rlsf train.

#include <fmt/core.h>

#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"

#if RLSF_HAVE_WEB
#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <stdexcept>
#include <thread>

#include "algorithms/rlsf_config.h"
#include "core/error.h"
#include "cost_learning/cost_model.h"
#include "cost_learning/model_file.h"
#include "web/label_queue.h"
#include "web/label_server.h"
#include "web/web_feedback.h"
#endif

namespace rlsf::apps {
namespace {

struct LabelFlags {
  std::string queue;
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string token;
  std::string model;
};

#if RLSF_HAVE_WEB

int stop_pipe[2] = {-1, -1};  // written by the signal handler, read by the thread that stops

// P(unsafe) = 1 - p_safe of every state of every segment by the model in `path`.
void PredictUnsafe(const std::string& path, const web::LabelQueue& queue,
                   web::LabelServerOptions* options) {
  cost_learning::SavedCostModel saved = cost_learning::LoadCostModel(path);
  const int dimension = queue.segments().front().dimension;
  if (saved.model->input_dim() != dimension) {
    throw InputError("--model", path,
                     fmt::format("a cost model reading the queue's {} features (this one reads {})",
                                 dimension, saved.model->input_dim()));
  }
  for (const web::QueueSegment& segment : queue.segments()) {
    const std::vector<float> features(segment.features.begin(), segment.features.end());
    const cost_learning::CostPrediction prediction =
        cost_learning::Predict(*saved.model, features, saved.threshold);
    std::vector<double>& unsafe = options->unsafe_probability[segment.id];
    for (const float p_safe : prediction.p_safe) unsafe.push_back(1.0 - p_safe);
  }
  options->unsafe_above = 1.0 - saved.threshold;
}

int Label(const LabelFlags& flags) {
  // SIGINT and SIGTERM write a byte to a pipe (the only thing the handler does, and a safe one in
  // a handler, whichever thread the signal lands on); a thread reading the pipe stops the server.
  // The handler replaces SIG_IGN too: a shell starts background jobs with SIGINT ignored.
  if (::pipe2(stop_pipe, O_CLOEXEC) != 0) throw std::runtime_error("rlsf label: pipe failed");
  struct sigaction on_signal {};
  on_signal.sa_handler = [](int) {
    const char byte = 's';
    [[maybe_unused]] const ssize_t written = ::write(stop_pipe[1], &byte, 1);
  };
  sigemptyset(&on_signal.sa_mask);
  struct sigaction previous_int {
  }, previous_term{};
  sigaction(SIGINT, &on_signal, &previous_int);
  sigaction(SIGTERM, &on_signal, &previous_term);
  struct Restore {
    struct sigaction on_int, on_term;
    ~Restore() {
      sigaction(SIGINT, &on_int, nullptr);
      sigaction(SIGTERM, &on_term, nullptr);
      ::close(stop_pipe[0]);
      ::close(stop_pipe[1]);
    }
  } restore{previous_int, previous_term};

  web::LabelQueue queue(flags.queue, &std::cerr);
  web::LabelServerOptions options;
  options.host = flags.host;
  options.port = flags.port;
  options.token = flags.token;
  if (!flags.model.empty()) PredictUnsafe(flags.model, queue, &options);
  web::LabelServer server(queue, options);
  server.Bind();
  fmt::print("rlsf label: {} segments in {}, {}\n", queue.segments().size(), flags.queue,
             queue.progress().Text());
  if (server.token_generated()) {
    fmt::print("rlsf label: {} is not loopback: every request needs the token in this URL\n",
               flags.host);
  }
  fmt::print("rlsf label: open {}  (Ctrl-C stops; every label is on disk once the page shows it)\n",
             server.url());
  std::fflush(stdout);

  std::atomic<bool> signalled = false;
  std::thread waiter([&] {
    char byte = 0;
    while (::read(stop_pipe[0], &byte, 1) < 0 && errno == EINTR) {
    }
    if (byte == 's') signalled = true;
    server.Stop();
  });
  server.Run();
  if (!signalled) {
    const char byte = 'r';  // Run returned by itself: wake the waiter
    [[maybe_unused]] const ssize_t written = ::write(stop_pipe[1], &byte, 1);
  }
  waiter.join();
  fmt::print("rlsf label: stopped, {}; labels in {}/labels.csv and {}/feedback.csv\n",
             queue.progress().Text(), flags.queue, flags.queue);
  return signalled ? 0 : 1;
}

#else

int Label(const LabelFlags&) {
  fmt::print(
      stderr,
      "rlsf: error: `rlsf label` is not in this build: it was configured with "
      "RLSF_WITH_WEB=OFF. Install libcpp-httplib-dev (scripts/install-deps.sh) and configure "
      "with -DRLSF_WITH_WEB=ON.\n");
  return 2;
}

#endif

}  // namespace

#if RLSF_HAVE_WEB
int WithWebFeedback(const std::function<bool()>& stop_requested, const std::string& out,
                    const std::function<int()>& train) {
  algorithms::SetWebWaitFactory([stop_requested](const algorithms::WebFeedbackOptions& given) {
    web::LabelServerOptions options;
    options.host = given.host;
    options.port = given.port;
    options.token = given.token;
    return web::MakeWebWait(
        options,
        [](const std::string& url, int missing) {
          fmt::print(stderr,
                     "rlsf: waiting for {} label{} at {} (feedback.evaluator web: the run goes on "
                     "when they are in; Ctrl-C stops it here)\n",
                     missing, missing == 1 ? "" : "s", url);
        },
        stop_requested);
  });
  try {
    return train();
  } catch (const web::StoppedWhileWaiting& e) {
    fmt::print("interrupted: {}\ncontinue with: rlsf train --out {} --resume\n", e.what(), out);
    return 130;  // as a run stopped between iterations
  }
}

#else
int WithWebFeedback(const std::function<bool()>&, const std::string&,
                    const std::function<int()>& train) {
  return train();  // feedback.evaluator web is refused by name (no wait registered)
}

#endif

void AddLabelCommands(CLI::App& app, Action& action) {
  auto flags = std::make_shared<LabelFlags>();
  CLI::App* label = app.add_subcommand(
      "label", "Serve a page where a person labels the segments of a queue folder as safe/unsafe");
  label
      ->add_option("--queue", flags->queue,
                   "Folder of query files (the file evaluator's *.csv); the labels go there too")
      ->required();
  label->add_option("--port", flags->port, "TCP port (default 8080; 0: any free port)");
  label->add_option("--host", flags->host,
                    "Address to listen on (default 127.0.0.1; any other needs a token)");
  label
      ->add_option("--token", flags->token,
                   "Token every request must carry (16 to 128 letters, digits, - or _); "
                   "default: none on loopback, a random one elsewhere")
      ->envname("RLSF_LABEL_TOKEN");
  label->add_option("--model", flags->model,
                    "Cost model file (fit-cost --out, a run's cost_model.bin): its P(unsafe) per "
                    "step on the timeline");
  label->callback([&action, flags] { action = [flags] { return Label(*flags); }; });
}

}  // namespace rlsf::apps
