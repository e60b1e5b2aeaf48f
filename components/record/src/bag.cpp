#include "gust/record/bag.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>

namespace gust::record {

namespace {

constexpr const char* kSchema = R"sql(
CREATE TABLE metadata(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT UNIQUE NOT NULL, type_name TEXT NOT NULL,
                    qos TEXT NOT NULL, message_count INTEGER NOT NULL DEFAULT 0,
                    gap_count INTEGER NOT NULL DEFAULT 0);
CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL REFERENCES topics(id),
                      receive_ns INTEGER NOT NULL, source_ns INTEGER NOT NULL, seq INTEGER NOT NULL,
                      data BLOB NOT NULL);
CREATE INDEX messages_by_time ON messages(receive_ns, id);
)sql";

std::string sqlite_error(sqlite3* db) { return db ? sqlite3_errmsg(db) : "out of memory"; }

// A text column; "" for NULL (std::string from a null pointer would throw logic_error).
std::string column_text(sqlite3_stmt* s, int column) {
  const auto* p = reinterpret_cast<const char*>(sqlite3_column_text(s, column));
  return p ? std::string(p) : std::string();
}

void finalize(sqlite3_stmt*& s) {
  if (s) sqlite3_finalize(s);
  s = nullptr;
}

}  // namespace

// ---------------------------------------------------------------- writer

BagWriter::BagWriter(const std::string& path, const BagWriterOptions& options, bool overwrite)
    : RecordingWriter(path, options) {
  if (options_.batch_messages == 0) throw BagError("BagWriter: batch_messages must be > 0");
  prepare_path(overwrite, {"-wal", "-shm"});
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    const std::string e = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(path + ": cannot create: " + e);
  }
  // WAL + NORMAL: a commit is one sequential append; a crash loses at most the open batch.
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec(kSchema);
  const auto prepare = [&](const char* sql, sqlite3_stmt** s) {
    if (sqlite3_prepare_v2(db_, sql, -1, s, nullptr) != SQLITE_OK)
      throw BagError(path_ + ": " + sqlite_error(db_));
  };
  prepare("INSERT INTO messages(topic_id, receive_ns, source_ns, seq, data) VALUES(?, ?, ?, ?, ?)", &insert_msg_);
  prepare("INSERT OR REPLACE INTO metadata(key, value) VALUES(?, ?)", &set_meta_);
  prepare("UPDATE topics SET message_count = ?, gap_count = ? WHERE id = ?", &set_topic_counts_);
  begin_if_needed();
  write_metadata(false);
  flush();
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (const BagError&) {
    // Destructors must not throw; close() failing means the last batch is lost, which the
    // caller sees as committed_count() < message_count() if it checks.
  }
  finalize(insert_msg_);
  finalize(set_meta_);
  finalize(set_topic_counts_);
  sqlite3_close(db_);
}

void BagWriter::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
    const std::string e = err ? err : sqlite_error(db_);
    sqlite3_free(err);
    throw BagError(path_ + ": " + e);
  }
}

void BagWriter::begin_if_needed() {
  if (in_transaction_) return;
  exec("BEGIN");
  in_transaction_ = true;
}

int64_t BagWriter::add_topic(const std::string& name, const std::string& type_name, const std::string& qos) {
  if (closed_) throw BagError(path_ + ": add_topic after close");
  begin_if_needed();
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db_, "INSERT INTO topics(name, type_name, qos) VALUES(?, ?, ?)", -1, &s, nullptr);
  sqlite3_bind_text(s, 1, name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s, 2, type_name.c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_text(s, 3, qos.c_str(), -1, SQLITE_TRANSIENT);
  const int rc = sqlite3_step(s);
  sqlite3_finalize(s);
  if (rc != SQLITE_DONE) throw BagError(path_ + ": cannot add topic '" + name + "': " + sqlite_error(db_));
  const int64_t id = sqlite3_last_insert_rowid(db_);
  topics_[id] = TopicState{name};
  return id;
}

