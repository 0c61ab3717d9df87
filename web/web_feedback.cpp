#include "web/web_feedback.h"

#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <thread>
#include <vector>

#include "core/io.h"
#include "web/label_queue.h"

namespace rlsf::web {

namespace {

// The segments of `file` in the queue without a safe or unsafe label.
int Missing(const LabelQueue& queue, const std::vector<const QueueSegment*>& round) {
  int missing = 0;
  for (const QueueSegment* segment : round) {
    const std::optional<CurrentLabel> label = queue.label(segment->id);
    missing += !label || label->label == SegmentLabel::kSkip;
  }
  return missing;
}

}  // namespace

cost_learning::FileEvaluator::WaitForLabels MakeWebWait(
    LabelServerOptions options, std::function<void(const std::string& url, int missing)> on_waiting,
    std::function<bool()> stop_requested) {
  return [options, on_waiting, stop_requested](const std::string& query_path,
                                               const std::string& label_path) {
    namespace fs = std::filesystem;
    LabelQueue queue(fs::path(query_path).parent_path().string());
    const std::string file = fs::path(query_path).filename().string();
    std::vector<const QueueSegment*> round;
    for (const QueueSegment& segment : queue.segments()) {
      if (segment.file == file) round.push_back(&segment);
    }
    int missing = Missing(queue, round);
    if (missing > 0) {
      LabelServer server(queue, options);
      server.Bind();
      std::thread serving([&server] { server.Run(); });
      const std::string url = server.url();
      if (on_waiting) on_waiting(url, missing);
      bool stopped = false;
      while (missing > 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
        if (stop_requested && stop_requested()) {
          stopped = true;
          break;
        }
        const int now = Missing(queue, round);
        if (now != missing && on_waiting) on_waiting(url, now);
        missing = now;
      }
      server.Stop();
      serving.join();
      if (stopped) {
        throw StoppedWhileWaiting(fmt::format(
            "stopped while waiting for {} of {} labels on the labelling page; the labels given "
            "so far are kept in {}/labels.log, and rlsf train --resume comes back to this round",
            missing, round.size(), queue.dir()));
      }
    }
    WriteFileWithChecksum(label_path, kLabelFileFormat, [&](std::ostream& out) {
      out << "segment_id,trajectory,begin,end,label\n";
      for (const QueueSegment* segment : round) {
        const bool unsafe = queue.label(segment->id)->label == SegmentLabel::kUnsafe;
        out << fmt::format("{},{},{},{},{}\n", segment->id, segment->trajectory, segment->begin,
                           segment->end, unsafe ? "unsafe" : "safe");
      }
    });
  };
}

}  // namespace rlsf::web
