#pragma once
// A progress bar on stderr for long runs: shown only when stderr is a terminal, the run has taken
// more than about a second, and the user did not ask for quiet or JSON output.
#include <cpsm/plan/progress.hpp>

#include <chrono>
#include <algorithm>
#include <cstdio>
#include <fmt/format.h>
#include <mutex>
#include <string>
#include <unistd.h>

namespace cpsm::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool allowed) : enabled_(allowed && isatty(STDERR_FILENO)) {}
  ~ProgressBar() { finish(); }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// A callback for the library (thread-safe).
  ProgressFn callback() {
    if (!enabled_) return {};
    return [this](const Progress& p) { update(p); };
  }

  void update(const Progress& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < 1.0) return;
    std::string bar;
    if (p.total > 0) {
      const std::size_t width = 30, filled = width * std::min(p.done, p.total) / p.total;
      bar = fmt::format(" [{}{}] {}/{}", std::string(filled, '#'), std::string(width - filled, '-'), p.done, p.total);
    } else if (p.done > 0) {
      bar = fmt::format(" ({})", p.done);
    }
    const std::string line = fmt::format("\r{}{}  {:.1f} s", p.stage, bar, elapsed);
    std::fprintf(stderr, "%s\033[K", line.c_str());
    std::fflush(stderr);
    shown_ = true;
  }

  /// Clears the bar's line.
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  bool enabled_;
  bool shown_ = false;
  std::mutex mutex_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace cpsm::cli