void BagWriter::write(int64_t topic_id, TimeNs receive_ns, TimeNs source_ns, uint32_t seq,
                      std::span<const uint8_t> data, bool has_seq) {
  if (closed_) throw BagError(path_ + ": write after close");
  TopicState& t = count_sample(topic_id, receive_ns, seq, has_seq);
  begin_if_needed();
  sqlite3_bind_int64(insert_msg_, 1, topic_id);
  sqlite3_bind_int64(insert_msg_, 2, receive_ns);
  sqlite3_bind_int64(insert_msg_, 3, source_ns);
  sqlite3_bind_int64(insert_msg_, 4, seq);
  sqlite3_bind_blob(insert_msg_, 5, data.data(), static_cast<int>(data.size()), SQLITE_STATIC);
  const int rc = sqlite3_step(insert_msg_);
  sqlite3_reset(insert_msg_);
  sqlite3_clear_bindings(insert_msg_);
  if (rc != SQLITE_DONE) {
    // count_sample counted it: take it back, the row is not in the file.
    --t.count;
    --message_count_;
    throw BagError(path_ + ": cannot write a sample: " + sqlite_error(db_));
  }
  if (++pending_ >= options_.batch_messages) flush();
}

void BagWriter::write_metadata(bool complete) {
  const auto set = [&](const std::string& k, const std::string& v) {
    sqlite3_bind_text(set_meta_, 1, k.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(set_meta_, 2, v.c_str(), -1, SQLITE_TRANSIENT);
    const int rc = sqlite3_step(set_meta_);
    sqlite3_reset(set_meta_);
    if (rc != SQLITE_DONE) throw BagError(path_ + ": cannot write metadata: " + sqlite_error(db_));
  };
  set("format_version", std::to_string(kBagFormatVersion));
  set("software_version", options_.software_version);
  set("vehicle", options_.vehicle);
  if (start_ns_) set("start_ns", std::to_string(*start_ns_));
  if (end_ns_) set("end_ns", std::to_string(*end_ns_));
  set("message_count", std::to_string(message_count_));
  set("gap_count", std::to_string(gap_count_));
  set("complete", complete ? "1" : "0");
  for (const auto& [id, t] : topics_) {
    sqlite3_bind_int64(set_topic_counts_, 1, static_cast<int64_t>(t.count));
    sqlite3_bind_int64(set_topic_counts_, 2, static_cast<int64_t>(t.gaps));
    sqlite3_bind_int64(set_topic_counts_, 3, id);
    const int rc = sqlite3_step(set_topic_counts_);
    sqlite3_reset(set_topic_counts_);
    if (rc != SQLITE_DONE) throw BagError(path_ + ": cannot write topic counts: " + sqlite_error(db_));
  }
}

void BagWriter::flush() {
  if (closed_ || !in_transaction_) return;
  write_metadata(false);
  exec("COMMIT");
  in_transaction_ = false;
  pending_ = 0;
  committed_count_ = message_count_;
}

void BagWriter::close() {
  if (closed_) return;
  begin_if_needed();
  write_metadata(true);
  exec("COMMIT");
  in_transaction_ = false;
  pending_ = 0;
  committed_count_ = message_count_;
  closed_ = true;
  // Fold the WAL back so the bag is one self-contained file.
  sqlite3_wal_checkpoint_v2(db_, nullptr, SQLITE_CHECKPOINT_TRUNCATE, nullptr, nullptr);
}

// ---------------------------------------------------------------- reader

BagReader::BagReader(const std::string& path) : RecordingReader(path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw BagError(path + ": no such file");
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    const std::string e = sqlite_error(db_);
    sqlite3_close(db_);
    db_ = nullptr;
    throw BagError(path + ": cannot open: " + e);
  }
  try {
    // The schema must be what this build writes.
    const std::map<std::string, std::vector<std::string>> expected{
        {"metadata", {"key", "value"}},
        {"topics", {"id", "name", "type_name", "qos", "message_count", "gap_count"}},
        {"messages", {"id", "topic_id", "receive_ns", "source_ns", "seq", "data"}}};
    for (const auto& [table, columns] : expected) {
      sqlite3_stmt* s = nullptr;
      const std::string sql = "PRAGMA table_info(" + table + ")";
      if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) fail("not a Gust bag: " + sqlite_error(db_));
      std::vector<std::string> have;
      int rc;
      while ((rc = sqlite3_step(s)) == SQLITE_ROW)
        have.push_back(column_text(s, 1));
      sqlite3_finalize(s);
      if (rc != SQLITE_DONE) fail("not a Gust bag: " + sqlite_error(db_));
      if (have.empty()) fail("not a Gust bag: no table '" + table + "'");
      for (const auto& c : columns)
        if (std::find(have.begin(), have.end(), c) == have.end())
          fail("not a Gust bag: table '" + table + "' has no column '" + c + "'");
    }
    sqlite3_stmt* s = nullptr;
    sqlite3_prepare_v2(db_, "SELECT key, value FROM metadata", -1, &s, nullptr);
    while (sqlite3_step(s) == SQLITE_ROW)
      metadata_[column_text(s, 0)] = column_text(s, 1);
    sqlite3_finalize(s);
    const std::string version = metadata("format_version");
    if (version.empty()) fail("not a Gust bag: no format_version in metadata");
    if (version != std::to_string(kBagFormatVersion))
      fail("bag format " + version + " is not readable by this build (reads format " +
           std::to_string(kBagFormatVersion) + ")");
    sqlite3_prepare_v2(db_, "SELECT id, name, type_name, qos, message_count, gap_count FROM topics ORDER BY id", -1,
                       &s, nullptr);
    int rc;
    while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
      BagTopic t;
      t.id = sqlite3_column_int64(s, 0);
      // NULL where the schema says NOT NULL: a damaged or hand-made file.
      for (int c = 1; c <= 3; ++c)
        if (sqlite3_column_type(s, c) == SQLITE_NULL) {
          sqlite3_finalize(s);
          fail("corrupt topics table: topic id " + std::to_string(t.id) + " has a NULL " +
               (c == 1 ? "name" : c == 2 ? "type_name" : "qos"));
        }
      t.name = column_text(s, 1);
      t.type_name = column_text(s, 2);
      t.qos = column_text(s, 3);
      t.message_count = static_cast<uint64_t>(sqlite3_column_int64(s, 4));
      t.gap_count = static_cast<uint64_t>(sqlite3_column_int64(s, 5));
      topics_.push_back(std::move(t));
    }
    sqlite3_finalize(s);
    if (rc != SQLITE_DONE) fail("cannot read topics: " + sqlite_error(db_));
    const std::string start = metadata("start_ns");
    if (!start.empty()) {
      const auto r = std::from_chars(start.data(), start.data() + start.size(), start_ns_);
      if (r.ec != std::errc() || r.ptr != start.data() + start.size()) fail("metadata start_ns is not an integer: '" + start + "'");
    } else {
      sqlite3_prepare_v2(db_, "SELECT MIN(receive_ns) FROM messages", -1, &s, nullptr);
      if (sqlite3_step(s) == SQLITE_ROW) start_ns_ = sqlite3_column_int64(s, 0);
      sqlite3_finalize(s);
    }
  } catch (...) {
    sqlite3_close(db_);
    db_ = nullptr;
    throw;
  }
}

