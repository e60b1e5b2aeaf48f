// PX4 time -> Gust time. PX4 stamps are microseconds since PX4 booted; Gust stamps are
// bus time (ns). The offset between them is learned from the data, never read from a
// clock: every PX4 sample received at Gust time r with PX4 stamp s gives r - s, which is
// the offset plus the transport delay (>= 0). The clock keeps the smallest such value
// (the least-delayed sample), letting it rise by at most `drift_ppm` of the elapsed time
// so clock drift is followed. A sample whose r - s is more than `max_jump_s` above or
// below the learned offset is refused (a stale or future stamp, a corrupt field); after
// `relearn_after` such refusals in a row that agree with each other within max_jump_s
// the clock starts afresh from them (PX4 rebooted, its boot time changed).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "gust/core/time.hpp"

namespace gust::px4 {

struct Px4ClockOptions {
  double max_jump_s = 0.5;    // s, a sample further off the learned offset is refused
  int relearn_after = 10;     // consecutive consistent refusals that restart the clock
  double drift_ppm = 200.0;   // allowed rise of the offset per elapsed time
  std::string validate() const;  // "" or "field = value: must be rule"
};

class Px4Clock {
 public:
  explicit Px4Clock(const Px4ClockOptions& options = {});

  // Learns from one PX4 sample (stamp in us since PX4 boot, received at Gust time
  // `receive`). Returns the sample's Gust time, or nullopt (with *why set) when the
  // stamp is refused: 0 (PX4's "unset"), or off the learned offset by > max_jump_s.
  std::optional<TimeNs> observe(uint64_t px4_us, TimeNs receive, std::string* why = nullptr);
  // Converts without learning (a stamp PX4 gave on another field, e.g. timestamp_sample).
  std::optional<TimeNs> to_gust(uint64_t px4_us) const;
  // Gust time -> PX4 us, for stamps Gust sends to PX4; 0 before the offset is known
  // (PX4 then stamps on receipt).
  uint64_t to_px4_us(TimeNs gust) const;

  bool synced() const { return synced_; }
  TimeNs offset() const { return offset_; }  // Gust time = PX4 time (ns) + offset
  uint64_t relearned() const { return relearned_; }

 private:
  Px4ClockOptions options_;
  bool synced_ = false;
  TimeNs offset_ = 0;
  TimeNs last_receive_ = 0;
  int refused_in_row_ = 0;
  TimeNs refused_offset_ = 0;  // the first refused sample's offset of the current run
  uint64_t relearned_ = 0;
};

}  // namespace gust::px4
