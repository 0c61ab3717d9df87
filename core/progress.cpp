#include "core/progress.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"

namespace rlsf {
namespace {

std::string Clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "?";
  const auto total = static_cast<long long>(std::llround(seconds));
  char buffer[32];
  if (total >= 3600) {
    std::snprintf(buffer, sizeof(buffer), "%lld:%02lld:%02lld", total / 3600, (total / 60) % 60,
                  total % 60);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%lld:%02lld", total / 60, total % 60);
  }
  return buffer;
}

std::string Steps(std::int64_t steps) {
  char buffer[32];
  if (steps >= 10'000'000) {
    std::snprintf(buffer, sizeof(buffer), "%.1fM", static_cast<double>(steps) / 1e6);
  } else if (steps >= 100'000) {
    std::snprintf(buffer, sizeof(buffer), "%.0fk", static_cast<double>(steps) / 1e3);
  } else {
    std::snprintf(buffer, sizeof(buffer), "%lld", static_cast<long long>(steps));
  }
  return buffer;
}

std::string Number(const char* name, double value, const char* format) {
  if (std::isnan(value)) return "";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return std::string("  ") + name + " " + buffer;
}

int TerminalWidth(std::FILE* stream) {
  winsize size{};
  if (::ioctl(::fileno(stream), TIOCGWINSZ, &size) == 0 && size.ws_col > 20) return size.ws_col;
  return 80;
}

}  // namespace

const char* ProgressModeName(ProgressMode mode) {
  switch (mode) {
    case ProgressMode::kAuto:
      return "auto";
    case ProgressMode::kBar:
      return "bar";
    case ProgressMode::kLines:
      return "lines";
    case ProgressMode::kOff:
      return "off";
  }
  return "?";
}

ProgressDisplay::ProgressDisplay(ProgressMode mode, std::FILE* stream, double min_line_seconds)
    : stream_(stream), min_line_seconds_(min_line_seconds) {
  RLSF_CHECK(stream_ != nullptr || mode == ProgressMode::kOff);
  enabled_ = mode != ProgressMode::kOff;
  bar_ = mode == ProgressMode::kBar ||
         (mode == ProgressMode::kAuto && stream_ != nullptr && ::isatty(::fileno(stream_)) == 1);
}

ProgressDisplay::~ProgressDisplay() { Finish(); }

void ProgressDisplay::Start(std::int64_t first_iteration, std::int64_t total_iterations) {
  first_iteration_ = first_iteration;
  total_iterations_ = total_iterations;
  clock_.Restart();
  last_draw_seconds_ = -1.0;
}

std::string ProgressDisplay::StatusText(const ProgressStatus& status, bool with_bar,
                                        int width) const {
  const double elapsed = clock_.ElapsedSeconds();
  const std::int64_t done = status.iteration - first_iteration_;
  const std::int64_t remaining = total_iterations_ - status.iteration;
  const double left = done > 0
                          ? elapsed / static_cast<double>(done) * static_cast<double>(remaining)
                          : std::numeric_limits<double>::quiet_NaN();
  const std::string left_text = remaining == 0 ? std::string("0:00") : Clock(left);
  const std::string iterations =
      std::to_string(status.iteration) + "/" + std::to_string(total_iterations_);
  if (!with_bar) {
    return "iter " + iterations + "  steps " + Steps(status.env_steps) +
           Number("return", status.episode_return, "%.1f") +
           Number("cost", status.episode_cost, "%.2f") + Number("lambda", status.lambda, "%.3f") +
           "  elapsed " + Clock(elapsed) + "  left " + left_text;
  }
  // On a terminal, short labels and tqdm's "elapsed<left" leave room for a bar in 80 columns.
  const std::string text =
      iterations + "  " + Steps(status.env_steps) + " steps" +
      Number("ret", status.episode_return, "%.1f") + Number("cost", status.episode_cost, "%.2f") +
      Number("lam", status.lambda, "%.3f") + "  " + Clock(elapsed) + "<" + left_text;
  const int bar_width = std::min(30, width - static_cast<int>(text.size()) - 4);
  if (bar_width < 5) return text.substr(0, static_cast<std::size_t>(std::max(0, width - 1)));
  const double fraction = total_iterations_ > 0
                              ? std::clamp(static_cast<double>(status.iteration) /
                                               static_cast<double>(total_iterations_),
                                           0.0, 1.0)
                              : 1.0;
  const int filled = static_cast<int>(std::floor(fraction * bar_width));
  std::string bar = "[" + std::string(static_cast<std::size_t>(filled), '=');
  if (filled < bar_width) bar += '>';
  bar += std::string(static_cast<std::size_t>(std::max(0, bar_width - filled - 1)), ' ') + "] ";
  return bar + text;
}

void ProgressDisplay::Draw(const ProgressStatus& status) {
  if (bar_) {
    const std::string text = StatusText(status, true, TerminalWidth(stream_));
    std::fprintf(stream_, "\r%s\x1b[K", text.c_str());
    bar_drawn_ = true;
  } else {
    std::fprintf(stream_, "%s\n", StatusText(status, false, 0).c_str());
  }
  std::fflush(stream_);
}

void ProgressDisplay::Update(const ProgressStatus& status) {
  if (!enabled_) return;
  last_status_ = status;
  const double now = clock_.ElapsedSeconds();
  const bool first = status.iteration == first_iteration_ + 1;
  const bool last = status.iteration >= total_iterations_;
  // A bar redraws at most 10 times a second; lines follow min_line_seconds.
  const double interval = bar_ ? 0.1 : min_line_seconds_;
  if (!first && !last && last_draw_seconds_ >= 0 && now - last_draw_seconds_ < interval) return;
  last_draw_seconds_ = now;
  Draw(status);
}

void ProgressDisplay::Message(std::string_view text) {
  if (!enabled_) return;
  if (bar_ && bar_drawn_) std::fprintf(stream_, "\r\x1b[K");
  std::fprintf(stream_, "%.*s\n", static_cast<int>(text.size()), text.data());
  if (bar_ && bar_drawn_) Draw(last_status_);
  std::fflush(stream_);
}

void ProgressDisplay::Finish() {
  if (!enabled_) return;
  if (bar_ && bar_drawn_) {
    std::fprintf(stream_, "\n");
    std::fflush(stream_);
  }
  bar_drawn_ = false;
}

}  // namespace rlsf
