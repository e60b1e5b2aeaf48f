// Recorder: the gust_record process around a RecordingWriter (SQLite bag or MCAP).
//
// Inputs: every system topic of the catalog (gust/msgs/messages.hpp) whose relative name
//   matches `include` and no `exclude` pattern (shell globs, e.g. "nmpc_*"), each with its
//   type's default QoS (latched topics: transient local, so the latest map, path and
//   corridor are in the file even when they were published before the recorder started).
// Output: the recording file. Each sample is stored as CDR with its receive time (bus.now()),
//   its header stamp and seq; seq gaps are counted as drops per topic.
// Timer: `flush_period_s` flushes the writer (bag: commits the open batch; MCAP: writes
//   the open chunk), which bounds what a crash can lose.
// A storage failure (disk full...) is logged, counted and stops recording; failed()
// tells the app to exit non-zero. Nothing throws from the handlers.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/record/recording.hpp"

namespace gust::record {

struct RecorderConfig {
  std::vector<std::string> include{"*"};  // `include`: globs on relative topic names
  std::vector<std::string> exclude;       // `exclude`
  double flush_period_s = 0.5;            // `flush_period_s`, in [0.01, 60]
  size_t batch_messages = 4000;           // `batch_messages`, in [1, 1e6]

  static RecorderConfig load(const ConfigNode& root);
};

// Short QoS names stored in a bag's topics table: "sensor", "latched", "command".
const char* qos_name(QosClass q);
std::optional<QosClass> qos_from_name(const std::string& name);

// True when `topic` matches an include pattern and no exclude pattern.
bool topic_selected(const std::string& topic, const std::vector<std::string>& include,
                    const std::vector<std::string>& exclude);

class Recorder {
 public:
  // Subscribes and registers the topics in `writer`. Throws BagError if that fails.
  Recorder(Bus& bus, RecordingWriter& writer, const RecorderConfig& config);

  const std::vector<std::string>& topics() const { return topics_; }
  uint64_t recorded() const { return recorded_; }
  uint64_t errors() const { return errors_; }
  bool failed() const { return failed_; }

 private:
  struct Stream {
    std::string name;
    const MessageType* type;
    int64_t id;
  };
  void on_sample(const Stream& s, const void* msg);
  void flush();

  Bus& bus_;
  RecordingWriter& writer_;
  std::vector<std::unique_ptr<Stream>> streams_;
  std::vector<std::string> topics_;
  std::vector<uint8_t> buffer_;
  uint64_t recorded_ = 0;
  uint64_t errors_ = 0;
  bool failed_ = false;
  RateLimiter warn_limiter_{kNsPerSec};
};

}  // namespace gust::record