BagReader::~BagReader() { sqlite3_close(db_); }

BagInfo BagReader::info() const {
  BagInfo info;
  info.metadata = metadata_;
  info.complete = metadata("complete") == "1";
  // Counts from the messages themselves: a killed recorder's topic rows are only as
  // fresh as its last batch, which is exactly what the file holds.
  std::map<int64_t, uint64_t> counts;
  sqlite3_stmt* s = nullptr;
  sqlite3_prepare_v2(db_, "SELECT topic_id, COUNT(*), MIN(receive_ns), MAX(receive_ns) FROM messages GROUP BY topic_id",
                     -1, &s, nullptr);
  int rc;
  bool any = false;
  while ((rc = sqlite3_step(s)) == SQLITE_ROW) {
    counts[sqlite3_column_int64(s, 0)] = static_cast<uint64_t>(sqlite3_column_int64(s, 1));
    const TimeNs lo = sqlite3_column_int64(s, 2), hi = sqlite3_column_int64(s, 3);
    info.first_receive_ns = any ? std::min(info.first_receive_ns, lo) : lo;
    info.last_receive_ns = any ? std::max(info.last_receive_ns, hi) : hi;
    any = true;
  }
  const std::string err = sqlite_error(db_);
  sqlite3_finalize(s);
  if (rc != SQLITE_DONE) fail("corrupt message table: " + err);
  for (BagTopic t : topics_) {
    t.message_count = counts[t.id];
    info.message_count += t.message_count;
    info.topics.push_back(std::move(t));
  }
  return info;
}

