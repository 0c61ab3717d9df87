#pragma once
// The wait of `feedback.evaluator: web` (algorithms/rlsf_config.h): a training run's query round
// on the labelling page. The RLSF loop writes the round's query file into the run's queue folder
// (RUN/feedback_queue/iteration_N_queries.csv); the wait serves that folder with a LabelServer
// until every segment of the file is labelled safe or unsafe (a skip is no label: the round waits
// for it), then writes the round's labels to the label path in the label-file format
// (segment_id,trajectory,begin,end,label) that the file evaluator reads back. Labels given before
// the wait (by a run stopped while waiting, now resumed at the same round) count, so a resumed
// round that is already labelled goes on without serving.
//
//   auto wait = web::MakeWebWait(options, on_waiting, stop_requested);
//   cost_learning::FileEvaluator evaluator(file_options, std::cin, std::cerr, wait);

#include <functional>
#include <string>

#include "cost_learning/evaluators.h"
#include "web/label_server.h"

namespace rlsf::web {

// The run was asked to stop (stop_requested) while the page waited for labels; the labels given
// so far are in the queue's log, and `rlsf train --resume` comes back to the same round.
class StoppedWhileWaiting : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// `on_waiting(url, missing)`: the page's address and how many of the round's segments still lack
// a label, at the start and whenever that number changes. `stop_requested` is polled (every
// 0.1 s): true ends the wait with StoppedWhileWaiting. Binding errors are InputErrors naming
// --host/--port (the options come from feedback.web_host, web_port, web_token).
cost_learning::FileEvaluator::WaitForLabels MakeWebWait(
    LabelServerOptions options, std::function<void(const std::string& url, int missing)> on_waiting,
    std::function<bool()> stop_requested);

}  // namespace rlsf::web
