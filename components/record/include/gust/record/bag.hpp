// Gust recordings ("bags"): SQLite files holding each sample's CDR bytes with its
// receive and source stamps. Plain storage, no DDS: BagWriter is fed bytes by the
// recorder component, BagReader hands them to the replayer and gust_bag.
//
// Schema (format_version 1):
//   metadata(key TEXT PRIMARY KEY, value TEXT)   format_version, software_version, vehicle,
//                                                start_ns, end_ns, message_count, gap_count,
//                                                complete ("1" once closed cleanly)
//   topics(id INTEGER PRIMARY KEY, name TEXT UNIQUE, type_name TEXT, qos TEXT,
//          message_count INTEGER, gap_count INTEGER)
//      name is relative to the recorded vehicle namespace ("imu"), or absolute with a
//      leading '/' when the topic was outside it.
//   messages(id INTEGER PRIMARY KEY, topic_id INTEGER, receive_ns INTEGER, source_ns INTEGER,
//            seq INTEGER, data BLOB)   receive_ns: bus time at the recorder; source_ns:
//            the sample's header stamp; seq: its header seq; data: CDR with encapsulation.
// The writer uses WAL mode and batched transactions: a killed recorder leaves a file
// readable up to its last committed batch (metadata included, committed with it).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "gust/core/time.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace gust::record {

// Any failure to open, read or write a bag; the message names the file and the cause.
class BagError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr int kBagFormatVersion = 1;

struct BagTopic {
  int64_t id = 0;
  std::string name;       // relative ("imu") or absolute ("/clock")
  std::string type_name;  // DDS type name, e.g. "gust::msg::Imu"
  std::string qos;        // "sensor" | "latched" | "command"
  uint64_t message_count = 0;
  uint64_t gap_count = 0;  // samples missing by header seq (drops upstream of the file)
};

struct BagMessage {
  int64_t row_id = 0;  // messages.id: names the row in error reports
  int64_t topic_id = 0;
  TimeNs receive_ns = 0;
  TimeNs source_ns = 0;
  uint32_t seq = 0;
  std::vector<uint8_t> data;
};

struct BagWriterOptions {
  // Commit when this many samples are pending (or on flush(), which the recorder calls
  // every batch period). Bounds what a crash can lose.
  size_t batch_messages = 4000;  // > 0
  std::string software_version = "unknown";
  std::string vehicle = "uav1";
  // Recording start on the bus clock (the recorder passes its start time, so a replay
  // keeps the offset of the first sample); the first sample's receive time if unset.
  std::optional<TimeNs> start_ns;
};

class BagWriter {
 public:
  // Creates `path` (refuses to overwrite an existing file unless `overwrite`).
  // Throws BagError.
  BagWriter(const std::string& path, const BagWriterOptions& options, bool overwrite = false);
  ~BagWriter();  // close()s
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // Registers a topic; returns its id. Throws BagError on a duplicate name.
  int64_t add_topic(const std::string& name, const std::string& type_name, const std::string& qos);
  // Buffers one sample in the open transaction. seq gaps per topic are counted.
  // Throws BagError on a storage failure (disk full...): the caller reports and stops.
  void write(int64_t topic_id, TimeNs receive_ns, TimeNs source_ns, uint32_t seq, std::span<const uint8_t> data,
             bool has_seq = true);
  // Commits what is pending, with the metadata (start, end, counts).
  void flush();
  // flush() + complete = 1; the file is final. Idempotent.
  void close();

  uint64_t message_count() const { return message_count_; }
  uint64_t gap_count() const { return gap_count_; }
  uint64_t committed_count() const { return committed_count_; }
  const std::string& path() const { return path_; }

 private:
  struct TopicState {
    uint64_t count = 0;
    uint64_t gaps = 0;
    bool seen = false;
    uint32_t last_seq = 0;
  };
  void exec(const char* sql);
  void begin_if_needed();
  void write_metadata(bool complete);

  std::string path_;
  BagWriterOptions options_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_msg_ = nullptr;
  sqlite3_stmt* set_meta_ = nullptr;
  sqlite3_stmt* set_topic_counts_ = nullptr;
  bool in_transaction_ = false;
  bool closed_ = false;
  size_t pending_ = 0;
  uint64_t message_count_ = 0;
  uint64_t committed_count_ = 0;
  uint64_t gap_count_ = 0;
  std::optional<TimeNs> start_ns_;
  std::optional<TimeNs> end_ns_;
  std::map<int64_t, TopicState> topics_;
};

struct BagInfo {
  std::map<std::string, std::string> metadata;
  std::vector<BagTopic> topics;
  uint64_t message_count = 0;
  TimeNs first_receive_ns = 0;  // of the messages (0 when empty)
  TimeNs last_receive_ns = 0;
  bool complete = false;        // closed cleanly
  double duration_s() const { return to_sec(last_receive_ns - first_receive_ns); }
};

// Which messages to read.
struct BagQuery {
  std::vector<int64_t> topic_ids;  // empty = all
  TimeNs from_receive_ns = INT64_MIN;
  TimeNs to_receive_ns = INT64_MAX;
};

class BagReader {
 public:
  // Opens read-only and checks it is a Gust bag of a known format. Throws BagError
  // naming the file and what is wrong (not SQLite, missing table/column, newer format).
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const std::string& path() const { return path_; }
  const std::vector<BagTopic>& topics() const { return topics_; }
  const BagTopic* find_topic(const std::string& name) const;
  const BagTopic* topic_by_id(int64_t id) const;
  std::string metadata(const std::string& key, const std::string& fallback = "") const;
  // Recording start on the recorder's bus clock (metadata start_ns; the first message if absent).
  TimeNs start_ns() const { return start_ns_; }
  // Counts and time span (one pass over the index). Throws BagError on a corrupt file.
  BagInfo info() const;

  // Streams messages in receive order (ties by insertion). Throws BagError on corrupt
  // data met on the way, naming the file, the last row read and SQLite's reason ("...:
  // corrupt data after row 1234 (receive_ns ..., 10.2 s into the recording): database
  // disk image is malformed"); what was handed out before stays valid.
  class Cursor {
   public:
    ~Cursor();
    Cursor(Cursor&& o) noexcept;
    Cursor& operator=(Cursor&&) = delete;
    Cursor(const Cursor&) = delete;
    // False at the end.
    bool next(BagMessage* out);

   private:
    friend class BagReader;
    Cursor(const BagReader* reader, sqlite3_stmt* stmt) : reader_(reader), stmt_(stmt) {}
    const BagReader* reader_;
    sqlite3_stmt* stmt_;
    uint64_t rows_ = 0;  // handed out so far
    int64_t last_row_id_ = 0;
    TimeNs last_receive_ns_ = 0;
  };
  Cursor read(const BagQuery& query = {}) const;

  // Runs SQLite's integrity check; empty when fine, else the first problem.
  std::string check_integrity() const;

 private:
  [[noreturn]] void fail(const std::string& what) const;
  std::string path_;
  sqlite3* db_ = nullptr;
  std::vector<BagTopic> topics_;
  std::map<std::string, std::string> metadata_;
  TimeNs start_ns_ = 0;
};

}  // namespace gust::record
