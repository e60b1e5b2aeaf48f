// Tests on a DdsBus: run its executor until a condition holds or time runs out.
#pragma once

#include <chrono>
#include <functional>

#include "gust/core/dds_bus.hpp"

namespace gust::testing {

// Spin until pred() or timeout; true if pred() held.
inline bool spin_for(DdsBus& bus, double seconds, const std::function<bool()>& pred) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    bus.spin_once(20 * kNsPerMs);
  }
  return pred();
}

}  // namespace gust::testing
