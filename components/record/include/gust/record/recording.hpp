// Recordings in either storage format behind one interface. Plain storage, no DDS.
//
//   RecordingWriter  fed by the recorder (and gust_bag convert): topics, then samples
//                    (CDR bytes with receive stamp, source stamp and seq); counts seq gaps.
//   RecordingReader  read by the replayer and gust_bag: topics, metadata, counts, and the
//                    samples in receive order.
// Two formats implement both:
//   "gustbag"  SQLite bag (gust/record/bag.hpp), the default.
//   "mcap"     MCAP (gust/record/mcap.hpp): opens in Foxglove and other MCAP tools.
// open_recording() picks the reader by the file's content (magic bytes), not its name;
// create_recording() picks the writer by the format asked for (format_for_path: by extension).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "gust/core/time.hpp"

namespace gust::record {

// Any failure to open, read or write a recording; the message names the file and the cause
// (for MCAP also the byte offset and the record).
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct BagTopic {
  int64_t id = 0;         // bag: topics.id; MCAP: the channel id
  std::string name;       // relative ("imu") or absolute ("/clock")
  std::string type_name;  // DDS type name, e.g. "gust::msg::Imu"
  std::string qos;        // "sensor" | "latched" | "command"
  uint64_t message_count = 0;
  uint64_t gap_count = 0;  // samples missing by header seq (drops upstream of the file)
};

struct BagMessage {
  // Names the message in error reports: bag: messages.id; MCAP: 1-based position of the
  // message in the file (data section order).
  int64_t row_id = 0;
  int64_t topic_id = 0;
  TimeNs receive_ns = 0;
  TimeNs source_ns = 0;
  uint32_t seq = 0;
  std::vector<uint8_t> data;
};

struct BagInfo {
  std::map<std::string, std::string> metadata;
  std::vector<BagTopic> topics;
  uint64_t message_count = 0;
  TimeNs first_receive_ns = 0;  // of the messages (0 when empty)
  TimeNs last_receive_ns = 0;
  bool complete = false;        // closed cleanly
  // Why the file is incomplete, when the format can tell (MCAP: where the data ends).
  std::string incomplete_reason;
  double duration_s() const { return to_sec(last_receive_ns - first_receive_ns); }
};

// Which messages to read.
struct BagQuery {
  std::vector<int64_t> topic_ids;  // empty = all
  TimeNs from_receive_ns = INT64_MIN;
  TimeNs to_receive_ns = INT64_MAX;
};

// One format's message stream.
class MessageSource {
 public:
  virtual ~MessageSource() = default;
  // False at the end. Throws BagError on corrupt data met on the way (naming the file and
  // the last message read); what was handed out before stays valid.
  virtual bool next(BagMessage* out) = 0;
};

// Streams messages in receive order (ties in file order). Movable.
class RecordingCursor {
 public:
  explicit RecordingCursor(std::unique_ptr<MessageSource> source) : source_(std::move(source)) {}
  bool next(BagMessage* out) { return source_ && source_->next(out); }

 private:
  std::unique_ptr<MessageSource> source_;
};

enum class RecordingFormat { kGustBag, kMcap };
const char* format_name(RecordingFormat f);  // "gustbag" | "mcap"
// "mcap" for a name ending in ".mcap", else the SQLite bag.
RecordingFormat format_for_path(const std::string& path);

class RecordingReader {
 public:
  using Cursor = RecordingCursor;
  virtual ~RecordingReader() = default;
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  virtual RecordingFormat format() const = 0;
  const std::string& path() const { return path_; }
  const std::vector<BagTopic>& topics() const { return topics_; }
  const BagTopic* find_topic(const std::string& name) const;
  const BagTopic* topic_by_id(int64_t id) const;
  // format_version, software_version, vehicle, start_ns, end_ns, message_count, gap_count,
  // complete (the bag's metadata table; MCAP: the last "gust" Metadata record).
  std::string metadata(const std::string& key, const std::string& fallback = "") const;
  // Recording start on the recorder's bus clock (metadata start_ns; the first message if absent).
  TimeNs start_ns() const { return start_ns_; }
  // Counts and time span. Throws BagError on a corrupt file.
  virtual BagInfo info() const = 0;
  virtual Cursor read(const BagQuery& query = {}) const = 0;
  // The format's own integrity check (SQLite quick_check; MCAP: every CRC, the indexes and
  // the statistics). Empty when fine, else the first problem.
  virtual std::string check_integrity() const = 0;

