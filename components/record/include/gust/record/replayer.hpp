// Replayer: the gust_replay process around a RecordingReader (SQLite bag or MCAP).
//
// Publishes the recorded samples of the selected topics (globs on the recorded names,
// then `remap` from -> to) at their original timing: the sample received at r is
// published at bus time  t0 + (r - (bag start + offset)) / rate,  t0 = bus.now() at
// construction. Header stamps are kept as recorded (components take time from the data).
// Driving:
//   over DDS (or any Bus)  run_on_timer(period): a timer publishes what is due;
//   in lockstep            schedule_exact(bus): each sample is a one-shot event at its exact
//                          time, so replayed inputs reach in-process components at the same
//                          bus times and in the same order as in the recorded run, and the
//                          outputs are identical on every run.
// A sample that does not decode is skipped and counted (the first one is kept in
// failure(): bag, row, topic, receive time and why); a read error (a corrupt page) ends
// the replay after everything before it was published (error() names the bag, the last
// row read and what failed: SQLite's reason, or the MCAP chunk's offset and CRC /
// decompression error). Either makes failed() true: gust_replay exits 1. A type
// unknown to this build fails at construction (BagError naming topic and type).
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/core/log.hpp"
#include "gust/record/recording.hpp"

namespace gust::record {

struct ReplayOptions {
  double rate = 1.0;       // > 0: 2 = twice as fast
  double offset_s = 0.0;   // >= 0: skip this much of the recording
  bool loop = false;       // start over at the end (the time base keeps running)
  std::vector<std::string> include{"*"};
  std::vector<std::string> exclude;
  std::map<std::string, std::string> remap;  // recorded name -> published name

  // Empty when valid, else the first problem naming the field.
  std::string validate() const;
};

class Replayer {
 public:
  // Throws BagError (unknown type, nothing selected) or std::invalid_argument (options).
  Replayer(Bus& bus, const RecordingReader& reader, const ReplayOptions& options);

  // Bus time the next sample is due; nullopt when the recording is exhausted.
  std::optional<TimeNs> next_due() const;
  // Publishes every sample due at or before now. Never throws: a read error ends the
  // replay (error() says why).
  size_t publish_due(TimeNs now);
  bool finished() const { return !pending_; }

  void run_on_timer(TimeNs period);
  void schedule_exact(LockstepBus& bus);

  // Published topic names (after remapping), relative: the selected topics that have samples.
  std::vector<std::string> topics() const;
  uint64_t published() const { return published_; }
  uint64_t decode_errors() const { return decode_errors_; }
  uint64_t loops() const { return loops_; }
  // The read error that ended the replay early, "" if none.
  const std::string& error() const { return error_; }
  // A read error or any sample that did not decode.
  bool failed() const { return !error_.empty() || decode_errors_ > 0; }
  // What failed, for the one final message: the read error and / or the count of
  // undecodable samples with the first one named. "" when !failed().
  std::string failure() const;

 private:
  struct Stream {
    std::string name;  // as published
    const MessageType* type;
    std::unique_ptr<ErasedPublisher> pub;
    ErasedMessage sample;
  };
  void open_cursor();
  void advance();
  TimeNs due(TimeNs receive_ns) const;

  Bus& bus_;
  const RecordingReader& reader_;
  ReplayOptions options_;
  std::map<int64_t, Stream> streams_;
  std::optional<RecordingCursor> cursor_;
  BagMessage next_;
  bool pending_ = false;
  TimeNs bag_origin_ = 0;
  TimeNs bus_origin_ = 0;
  TimeNs loop_shift_ = 0;   // bag time added per completed loop
  TimeNs last_receive_ = 0;
  uint64_t published_ = 0;
  uint64_t decode_errors_ = 0;
  uint64_t loops_ = 0;
  std::string error_;
  std::string first_decode_error_;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::record
