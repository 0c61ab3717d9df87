#pragma once
// A labelling queue: the segments waiting for a person in a folder, and the labels given so far,
// stored so that no acknowledged label is ever lost (`rlsf label` serves it as a web page).
//
//   web::LabelQueue queue("feedback_queue");           // reads the query files, replays the log
//   queue.Label(17, "unsafe", "tab-3f2a");             // on disk (fsync) when it returns
//   queue.Undo("tab-3f2a");                            // takes that client's last label back
//
// THE FOLDER
//   DIR/*.csv      the query files (every .csv file but labels.csv and feedback.csv), in the file
//                  evaluator's format (cost_learning/evaluators.h): one row per state,
//                  segment_id,trajectory,begin,end,step,x0,...,x{D-1},label. The rows of a segment
//                  are consecutive, one per step from begin to end - 1; a segment_id appears in one
//                  file only; every file has the same D. The label column is not read (labels come
//                  from the log). Anything else is an InputError naming the file, line and column.
//   DIR/labels.log the record, append-only, one JSON object a line, each fsync'ed before Label()
//                  or Undo() returns:
//                    {"seq":7,"segment":17,"label":"unsafe","client":"tab-3f2a","time":"...",
//                     "fnv1a64":"..."}
//                    {"seq":8,"segment":17,"label":"undo","undoes":7,"client":"tab-3f2a",...}
//                  seq counts from 1 in the order the queue accepted the events; time is UTC
//                  (ISO 8601, milliseconds), for people only; fnv1a64 is the FNV-1a of the
//                  line's JSON without it (keys sorted): a line changed since is refused, naming
//                  the line (logs of before, with no checksum on any line, are still read).
//   DIR/labels.csv the labels so far in the label-file format ReadSegmentLabelsCsv and the replay
//                  evaluator read: segment_id,trajectory,begin,end,label with label safe or
//                  unsafe, one row per labelled segment (skipped and unlabelled ones have none).
//   DIR/feedback.csv the labelled segments in the feedback format of `rlsf collect`
//                  (segment_id,unsafe,true_cost,x0...; true_cost nan: a person gives no cost), what
//                  `rlsf fit-cost --feedback` reads.
//   The two CSV files are derived from the log: each is rewritten atomically (temporary file, then
//   rename) after every event and again on every open, so they are never half-written.
//
// WHAT A SEGMENT'S LABEL IS
//   The label of the live (not undone) safe/unsafe/skip event of highest seq for that segment;
//   none when there is no live event. So when two clients label one segment, the later accepted
//   label wins (last write wins by sequence number) and both events stay in the log. Undo(client)
//   takes back that client's latest live label event, whichever segment it was for; the segment
//   then shows the label of its next most recent live event (possibly another client's), or none.
//
// OPENING
//   The state is rebuilt from labels.log. A last line that is torn (no final newline, or not a
//   whole JSON object: a write cut by a crash) is ignored with a warning and cut off the file; an
//   event is only acknowledged after its whole line is on disk, so no acknowledged label is lost.
//   A bad line anywhere else, an event for a segment the query files do not hold, or seq out of
//   order is an InputError naming the log, the line and the field. The log is locked (flock) while
//   the queue is open: a second queue on the same folder, in this process or another, is refused.
//
// ERRORS
//   An unknown segment id, a label that is not safe/unsafe/skip, or an undo with nothing to undo
//   is an InputError naming the field and the value, and changes nothing (no log line, no file).
//   Methods are safe to call from several threads at once (one mutex).

#include <cstdint>
#include <iosfwd>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace rlsf::web {

enum class SegmentLabel { kSafe, kUnsafe, kSkip };
const char* SegmentLabelName(SegmentLabel label);  // "safe", "unsafe", "skip"
// "safe", "unsafe", "skip" (exactly, lower case); InputError naming `field` otherwise.
SegmentLabel ParseSegmentLabel(std::string_view text, const std::string& field = "label");

// One segment of the queue, as read from its query file.
struct QueueSegment {
  std::int64_t id = 0;          // segment_id
  std::int64_t trajectory = 0;  // trajectory id
  int begin = 0;                // steps [begin, end) of its trajectory
  int end = 0;
  int dimension = 0;
  std::vector<double> features;  // (length x dimension), row-major, the query file's values
  std::string file;              // the query file it came from (its name within DIR)
  int length() const { return end - begin; }
};