class BagReader::SqliteSource : public MessageSource {
 public:
  SqliteSource(const BagReader* reader, sqlite3_stmt* stmt) : reader_(reader), stmt_(stmt) {}
  ~SqliteSource() override {
    if (stmt_) sqlite3_finalize(stmt_);
  }
  SqliteSource(const SqliteSource&) = delete;
  SqliteSource& operator=(const SqliteSource&) = delete;
  bool next(BagMessage* out) override;

 private:
  const BagReader* reader_;
  sqlite3_stmt* stmt_;
  uint64_t rows_ = 0;  // handed out so far
  int64_t last_row_id_ = 0;
  TimeNs last_receive_ns_ = 0;
};

BagReader::Cursor BagReader::read(const BagQuery& q) const {
  std::string sql =
      "SELECT topic_id, receive_ns, source_ns, seq, data, id FROM messages WHERE receive_ns >= ? AND receive_ns <= ?";
  if (!q.topic_ids.empty()) {
    sql += " AND topic_id IN (";
    for (size_t i = 0; i < q.topic_ids.size(); ++i) sql += (i ? "," : "") + std::to_string(q.topic_ids[i]);
    sql += ")";
  }
  sql += " ORDER BY receive_ns, id";
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &s, nullptr) != SQLITE_OK) fail("cannot query: " + sqlite_error(db_));
  sqlite3_bind_int64(s, 1, q.from_receive_ns);
  sqlite3_bind_int64(s, 2, q.to_receive_ns);
  return Cursor(std::make_unique<SqliteSource>(this, s));
}

bool BagReader::SqliteSource::next(BagMessage* out) {
  if (!stmt_) return false;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_DONE) {
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    return false;
  }
  if (rc != SQLITE_ROW) {
    const std::string why = sqlite_error(reader_->db_);
    sqlite3_finalize(stmt_);
    stmt_ = nullptr;
    if (rows_ == 0) reader_->fail("corrupt data before the first row read: " + why);
    char at[160];
    std::snprintf(at, sizeof(at), "after row %lld (%llu rows read; receive_ns %lld, %.3f s into the recording)",
                  static_cast<long long>(last_row_id_), static_cast<unsigned long long>(rows_),
                  static_cast<long long>(last_receive_ns_), to_sec(last_receive_ns_ - reader_->start_ns_));
    reader_->fail(std::string("corrupt data ") + at + ": " + why);
  }
  out->row_id = sqlite3_column_int64(stmt_, 5);
  out->topic_id = sqlite3_column_int64(stmt_, 0);
  out->receive_ns = sqlite3_column_int64(stmt_, 1);
  out->source_ns = sqlite3_column_int64(stmt_, 2);
  out->seq = static_cast<uint32_t>(sqlite3_column_int64(stmt_, 3));
  const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, 4));
  out->data.assign(p, p + sqlite3_column_bytes(stmt_, 4));
  ++rows_;
  last_row_id_ = out->row_id;
  last_receive_ns_ = out->receive_ns;
  return true;
}

std::string BagReader::check_integrity() const {
  sqlite3_stmt* s = nullptr;
  if (sqlite3_prepare_v2(db_, "PRAGMA quick_check", -1, &s, nullptr) != SQLITE_OK) return sqlite_error(db_);
  std::string result;
  if (sqlite3_step(s) == SQLITE_ROW) result = column_text(s, 0);
  else result = sqlite_error(db_);
  sqlite3_finalize(s);
  return result == "ok" ? "" : result;
}

}  // namespace gust::record
