// Time is data: integer nanoseconds everywhere, from the bus (simulated in lockstep,
// wall clock over DDS). Algorithms take time as an argument and never read a clock.
#pragma once

#include <cstdint>

namespace gust {

using TimeNs = int64_t;  // ns since the epoch of the bus' clock

constexpr TimeNs kNsPerSec = 1'000'000'000;
constexpr TimeNs kNsPerMs = 1'000'000;

constexpr double to_sec(TimeNs t) { return static_cast<double>(t) * 1e-9; }
constexpr TimeNs from_sec(double s) {
  return static_cast<TimeNs>(s * 1e9 + (s >= 0 ? 0.5 : -0.5));
}
constexpr TimeNs from_hz(double hz) { return from_sec(1.0 / hz); }

}  // namespace gust
