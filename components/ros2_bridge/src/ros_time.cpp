#include "gust/ros2_bridge/ros_time.hpp"

#include <limits>

namespace gust::ros2_bridge {

std::optional<RosTime> to_ros_time(TimeNs ns) {
  TimeNs sec = ns / kNsPerSec;
  TimeNs rest = ns % kNsPerSec;
  if (rest < 0) {
    rest += kNsPerSec;
    sec -= 1;
  }
  if (sec < std::numeric_limits<int32_t>::min() || sec > std::numeric_limits<int32_t>::max()) return std::nullopt;
  return RosTime{static_cast<int32_t>(sec), static_cast<uint32_t>(rest)};
}

std::optional<TimeNs> from_ros_time(RosTime t) {
  if (t.nanosec >= static_cast<uint32_t>(kNsPerSec)) return std::nullopt;
  return static_cast<TimeNs>(t.sec) * kNsPerSec + static_cast<TimeNs>(t.nanosec);
}

}  // namespace gust::ros2_bridge
