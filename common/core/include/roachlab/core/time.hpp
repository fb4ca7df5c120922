// Time conventions of roachlab (docs/topics.md): timestamps on the wire are int64 nanoseconds
// since the Unix epoch on CLOCK_REALTIME (kept in step across hosts by chrony). Durations and
// deadlines inside a process use the monotonic clock.
#pragma once

#include <chrono>
#include <cstdint>

namespace roachlab {

using MonoClock = std::chrono::steady_clock;
using WallClock = std::chrono::system_clock;

// Host wall-clock time in nanoseconds since the Unix epoch (the wire convention).
inline std::int64_t wall_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(WallClock::now().time_since_epoch())
      .count();
}

// Monotonic time in nanoseconds since an unspecified origin (for intervals only).
inline std::int64_t mono_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(MonoClock::now().time_since_epoch())
      .count();
}

constexpr std::int64_t kNsPerSecond = 1'000'000'000;
constexpr std::int64_t kNsPerMs = 1'000'000;

constexpr double ns_to_s(std::int64_t ns) {
  return static_cast<double>(ns) * 1e-9;
}
constexpr std::int64_t s_to_ns(double s) {
  return static_cast<std::int64_t>(s * 1e9);
}

}  // namespace roachlab
