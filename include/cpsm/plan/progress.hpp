#pragma once
// Progress of a long computation, reported to a caller's callback (the library never prints).
// The callback may be called from worker threads, concurrently: it must be thread-safe.
#include <cstddef>
#include <functional>
#include <string_view>

namespace cpsm {

struct Progress {
  std::string_view stage;  ///< "planning", "scheduling", "repairing", "improving"
  std::size_t done = 0;    ///< units of the stage finished (robots, repairs)
  std::size_t total = 0;   ///< units expected (0: unknown)
};

using ProgressFn = std::function<void(const Progress&)>;

}  // namespace cpsm
