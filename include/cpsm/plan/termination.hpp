#pragma once
// When an iterative planner must stop (OMPL's PlannerTerminationCondition in spirit): a wall-clock
// budget and/or an external cancel flag. Iteration counts and target costs are each algorithm's
// own parameters. A default-constructed condition never fires, which keeps results deterministic.
#include <atomic>
#include <chrono>
#include <limits>

namespace cpsm {

class Termination {
 public:
  Termination() = default;
  static Termination after_seconds(double seconds) {
    Termination t;
    t.deadline_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                     std::chrono::duration<double>(seconds));
    t.timed_ = true;
    return t;
  }
  Termination& with_cancel(const std::atomic<bool>* flag) {
    cancel_ = flag;
    return *this;
  }
  bool should_stop() const {
    if (cancel_ && cancel_->load(std::memory_order_relaxed)) return true;
    return timed_ && Clock::now() >= deadline_;
  }
  bool is_timed() const { return timed_; }

 private:
  using Clock = std::chrono::steady_clock;
  Clock::time_point deadline_{};
  bool timed_ = false;
  const std::atomic<bool>* cancel_ = nullptr;
};

}  // namespace cpsm
