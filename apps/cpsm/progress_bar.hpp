#pragma once
// A progress bar on stderr for long runs: shown only when stderr is a terminal, the run has taken
// more than about a second, and the user did not ask for quiet or JSON output. A ticker redraws
// it four times a second, so that a phase that reports nothing for a while (a long schedule, the
// verification) still shows its name and a running clock.
#include <cpsm/plan/progress.hpp>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fmt/format.h>
#include <mutex>
#include <string>
#include <thread>
#include <unistd.h>

namespace cpsm::cli {

class ProgressBar {
 public:
  explicit ProgressBar(bool allowed) : enabled_(allowed && isatty(STDERR_FILENO)) {
    if (enabled_) ticker_ = std::thread([this] { tick(); });
  }
  ~ProgressBar() {
    finish();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    if (ticker_.joinable()) ticker_.join();
  }
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  /// A callback for the library (thread-safe).
  ProgressFn callback() {
    if (!enabled_) return {};
    return [this](const Progress& p) { update(p); };
  }

  void update(const Progress& p) {
    if (!enabled_) return;
    std::lock_guard<std::mutex> lock(mutex_);
    stage_ = std::string(p.stage);
    done_ = p.done;
    total_ = p.total;
    active_ = true;
    draw();
  }

  /// Clears the bar's line; the ticker stays quiet until the next update.
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    active_ = false;
    if (shown_) std::fprintf(stderr, "\r\033[K");
    shown_ = false;
  }

 private:
  void tick() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopping_) {
      wake_.wait_for(lock, std::chrono::milliseconds(250));
      if (!stopping_ && active_) draw();
    }
  }

  void draw() {  // with mutex_ held
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    if (elapsed < 1.0) return;
    std::string bar;
    if (total_ > 0) {
      const std::size_t width = 30, filled = width * std::min(done_, total_) / total_;
      bar = fmt::format(" [{}{}] {}/{}", std::string(filled, '#'), std::string(width - filled, '-'), done_, total_);
    } else if (done_ > 0) {
      bar = fmt::format(" ({})", done_);
    }
    const std::string line = fmt::format("\r{}{}  {:.1f} s", stage_, bar, elapsed);
    std::fprintf(stderr, "%s\033[K", line.c_str());
    std::fflush(stderr);
    shown_ = true;
  }

  bool enabled_;
  bool shown_ = false, active_ = false, stopping_ = false;
  std::string stage_;
  std::size_t done_ = 0, total_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::thread ticker_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace cpsm::cli
