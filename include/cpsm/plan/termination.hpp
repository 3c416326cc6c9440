#pragma once
// When an iterative planner must stop (OMPL's PlannerTerminationCondition in spirit): a wall-clock
// budget and/or an external cancel flag. Iteration counts and target costs are each algorithm's
// own parameters. A default-constructed condition never fires, which keeps results deterministic.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>

namespace cpsm {

class Termination {
 public:
  Termination() = default;
  static Termination after_seconds(double seconds) { return Termination{}.within(seconds); }
  Termination& with_cancel(const std::atomic<bool>* flag) {
    cancel_ = flag;
    return *this;
  }
  /// The same condition (cancel flag included), also firing `seconds` from now if that is
  /// sooner: a phase's share of a larger budget. Infinite or NaN seconds add no deadline.
  Termination within(double seconds) const {
    Termination t = *this;
    if (!(seconds < kForever)) return t;
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(std::max(seconds, 0.0)));
    if (!t.timed_ || deadline < t.deadline_) t.deadline_ = deadline;
    t.timed_ = true;
    return t;
  }
  /// Seconds until the deadline (0 when passed; infinity when there is none).
  double remaining_seconds() const {
    if (!timed_) return std::numeric_limits<double>::infinity();
    return std::max(0.0, std::chrono::duration<double>(deadline_ - Clock::now()).count());
  }
  bool should_stop() const {
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) return true;
    return timed_ && Clock::now() >= deadline_;
  }
  bool is_timed() const { return timed_; }

 private:
  using Clock = std::chrono::steady_clock;
  /// Longer than any budget worth a deadline (and short enough not to overflow the clock).
  static constexpr double kForever = 1e9;
  Clock::time_point deadline_{};
  bool timed_ = false;
  const std::atomic<bool>* cancel_ = nullptr;
};

}  // namespace cpsm