 protected:
  explicit RecordingReader(std::string path) : path_(std::move(path)) {}
  [[noreturn]] void fail(const std::string& what) const { throw BagError(path_ + ": " + what); }

  std::string path_;
  std::vector<BagTopic> topics_;
  std::map<std::string, std::string> metadata_;
  TimeNs start_ns_ = 0;
};

// Opens either format, by content: MCAP magic -> MCAP reader, else the SQLite bag reader
// (which names what is wrong with a file that is neither). Throws BagError.
std::unique_ptr<RecordingReader> open_recording(const std::string& path);

struct BagWriterOptions {
  // Bag: commit when this many samples are pending (or on flush(), which the recorder
  // calls every batch period). Bounds what a crash can lose.
  size_t batch_messages = 4000;  // > 0
  std::string software_version = "unknown";
  std::string vehicle = "uav1";
  // Recording start on the bus clock (the recorder passes its start time, so a replay
  // keeps the offset of the first sample); the first sample's receive time if unset.
  std::optional<TimeNs> start_ns;
};

class RecordingWriter {
 public:
  virtual ~RecordingWriter() = default;
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Registers a topic; returns its id. Throws BagError on a duplicate name.
  virtual int64_t add_topic(const std::string& name, const std::string& type_name, const std::string& qos) = 0;
  // Buffers one sample. seq gaps per topic are counted when has_seq.
  // Throws BagError on a storage failure (disk full...): the caller reports and stops.
  virtual void write(int64_t topic_id, TimeNs receive_ns, TimeNs source_ns, uint32_t seq,
                     std::span<const uint8_t> data, bool has_seq = true) = 0;
  // Makes what is buffered durable against a killed process (bag: commit; MCAP: the open
  // chunk is written).
  virtual void flush() = 0;
  // flush() + the file is marked complete and final. Idempotent.
  virtual void close() = 0;

  // Conversions: the source's gap count of a topic replaces the counted one.
  void set_gap_count(int64_t topic_id, uint64_t gaps);

  uint64_t message_count() const { return message_count_; }
  uint64_t gap_count() const { return gap_count_; }
  uint64_t committed_count() const { return committed_count_; }
  const std::string& path() const { return path_; }

 protected:
  struct TopicState {
    std::string name;
    uint64_t count = 0;
    uint64_t gaps = 0;
    bool seen = false;
    uint32_t last_seq = 0;
  };
  RecordingWriter(std::string path, BagWriterOptions options)
      : path_(std::move(path)), options_(std::move(options)), start_ns_(options_.start_ns) {}
  // Throws BagError when the path exists and !overwrite (removing it and `suffixes` else).
  void prepare_path(bool overwrite, const std::vector<std::string>& suffixes);
  // Checks a write and counts it: the topic exists, seq gaps, counts, time span.
  TopicState& count_sample(int64_t topic_id, TimeNs receive_ns, uint32_t seq, bool has_seq);

  std::string path_;
  BagWriterOptions options_;
  bool closed_ = false;
  uint64_t message_count_ = 0;
  uint64_t committed_count_ = 0;
  uint64_t gap_count_ = 0;
  std::optional<TimeNs> start_ns_;
  std::optional<TimeNs> end_ns_;
  std::map<int64_t, TopicState> topics_;
};

struct McapWriterOptions;
// Creates a writer of `format` at `path` (MCAP options: see mcap.hpp). Throws BagError.
std::unique_ptr<RecordingWriter> create_recording(const std::string& path, RecordingFormat format,
                                                  const BagWriterOptions& options, bool overwrite = false,
                                                  const McapWriterOptions* mcap = nullptr);

struct ConvertResult {
  uint64_t messages = 0;
  size_t topics = 0;
  bool input_complete = true;  // false: the input was a killed recorder's file
};
// Copies a recording into a new file of `format` at out_path: every topic (name, type,
// qos, gap count), every message (receive and source stamps, seq, payload bytes, in
// receive order) and the metadata (software_version, vehicle, start_ns). Nothing is lost
// on a round trip bag -> MCAP -> bag. Throws BagError.
ConvertResult convert_recording(const RecordingReader& in, const std::string& out_path, RecordingFormat format,
                                bool overwrite = false, const McapWriterOptions* mcap = nullptr);

}  // namespace gust::record
