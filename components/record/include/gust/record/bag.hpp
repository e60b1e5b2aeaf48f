// Gust recordings ("bags"): SQLite files holding each sample's CDR bytes with its
// receive and source stamps. Plain storage, no DDS: BagWriter is fed bytes by the
// recorder component, BagReader hands them to the replayer and gust_bag (both through
// the format-neutral interfaces of gust/record/recording.hpp; MCAP is the other format).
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
#include <map>
#include <span>
#include <string>
#include <vector>

#include "gust/core/time.hpp"
#include "gust/record/recording.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace gust::record {

inline constexpr int kBagFormatVersion = 1;

class BagWriter : public RecordingWriter {
 public:
  // Creates `path` (refuses to overwrite an existing file unless `overwrite`).
  // Throws BagError.
  BagWriter(const std::string& path, const BagWriterOptions& options, bool overwrite = false);
  ~BagWriter() override;  // close()s

  int64_t add_topic(const std::string& name, const std::string& type_name, const std::string& qos) override;
  // Buffers one sample in the open transaction.
  void write(int64_t topic_id, TimeNs receive_ns, TimeNs source_ns, uint32_t seq, std::span<const uint8_t> data,
             bool has_seq = true) override;
  // Commits what is pending, with the metadata (start, end, counts).
  void flush() override;
  // flush() + complete = 1; the file is final. Idempotent.
  void close() override;

 private:
  void exec(const char* sql);
  void begin_if_needed();
  void write_metadata(bool complete);

  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_msg_ = nullptr;
  sqlite3_stmt* set_meta_ = nullptr;
  sqlite3_stmt* set_topic_counts_ = nullptr;
  bool in_transaction_ = false;
  size_t pending_ = 0;
};

class BagReader : public RecordingReader {
 public:
  // Opens read-only and checks it is a Gust bag of a known format. Throws BagError
  // naming the file and what is wrong (not SQLite, missing table/column, newer format).
  explicit BagReader(const std::string& path);
  ~BagReader() override;

  RecordingFormat format() const override { return RecordingFormat::kGustBag; }
  // Counts and time span (one pass over the index). Throws BagError on a corrupt file.
  BagInfo info() const override;

  // Streams messages in receive order (ties by insertion). Throws BagError on corrupt
  // data met on the way, naming the file, the last row read and SQLite's reason ("...:
  // corrupt data after row 1234 (receive_ns ..., 10.2 s into the recording): database
  // disk image is malformed"); what was handed out before stays valid.
  Cursor read(const BagQuery& query = {}) const override;

  // Runs SQLite's integrity check; empty when fine, else the first problem.
  std::string check_integrity() const override;

 private:
  class SqliteSource;
  sqlite3* db_ = nullptr;
};

}  // namespace gust::record
