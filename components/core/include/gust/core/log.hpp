// Logging: spdlog, one logger per process, plus a rate limiter that takes time as data
// (so lockstep runs log identically and a bad stream cannot flood the console).
#pragma once

#include <spdlog/spdlog.h>

#include <cstdint>
#include <string>

#include "gust/core/time.hpp"

namespace gust {

// Sets the default logger's name and level. Throws std::invalid_argument naming the
// allowed levels for an unknown one.
void setup_logging(const std::string& process_name, const std::string& level);

// allow() is true at most once per interval; suppressed() counts the calls it refused
// since the last allowed one (report it in the next message).
class RateLimiter {
 public:
  explicit RateLimiter(TimeNs interval = kNsPerSec) : interval_(interval) {}
  bool allow(TimeNs now) {
    if (has_last_ && now - last_ < interval_) {
      ++suppressed_;
      return false;
    }
    has_last_ = true;
    last_ = now;
    last_suppressed_ = suppressed_;
    suppressed_ = 0;
    return true;
  }
  // Calls refused before the last allowed one.
  uint64_t suppressed() const { return last_suppressed_; }

 private:
  TimeNs interval_;
  TimeNs last_ = 0;
  bool has_last_ = false;
  uint64_t suppressed_ = 0;
  uint64_t last_suppressed_ = 0;
};

}  // namespace gust
