#include "gust/px4/px4_clock.hpp"

#include <cmath>
#include <cstdlib>

#include "gust/core/validate.hpp"

namespace gust::px4 {

std::string Px4ClockOptions::validate() const {
  using namespace gust::validate;
  if (!in_open_lo(max_jump_s, 0.0, 60.0)) return "max_jump_s = " + num(max_jump_s) + ": must be in (0, 60]";
  if (relearn_after < 1 || relearn_after > 1000)
    return "relearn_after = " + std::to_string(relearn_after) + ": must be in [1, 1000]";
  if (!in(drift_ppm, 0.0, 1e4)) return "drift_ppm = " + num(drift_ppm) + ": must be in [0, 10000]";
  return "";
}

Px4Clock::Px4Clock(const Px4ClockOptions& options) : options_(options) {}

std::optional<TimeNs> Px4Clock::observe(uint64_t px4_us, TimeNs receive, std::string* why) {
  if (px4_us == 0 || px4_us > static_cast<uint64_t>(INT64_MAX / 1000)) {
    if (why) *why = "timestamp " + std::to_string(px4_us) + " us is not a PX4 time";
    return std::nullopt;
  }
  const TimeNs px4_ns = static_cast<TimeNs>(px4_us) * 1000;
  const TimeNs sample_offset = receive - px4_ns;
  const TimeNs max_jump = from_sec(options_.max_jump_s);
  if (!synced_) {
    synced_ = true;
    offset_ = sample_offset;
    last_receive_ = receive;
    return px4_ns + offset_;
  }
  // The learned offset may rise with drift since the last sample.
  const TimeNs elapsed = receive > last_receive_ ? receive - last_receive_ : 0;
  const TimeNs allowed = offset_ + static_cast<TimeNs>(static_cast<double>(elapsed) * options_.drift_ppm * 1e-6);
  if (std::llabs(sample_offset - offset_) > max_jump) {
    if (refused_in_row_ > 0 && std::llabs(sample_offset - refused_offset_) <= max_jump) {
      ++refused_in_row_;
    } else {
      refused_in_row_ = 1;
      refused_offset_ = sample_offset;
    }
    if (refused_in_row_ >= options_.relearn_after) {
      // PX4 restarted (or Gust's clock stepped): start afresh from this sample.
      offset_ = sample_offset;
      last_receive_ = receive;
      refused_in_row_ = 0;
      ++relearned_;
      return px4_ns + offset_;
    }
    if (why)
      *why = "timestamp " + std::to_string(px4_us) + " us is " +
             std::to_string(to_sec(sample_offset - offset_)) + " s off PX4's clock (limit " +
             std::to_string(options_.max_jump_s) + " s)";
    return std::nullopt;
  }
  refused_in_row_ = 0;
  offset_ = std::min(sample_offset, allowed);
  last_receive_ = receive;
  return px4_ns + offset_;
}

std::optional<TimeNs> Px4Clock::to_gust(uint64_t px4_us) const {
  if (!synced_ || px4_us == 0 || px4_us > static_cast<uint64_t>(INT64_MAX / 1000)) return std::nullopt;
  return static_cast<TimeNs>(px4_us) * 1000 + offset_;
}

uint64_t Px4Clock::to_px4_us(TimeNs gust) const {
  if (!synced_ || gust <= offset_) return 0;
  return static_cast<uint64_t>((gust - offset_) / 1000);
}

}  // namespace gust::px4
