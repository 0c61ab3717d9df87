#pragma once
// Progress of a training run: a one-line bar redrawn in place on a terminal (iteration, env
// steps, return, cost, lambda, time left), one plain line an iteration when the stream is not a
// terminal (a log file, a pipe, CI), or nothing.
//
//   ProgressDisplay progress(ProgressMode::kAuto, stderr);
//   progress.Start(first_iteration, total_iterations);
//   for (...) progress.Update(status);
//   progress.Finish();

#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>

#include "core/timer.h"

namespace rlsf {

enum class ProgressMode {
  kAuto,   // a bar on a terminal, plain lines otherwise
  kBar,    // a bar even when the stream is not a terminal
  kLines,  // one plain line an iteration
  kOff,
};
// "auto", "bar", "lines", "off".
const char* ProgressModeName(ProgressMode mode);

struct ProgressStatus {
  std::int64_t iteration = 0;  // iterations completed (1 after the first)
  std::int64_t env_steps = 0;
  double episode_return = std::numeric_limits<double>::quiet_NaN();  // NaN: not shown
  double episode_cost = std::numeric_limits<double>::quiet_NaN();
  double lambda = std::numeric_limits<double>::quiet_NaN();
};

class ProgressDisplay {
 public:
  // `stream` is borrowed (stderr by default). min_line_seconds: in line mode, the least time
  // between two lines (0: every iteration); the first and the last iteration are always printed.
  explicit ProgressDisplay(ProgressMode mode = ProgressMode::kAuto, std::FILE* stream = stderr,
                           double min_line_seconds = 0.0);
  ~ProgressDisplay();
  ProgressDisplay(const ProgressDisplay&) = delete;
  ProgressDisplay& operator=(const ProgressDisplay&) = delete;

  // The run goes from `first_iteration` iterations done to `total_iterations`; the time left is
  // estimated from this session's pace.
  void Start(std::int64_t first_iteration, std::int64_t total_iterations);
  void Update(const ProgressStatus& status);
  // A line of its own (clears the bar, prints, redraws it).
  void Message(std::string_view text);
  // Ends the bar's line.
  void Finish();

  bool is_bar() const { return bar_; }

  // The text of one status, no escape codes. A line: "iter 12/75  steps 49152  return -812.3
  // cost 4.20  lambda 0.310  elapsed 0:02  left 0:12"; with the bar (cut to `width`):
  // "[====>     ] 12/75  49152 steps  ret -812.3  cost 4.20  lam 0.310  0:02<0:12".
  // Exposed for tests.
  std::string StatusText(const ProgressStatus& status, bool with_bar, int width) const;

 private:
  void Draw(const ProgressStatus& status);
  std::FILE* stream_;
  bool enabled_ = true;
  bool bar_ = false;
  double min_line_seconds_;
  std::int64_t first_iteration_ = 0;
  std::int64_t total_iterations_ = 0;
  Stopwatch clock_;
  double last_draw_seconds_ = -1.0;
  bool bar_drawn_ = false;
  ProgressStatus last_status_;
};

}  // namespace rlsf