// One line of labels.log.
struct LabelEvent {
  std::int64_t sequence = 0;
  std::int64_t segment_id = 0;
  std::string label;        // "safe", "unsafe", "skip" or "undo"
  std::int64_t undoes = 0;  // undo: the seq of the event taken back; else 0
  std::string client;
  std::string time;  // UTC, ISO 8601
};

// The current label of a segment (see WHAT A SEGMENT'S LABEL IS).
struct CurrentLabel {
  SegmentLabel label = SegmentLabel::kSkip;
  std::int64_t sequence = 0;  // the event that set it
  std::string client;
};

struct QueueProgress {
  int total = 0;     // segments in the queue
  int labelled = 0;  // labelled safe or unsafe
  int skipped = 0;   // skipped (and not labelled since)
  int safe = 0;
  int unsafe = 0;
  std::string Text() const;  // "12 of 40 labelled (3 skipped)"
};

class LabelQueue {
 public:
  // Reads DIR's query files and replays DIR/labels.log (created when absent). Warnings (a torn
  // last log line) go to `warnings` when not null. InputError: DIR missing, no query file, a
  // malformed query file or log (see above), or the queue already open elsewhere.
  explicit LabelQueue(const std::string& dir, std::ostream* warnings = nullptr);
  ~LabelQueue();
  LabelQueue(const LabelQueue&) = delete;
  LabelQueue& operator=(const LabelQueue&) = delete;

  const std::string& dir() const { return dir_; }
  // In the order of the files' names, then of the rows.
  const std::vector<QueueSegment>& segments() const { return segments_; }
  // InputError naming `segment` for an id the queue does not hold.
  const QueueSegment& segment(std::int64_t id) const;
  bool contains(std::int64_t id) const { return index_.count(id) > 0; }

  // The segment's current label; nullopt when it has none. InputError for an unknown id.
  std::optional<CurrentLabel> label(std::int64_t id) const;
  QueueProgress progress() const;
  // Every segment's current label (in the order of segments()) and the progress, read together
  // (one lock): a list that agrees with its progress line while other clients label.
  struct Snapshot {
    std::vector<std::optional<CurrentLabel>> labels;
    QueueProgress progress;
  };
  Snapshot snapshot() const;
  std::vector<LabelEvent> events() const;  // the log as replayed, oldest first

  // Records `label` ("safe", "unsafe" or "skip") for segment `id` from `client` (any string up to
  // 128 characters of letters, digits and -_.:; empty means "anonymous"). Returns the event once
  // its log line is on disk.
  LabelEvent Label(std::int64_t id, std::string_view label, std::string_view client);
  // Takes back `client`'s latest live label; InputError when it has none.
  LabelEvent Undo(std::string_view client);

 private:
  void ReadQueryFiles();
  void ReplayLog(std::ostream* warnings);
  void Apply(const LabelEvent& event);   // updates the in-memory state; the event is valid
  void Append(const LabelEvent& event);  // one line, fsync'ed; std::runtime_error on failure
  void WriteDerivedFiles() const;
  // Numbers and stamps a new event, then appends, applies and rewrites (the mutex held).
  LabelEvent Commit(LabelEvent event);
  std::string NormalisedClient(std::string_view client) const;
  std::optional<CurrentLabel> CurrentOf(std::int64_t id) const;
  QueueProgress ProgressLocked() const;

  std::string dir_;
  std::string log_path_;
  int log_fd_ = -1;
  std::vector<QueueSegment> segments_;
  // Per segment, its feedback.csv rows without "segment_id,unsafe" (",nan,x0,...\n"), formatted
  // once: feedback.csv is rewritten after every label.
  std::vector<std::string> feedback_tails_;
  std::unordered_map<std::int64_t, std::size_t> index_;  // segment id -> position in segments_
  std::vector<LabelEvent> events_;
  std::unordered_map<std::int64_t, std::size_t> event_index_;  // seq -> position in events_
  std::vector<bool> undone_;                                   // per event: taken back
  std::int64_t next_sequence_ = 1;
  bool checksummed_log_ = false;  // a line with a checksum was read: the later ones need one too
  mutable std::mutex mutex_;
};

}  // namespace rlsf::web
