// MCAP writer and reader, written from the public specification (mcap.dev/spec).
#include "gust/record/mcap.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <limits>
#include <memory>

#include "gust/record/bag.hpp"

namespace gust::record {

namespace {

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

const char* record_name(uint8_t op) {
  switch (op) {
    case kHeader: return "Header";
    case kFooter: return "Footer";
    case kSchema: return "Schema";
    case kChannel: return "Channel";
    case kMessage: return "Message";
    case kChunk: return "Chunk";
    case kMessageIndex: return "Message Index";
    case kChunkIndex: return "Chunk Index";
    case kAttachment: return "Attachment";
    case kAttachmentIndex: return "Attachment Index";
    case kStatistics: return "Statistics";
    case kMetadata: return "Metadata";
    case kMetadataIndex: return "Metadata Index";
    case kSummaryOffset: return "Summary Offset";
    case kDataEnd: return "Data End";
    default: return op >= 0x80 ? "private" : "unknown";
  }
}

constexpr uint64_t kRecordHeaderBytes = 9;  // opcode + uint64 length
constexpr uint64_t kFooterBytes = kRecordHeaderBytes + 20;
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 30;  // refuse to inflate more than this
// Largest output per input byte a chunk may claim: lz4's format tops out near 255:1,
// zstd's densest blocks (runs of one byte) near 32768:1.
constexpr uint64_t kMaxLz4Ratio = 256;
constexpr uint64_t kMaxZstdRatio = 32768;

std::string hex32(uint32_t v) {
  char s[16];
  std::snprintf(s, sizeof(s), "0x%08x", v);
  return s;
}

// ------------------------------------------------------------ serialization

class Out {
 public:
  explicit Out(std::vector<uint8_t>* b) : b_(*b) {}
  void u8(uint8_t v) { b_.push_back(v); }
  void u16(uint16_t v) { le(v, 2); }
  void u32(uint32_t v) { le(v, 4); }
  void u64(uint64_t v) { le(v, 8); }
  void str(const std::string& s) {
    u32(static_cast<uint32_t>(s.size()));
    b_.insert(b_.end(), s.begin(), s.end());
  }
  void bytes(std::span<const uint8_t> d) { b_.insert(b_.end(), d.begin(), d.end()); }
  void string_map(const std::map<std::string, std::string>& m) {
    const size_t at = begin_u32();
    for (const auto& [k, v] : m) {
      str(k);
      str(v);
    }
    end_u32(at);
  }
  void u16_u64_map(const std::map<uint16_t, uint64_t>& m) {
    u32(static_cast<uint32_t>(m.size() * 10));
    for (const auto& [k, v] : m) {
      u16(k);
      u64(v);
    }
  }
  // A record: opcode, then its length patched by end_record.
  size_t begin_record(uint8_t op) {
    u8(op);
    const size_t at = b_.size();
    u64(0);
    return at;
  }
  void end_record(size_t at) { patch(at, b_.size() - at - 8, 8); }
  size_t begin_u32() {
    const size_t at = b_.size();
    u32(0);
    return at;
  }
  void end_u32(size_t at) { patch(at, b_.size() - at - 4, 4); }
  size_t size() const { return b_.size(); }

 private:
  void le(uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_.push_back(static_cast<uint8_t>(v >> (8 * i)));
  }
  void patch(size_t at, uint64_t v, int n) {
    for (int i = 0; i < n; ++i) b_[at + i] = static_cast<uint8_t>(v >> (8 * i));
  }
  std::vector<uint8_t>& b_;
};

// Reads one record's content; every failure names the record and what was missing.
class In {
 public:
  In(std::span<const uint8_t> d, std::string context) : d_(d), context_(std::move(context)) {}
  uint8_t u8(const char* field) { return static_cast<uint8_t>(le(1, field)); }
  uint16_t u16(const char* field) { return static_cast<uint16_t>(le(2, field)); }
  uint32_t u32(const char* field) { return static_cast<uint32_t>(le(4, field)); }
  uint64_t u64(const char* field) { return le(8, field); }
  std::span<const uint8_t> take(uint64_t n, const char* field) {
    if (n > d_.size() - pos_)
      fail(std::string("field '") + field + "' needs " + std::to_string(n) + " bytes, " +
           std::to_string(d_.size() - pos_) + " left in the record");
    auto s = d_.subspan(pos_, n);
    pos_ += n;
    return s;
  }
  std::string str(const char* field) {
    const auto s = take(u32(field), field);
    return std::string(s.begin(), s.end());
  }
  std::map<std::string, std::string> string_map(const char* field) {
    In m(take(u32(field), field), context_);
    std::map<std::string, std::string> out;
    while (!m.done()) {
      std::string k = m.str(field);
      out[k] = m.str(field);
    }
    return out;
  }
  std::map<uint16_t, uint64_t> u16_u64_map(const char* field) {
    In m(take(u32(field), field), context_);
    std::map<uint16_t, uint64_t> out;
    while (!m.done()) {
      const uint16_t k = m.u16(field);
      out[k] = m.u64(field);
    }
    return out;
  }
  std::span<const uint8_t> rest() { return take(d_.size() - pos_, "data"); }
  bool done() const { return pos_ == d_.size(); }
  [[noreturn]] void fail(const std::string& what) const { throw BagError(context_ + ": " + what); }

 private:
  uint64_t le(int n, const char* field) {
    const auto s = take(static_cast<uint64_t>(n), field);
    uint64_t v = 0;
    for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(s[i]) << (8 * i);
    return v;
  }
  std::span<const uint8_t> d_;
  size_t pos_ = 0;
  std::string context_;
};

struct MessageFields {
  uint16_t channel = 0;
  uint32_t seq = 0;
  uint64_t log_time = 0;
  uint64_t publish_time = 0;
  std::span<const uint8_t> data;
};

MessageFields parse_message(In& in) {
  MessageFields m;
  m.channel = in.u16("channel_id");
  m.seq = in.u32("sequence");
  m.log_time = in.u64("log_time");
  m.publish_time = in.u64("publish_time");
  m.data = in.rest();
  return m;
}

void to_bag_message(const MessageFields& f, int64_t row, BagMessage* out) {
  out->row_id = row;
  out->topic_id = f.channel;
  out->receive_ns = static_cast<TimeNs>(f.log_time);
  out->source_ns = static_cast<TimeNs>(f.publish_time);
  out->seq = f.seq;
  out->data.assign(f.data.begin(), f.data.end());
}

// Walks the records of a chunk's uncompressed data.
template <typename F>
void for_each_inner_record(std::span<const uint8_t> records, const std::string& context, F&& f) {
  uint64_t pos = 0;
  while (pos < records.size()) {
    const std::string where = context + ", inner record at byte " + std::to_string(pos) + " of its records";
    if (records.size() - pos < kRecordHeaderBytes) throw BagError(where + ": truncated record header");
    In h(records.subspan(pos, kRecordHeaderBytes), where);
    const uint8_t op = h.u8("opcode");
    const uint64_t len = h.u64("length");
    if (op == 0) throw BagError(where + ": invalid opcode 0x00");
    if (len > records.size() - pos - kRecordHeaderBytes)
      throw BagError(where + ": " + record_name(op) + " record of " + std::to_string(len) + " bytes runs past the chunk's end");
    f(op, records.subspan(pos + kRecordHeaderBytes, len), where + " (" + record_name(op) + ")");
    pos += kRecordHeaderBytes + len;
  }
}

}  // namespace

// ------------------------------------------------------------ CRC-32

uint32_t crc32_update(uint32_t crc, std::span<const uint8_t> data) {
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (uint8_t b : data) crc = table[(crc ^ b) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::string McapWriterOptions::validate() const {
  if (compression != "zstd" && compression != "lz4" && compression != "none")
    return "compression must be zstd, lz4 or none (got '" + compression + "')";
  if (chunk_bytes == 0) return "chunk_bytes must be > 0";
  if (chunk_period <= 0) return "chunk_period must be > 0 ns (got " + std::to_string(chunk_period) + ")";
  return {};
}

// ------------------------------------------------------------ writer

McapWriter::McapWriter(const std::string& path, const BagWriterOptions& options, const McapWriterOptions& mcap,
                       bool overwrite)
    : RecordingWriter(path, options), mcap_(mcap) {
  if (const std::string e = mcap_.validate(); !e.empty()) throw BagError("McapWriter: " + e);
  prepare_path(overwrite, {});
  file_ = std::fopen(path.c_str(), "wbx");
  if (!file_) throw BagError(path + ": cannot create: " + std::strerror(errno));
  std::vector<uint8_t> b(kMcapMagic.begin(), kMcapMagic.end());
  Out o(&b);
  const size_t at = o.begin_record(kHeader);
  o.str("");  // profile: none of the well-known ones
  o.str(mcap_.library + " " + options_.software_version);
  o.end_record(at);
  append(b, true);
  write_metadata(false);
}

McapWriter::~McapWriter() {
  try {
    close();
  } catch (const BagError&) {
    // Destructors must not throw; the file keeps its complete chunks (readable, incomplete).
  }
  if (file_) std::fclose(file_);
}

void McapWriter::append(const std::vector<uint8_t>& bytes, bool data_section) {
  if (!file_) throw BagError(path_ + ": write after close");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size() || std::fflush(file_) != 0)
    throw BagError(path_ + ": cannot write: " + std::strerror(errno));
  if (data_section) data_crc_ = crc32_update(data_crc_, bytes);
  offset_ += bytes.size();
}

int64_t McapWriter::add_topic(const std::string& name, const std::string& type_name, const std::string& qos) {
  if (closed_) throw BagError(path_ + ": add_topic after close");
  for (const auto& [id, c] : channels_)
    if (c.topic == name) throw BagError(path_ + ": cannot add topic '" + name + "': it exists");
  if (channels_.size() >= 65535) throw BagError(path_ + ": cannot add topic '" + name + "': 65535 channels is the most");
  std::vector<uint8_t> b;
  Out o(&b);
  auto [it, fresh] = schema_ids_.try_emplace(type_name, static_cast<uint16_t>(schema_ids_.size() + 1));
  if (fresh) {
    const std::string idl = idl_schema_text(type_name);
    const size_t at = o.begin_record(kSchema);
    o.u16(it->second);
    o.str(type_name);
    o.str(idl.empty() ? "" : "omgidl");
    o.str(idl);
    o.end_record(at);
    schema_records_.emplace_back(b.begin(), b.end());
  }
  const auto id = static_cast<uint16_t>(channels_.size() + 1);
  const size_t channel_at = o.size();
  const size_t at = o.begin_record(kChannel);
  o.u16(id);
  o.u16(it->second);
  o.str(name);
  o.str("cdr");
  o.string_map({{"qos", qos}});
  o.end_record(at);
  channel_records_.emplace_back(b.begin() + static_cast<std::ptrdiff_t>(channel_at), b.end());
  append(b, true);
  channels_[id] = Channel{it->second, name, qos};
  topics_[id] = TopicState{name};
  return id;
}

void McapWriter::write(int64_t topic_id, TimeNs receive_ns, TimeNs source_ns, uint32_t seq,
                       std::span<const uint8_t> data, bool has_seq) {
  if (closed_) throw BagError(path_ + ": write after close");
  count_sample(topic_id, receive_ns, seq, has_seq);
  if (!chunk_.empty() && (receive_ns - chunk_start_ >= mcap_.chunk_period || chunk_end_ - receive_ns >= mcap_.chunk_period))
    write_chunk();
  if (chunk_.empty()) chunk_start_ = chunk_end_ = receive_ns;
  chunk_start_ = std::min(chunk_start_, receive_ns);
  chunk_end_ = std::max(chunk_end_, receive_ns);
  const auto channel = static_cast<uint16_t>(topic_id);
  chunk_index_[channel].emplace_back(static_cast<uint64_t>(receive_ns), chunk_.size());
  Out o(&chunk_);
  const size_t at = o.begin_record(kMessage);
  o.u16(channel);
  o.u32(seq);
  o.u64(static_cast<uint64_t>(receive_ns));
  o.u64(static_cast<uint64_t>(source_ns));
  o.bytes(data);
  o.end_record(at);
  if (chunk_.size() >= mcap_.chunk_bytes) write_chunk();
}

void McapWriter::write_chunk() {
  if (chunk_.empty()) return;
  const uint32_t crc = crc32(chunk_);
  std::vector<uint8_t> packed;
  std::string compression;
  if (mcap_.compression == "zstd") {
    compression = "zstd";
    packed.resize(ZSTD_compressBound(chunk_.size()));
    const size_t n = ZSTD_compress(packed.data(), packed.size(), chunk_.data(), chunk_.size(), 1);
    if (ZSTD_isError(n)) throw BagError(path_ + ": zstd compression failed: " + ZSTD_getErrorName(n));
    packed.resize(n);
  } else if (mcap_.compression == "lz4") {
    compression = "lz4";
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.blockMode = LZ4F_blockIndependent;
    packed.resize(LZ4F_compressFrameBound(chunk_.size(), &prefs));
    const size_t n = LZ4F_compressFrame(packed.data(), packed.size(), chunk_.data(), chunk_.size(), &prefs);
    if (LZ4F_isError(n)) throw BagError(path_ + ": lz4 compression failed: " + LZ4F_getErrorName(n));
    packed.resize(n);
  }
  const std::vector<uint8_t>& records = compression.empty() ? chunk_ : packed;
  std::vector<uint8_t> b;
  b.reserve(records.size() + 128);
  Out o(&b);
  const size_t at = o.begin_record(kChunk);
  o.u64(static_cast<uint64_t>(chunk_start_));
  o.u64(static_cast<uint64_t>(chunk_end_));
  o.u64(chunk_.size());
  o.u32(crc);
  o.str(compression);
  o.u64(records.size());
  o.bytes(records);
  o.end_record(at);
  ChunkIndexEntry e;
  e.start = chunk_start_;
  e.end = chunk_end_;
  e.offset = offset_;
  e.length = b.size();
  e.compressed_size = records.size();
  e.uncompressed_size = chunk_.size();
  for (const auto& [channel, entries] : chunk_index_) {
    e.index_offsets[channel] = offset_ + b.size();
    const size_t mi = o.begin_record(kMessageIndex);
    o.u16(channel);
    o.u32(static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) {
      o.u64(t);
      o.u64(off);
    }
    o.end_record(mi);
    channel_counts_[channel] += entries.size();
  }
  e.index_length = b.size() - e.length;
  append(b, true);
  chunks_.push_back(std::move(e));
  chunk_.clear();
  chunk_index_.clear();
  committed_count_ = message_count_;
}

void McapWriter::write_metadata(bool complete) {
  std::map<std::string, std::string> m{{"format_version", std::to_string(kBagFormatVersion)},
                                       {"software_version", options_.software_version},
                                       {"vehicle", options_.vehicle},
                                       {"message_count", std::to_string(committed_count_)},
                                       {"gap_count", std::to_string(gap_count_)},
                                       {"complete", complete ? "1" : "0"}};
  if (start_ns_) m["start_ns"] = std::to_string(*start_ns_);
  if (end_ns_) m["end_ns"] = std::to_string(*end_ns_);
  gaps_written_.clear();
  for (const auto& [id, t] : topics_) {
    gaps_written_[id] = t.gaps;
    if (t.gaps > 0) m["gaps:" + t.name] = std::to_string(t.gaps);
  }
  std::vector<uint8_t> b;
  Out o(&b);
  const size_t at = o.begin_record(kMetadata);
  o.str("gust");
  o.string_map(m);
  o.end_record(at);
  metadata_records_.emplace_back(offset_, b.size());
  append(b, true);
}

void McapWriter::flush() {
  if (closed_) return;
  write_chunk();
  for (const auto& [id, t] : topics_) {
    auto it = gaps_written_.find(id);
    if (it == gaps_written_.end() ? t.gaps > 0 : it->second != t.gaps) {
      write_metadata(false);
      break;
    }
  }
}

void McapWriter::close() {
  if (closed_) return;
  write_chunk();
  write_metadata(true);
  {
    std::vector<uint8_t> b;
    Out o(&b);
    const size_t at = o.begin_record(kDataEnd);
    o.u32(data_crc_);
    o.end_record(at);
    append(b, false);
  }
  const uint64_t summary_start = offset_;
  std::vector<uint8_t> s;
  Out o(&s);
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;  // opcode, start, length
  const auto group = [&](uint8_t op, const auto& write_records) {
    const size_t begin = s.size();
    write_records();
    if (s.size() > begin) groups.emplace_back(op, summary_start + begin, s.size() - begin);
  };
  group(kSchema, [&] {
    for (const auto& r : schema_records_) o.bytes(r);
  });
  group(kChannel, [&] {
    for (const auto& r : channel_records_) o.bytes(r);
  });
  group(kStatistics, [&] {
    const size_t at = o.begin_record(kStatistics);
    o.u64(message_count_);
    o.u16(static_cast<uint16_t>(schema_ids_.size()));
    o.u32(static_cast<uint32_t>(channels_.size()));
    o.u32(0);  // attachments
    o.u32(static_cast<uint32_t>(metadata_records_.size()));
    o.u32(static_cast<uint32_t>(chunks_.size()));
    TimeNs lo = 0, hi = 0;
    for (size_t i = 0; i < chunks_.size(); ++i) {
      lo = i ? std::min(lo, chunks_[i].start) : chunks_[i].start;
      hi = i ? std::max(hi, chunks_[i].end) : chunks_[i].end;
    }
    o.u64(static_cast<uint64_t>(lo));
    o.u64(static_cast<uint64_t>(hi));
    std::map<uint16_t, uint64_t> counts;
    for (const auto& [id, c] : channels_) counts[id] = channel_counts_.count(id) ? channel_counts_.at(id) : 0;
    o.u16_u64_map(counts);
    o.end_record(at);
  });
  group(kMetadataIndex, [&] {
    for (const auto& [off, len] : metadata_records_) {
      const size_t at = o.begin_record(kMetadataIndex);
      o.u64(off);
      o.u64(len);
      o.str("gust");
      o.end_record(at);
    }
  });
  group(kChunkIndex, [&] {
    for (const auto& c : chunks_) {
      const size_t at = o.begin_record(kChunkIndex);
      o.u64(static_cast<uint64_t>(c.start));
      o.u64(static_cast<uint64_t>(c.end));
      o.u64(c.offset);
      o.u64(c.length);
      o.u16_u64_map(c.index_offsets);
      o.u64(c.index_length);
      o.str(mcap_.compression == "none" ? "" : mcap_.compression);
      o.u64(c.compressed_size);
      o.u64(c.uncompressed_size);
      o.end_record(at);
    }
  });
  const uint64_t summary_offset_start = summary_start + s.size();
  for (const auto& [op, start, length] : groups) {
    const size_t at = o.begin_record(kSummaryOffset);
    o.u8(op);
    o.u64(start);
    o.u64(length);
    o.end_record(at);
  }
  // The Footer's length is written before the CRC, which covers it.
  o.u8(kFooter);
  o.u64(20);
  o.u64(summary_start);
  o.u64(summary_offset_start);
  o.u32(crc32(s));  // the summary, the summary offsets and the footer up to here
  o.bytes(kMcapMagic);
  append(s, false);
  closed_ = true;
  committed_count_ = message_count_;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) throw BagError(path_ + ": cannot close: " + std::strerror(errno));
}

// ------------------------------------------------------------ reader

McapReader::McapReader(const std::string& path) : RecordingReader(path) {
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) fail(std::string("cannot open: ") + std::strerror(errno));
  try {
    if (std::fseek(file_, 0, SEEK_END) != 0) fail("cannot seek");
    size_ = static_cast<uint64_t>(std::ftell(file_));
    if (size_ < kMcapMagic.size())
      fail("not an MCAP file: " + std::to_string(size_) + " bytes, shorter than the 8-byte magic");
    std::array<uint8_t, 8> magic{};
    read_at(0, magic.data(), magic.size());
    if (magic != kMcapMagic) {
      std::string got;
      for (uint8_t c : magic) {
        char h[4];
        std::snprintf(h, sizeof(h), "%02x ", c);
        got += h;
      }
      got.pop_back();
      fail("not an MCAP file: bad magic at offset 0 (got " + got + ", MCAP files start 89 4d 43 41 50 30 0d 0a)");
    }
    scan_data_section();
    finish_topics();
  } catch (...) {
    std::fclose(file_);
    file_ = nullptr;
    throw;
  }
}

McapReader::~McapReader() {
  if (file_) std::fclose(file_);
}

void McapReader::read_at(uint64_t offset, void* out, size_t n) const {
  if (offset > size_ || n > size_ - offset)
    fail("offset " + std::to_string(offset) + ": read of " + std::to_string(n) + " bytes past the end of the file (" +
         std::to_string(size_) + " bytes)");
  if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0 || std::fread(out, 1, n, file_) != n)
    fail("offset " + std::to_string(offset) + ": read failed: " + std::strerror(errno));
}

std::vector<uint8_t> McapReader::bytes_at(uint64_t offset, uint64_t n) const {
  if (offset > size_ || n > size_ - offset)
    fail("offset " + std::to_string(offset) + ": " + std::to_string(n) + " bytes run past the end of the file (" +
         std::to_string(size_) + " bytes)");
  std::vector<uint8_t> b(n);
  if (n) read_at(offset, b.data(), n);
  return b;
}

void McapReader::add_schema_or_channel(uint8_t op, std::span<const uint8_t> content, uint64_t offset,
                                       const char* where) {
  In in(content, path_ + ": offset " + std::to_string(offset) + ": " + where + record_name(op) + " record");
  if (op == kSchema) {
    const uint16_t id = in.u16("id");
    SchemaInfo s;
    s.name = in.str("name");
    s.encoding = in.str("encoding");
    in.take(in.u32("data"), "data");
    if (id != 0) schemas_.try_emplace(id, std::move(s));
    return;
  }
  const uint16_t id = in.u16("id");
  ChannelInfo c;
  c.schema_id = in.u16("schema_id");
  c.topic = in.str("topic");
  c.encoding = in.str("message_encoding");
  c.metadata = in.string_map("metadata");
  channels_.try_emplace(id, std::move(c));
}

void McapReader::scan_data_section() {
  // Header.
  const uint64_t header_at = kMcapMagic.size();
  if (size_ < header_at + kRecordHeaderBytes) fail("offset 8: truncated Header record (the file ends after the magic)");
  std::array<uint8_t, kRecordHeaderBytes> rh{};
  read_at(header_at, rh.data(), rh.size());
  {
    In h(rh, path_ + ": offset 8");
    const uint8_t op = h.u8("opcode");
    const uint64_t len = h.u64("length");
    if (op != kHeader)
      h.fail(std::string("expected the Header record (opcode 0x01), found ") + record_name(op) + " (opcode " +
             std::to_string(op) + ")");
    if (len > size_ - header_at - kRecordHeaderBytes) h.fail("truncated Header record");
    const auto content = bytes_at(header_at + kRecordHeaderBytes, len);
    In in(content, path_ + ": offset 8: Header record");
    profile_ = in.str("profile");
    library_ = in.str("library");
  }
  uint64_t pos = header_at + kRecordHeaderBytes + (rh[1] | uint64_t{rh[2]} << 8 | uint64_t{rh[3]} << 16 |
                                                     uint64_t{rh[4]} << 24 | uint64_t{rh[5]} << 32 |
                                                     uint64_t{rh[6]} << 40 | uint64_t{rh[7]} << 48 |
                                                     uint64_t{rh[8]} << 56);
  // Footer, when the file ends with one.
  bool has_footer = false;
  uint64_t footer_at = size_, summary_start = 0, summary_offset_start = 0;
  uint32_t summary_crc = 0;
  if (size_ >= pos + kFooterBytes + kMcapMagic.size()) {
    std::array<uint8_t, 8> tail{};
    read_at(size_ - 8, tail.data(), tail.size());
    if (tail == kMcapMagic) {
      has_footer = true;
      footer_at = size_ - 8 - kFooterBytes;
      const auto f = bytes_at(footer_at, kFooterBytes);
      In in(f, path_ + ": offset " + std::to_string(footer_at) + ": Footer record");
      const uint8_t op = in.u8("opcode");
      const uint64_t len = in.u64("length");
      if (op != kFooter || len != 20)
        in.fail("the trailing magic is not preceded by a Footer record (opcode 0x02, 20 bytes)");
      summary_start = in.u64("summary_start");
      summary_offset_start = in.u64("summary_offset_start");
      summary_crc = in.u32("summary_crc");
    }
  }
  // Records up to DataEnd.
  Chunk* open_chunk = nullptr;  // the chunk whose Message Index records may follow
  const auto finish_chunk = [&] {
    if (!open_chunk) return;
    if (!open_chunk->indexed) count_chunk_messages(*open_chunk);
    open_chunk->first_row = rows_ + 1;
    for (const auto& [ch, n] : open_chunk->counts) rows_ += n;
    open_chunk = nullptr;
  };
  bool data_end = false;
  while (pos < footer_at) {
    if (footer_at - pos < kRecordHeaderBytes) {
      incomplete_reason_ = "the data ends in a truncated record header at offset " + std::to_string(pos);
      break;
    }
    read_at(pos, rh.data(), rh.size());
    In h(rh, path_ + ": offset " + std::to_string(pos));
    const uint8_t op = h.u8("opcode");
    const uint64_t len = h.u64("length");
    const std::string where = path_ + ": offset " + std::to_string(pos) + ": " + record_name(op) + " record";
    if (op == 0) h.fail("invalid opcode 0x00 (corrupt data)");
    if (len > footer_at - pos - kRecordHeaderBytes) {
      if (has_footer)
        throw BagError(where + ": length " + std::to_string(len) + " runs past the Footer at offset " +
                       std::to_string(footer_at));
      incomplete_reason_ = "the data ends in a truncated " + std::string(record_name(op)) + " record at offset " +
                           std::to_string(pos) + " (" + std::to_string(len + kRecordHeaderBytes) + " bytes, " +
                           std::to_string(footer_at - pos) + " in the file)";
      // The last chunk's indexes may be cut short too: count its messages from its records.
      if (open_chunk) open_chunk->indexed = false;
      break;
    }
    const uint64_t content_at = pos + kRecordHeaderBytes;
    if (op != kMessageIndex) finish_chunk();
    switch (op) {
      case kSchema:
      case kChannel:
        add_schema_or_channel(op, bytes_at(content_at, len), pos, "");
        break;
      case kMessage: {
        const auto content = bytes_at(content_at, len);
        In in(content, where);
        const MessageFields f = parse_message(in);
        BagMessage m;
        to_bag_message(f, static_cast<int64_t>(++rows_), &m);
        loose_.push_back(std::move(m));
        break;
      }
      case kChunk: {
        const auto head = bytes_at(content_at, std::min<uint64_t>(len, 32));
        In in(head, where);
        Chunk c;
        c.offset = pos;
        c.length = kRecordHeaderBytes + len;
        c.start = static_cast<TimeNs>(in.u64("message_start_time"));
        c.end = static_cast<TimeNs>(in.u64("message_end_time"));
        c.uncompressed_size = in.u64("uncompressed_size");
        c.crc = in.u32("uncompressed_crc");
        const uint32_t clen = in.u32("compression");
        if (clen > len - 32) in.fail("compression name of " + std::to_string(clen) + " bytes runs past the record");
        const auto tail = bytes_at(content_at + 32, std::min<uint64_t>(len - 32, clen + 8));
        In in2(tail, where);
        const auto name = in2.take(clen, "compression");
        c.compression.assign(name.begin(), name.end());
        c.compressed_size = in2.u64("records");
        c.data_offset = content_at + 32 + clen + 8;
        if (c.compressed_size != len - 32 - clen - 8)
          in.fail("records length " + std::to_string(c.compressed_size) + " does not fill the record (" +
                  std::to_string(len - 32 - clen - 8) + " bytes)");
        chunks_.push_back(std::move(c));
        open_chunk = &chunks_.back();
        break;
      }
      case kMessageIndex: {
        const auto content = bytes_at(content_at, len);
        In in(content, where);
        const uint16_t ch = in.u16("channel_id");
        const uint32_t bytes = in.u32("records");
        if (bytes % 16 != 0) in.fail("records array of " + std::to_string(bytes) + " bytes is not a multiple of 16");
        in.take(bytes, "records");
        if (open_chunk) {
          open_chunk->indexed = true;
          open_chunk->counts[ch] += bytes / 16;
        }
        break;
      }
      case kMetadata: {
        const auto content = bytes_at(content_at, len);
        In in(content, where);
        const std::string name = in.str("name");
        auto m = in.string_map("metadata");
        if (name == "gust") metadata_ = std::move(m);
        break;
      }
      case kDataEnd: {
        const auto content = bytes_at(content_at, len);
        In in(content, where);
        data_end_crc_ = in.u32("data_section_crc");
        data_end_offset_ = pos;
        data_end = true;
        break;
      }
      default:
        break;  // attachments, private and future records: not ours
    }
    pos = content_at + len;
    if (data_end) break;
  }
  finish_chunk();
  if (has_footer && !data_end)
    fail("offset " + std::to_string(pos) + ": the data section has no Data End record before the Footer");
  complete_ = has_footer && data_end;
  if (complete_) {
    // The CRC first: a damaged summary is named as such, not by the field it garbles.
    if (summary_crc != 0 && summary_start != 0 && summary_start <= footer_at) {
      uint32_t crc = 0;
      const uint64_t end = footer_at + kRecordHeaderBytes + 16;
      for (uint64_t at = summary_start; at < end; at += uint64_t{1} << 20) {
        const auto block = bytes_at(at, std::min<uint64_t>(uint64_t{1} << 20, end - at));
        crc = crc32_update(crc, block);
      }
      if (crc != summary_crc)
        fail("offset " + std::to_string(summary_start) + ": summary section: CRC mismatch (the Footer says " +
             hex32(summary_crc) + ", the bytes give " + hex32(crc) + ")");
    }
    if (summary_start != 0) read_summary(summary_start, footer_at);
    if (summary_offset_start != 0 && (summary_offset_start < summary_start || summary_offset_start > footer_at))
      fail("offset " + std::to_string(footer_at) + ": Footer record: summary_offset_start " +
           std::to_string(summary_offset_start) + " is outside the summary");
  } else if (incomplete_reason_.empty()) {
    incomplete_reason_ = data_end ? "the file ends after the data section (no summary or Footer)"
                                  : "the file ends without a Data End record (the writer did not close it)";
  }
}

void McapReader::read_summary(uint64_t summary_start, uint64_t footer_at) {
  if (summary_start < data_end_offset_ || summary_start > footer_at)
    fail("Footer: summary_start " + std::to_string(summary_start) + " is outside the file's summary (" +
         std::to_string(data_end_offset_) + " .. " + std::to_string(footer_at) + ")");
  const auto s = bytes_at(summary_start, footer_at - summary_start);
  uint64_t pos = 0;
  while (pos < s.size()) {
    const uint64_t at = summary_start + pos;
    const std::string where = path_ + ": offset " + std::to_string(at);
    if (s.size() - pos < kRecordHeaderBytes) throw BagError(where + ": truncated record header in the summary");
    In h(std::span<const uint8_t>(s).subspan(pos, kRecordHeaderBytes), where);
    const uint8_t op = h.u8("opcode");
    const uint64_t len = h.u64("length");
    if (op == 0) h.fail("invalid opcode 0x00 in the summary");
    if (len > s.size() - pos - kRecordHeaderBytes)
      h.fail(std::string(record_name(op)) + " record of " + std::to_string(len) + " bytes runs past the Footer");
    const auto content = std::span<const uint8_t>(s).subspan(pos + kRecordHeaderBytes, len);
    In in(content, where + ": " + record_name(op) + " record (summary)");
    if (op == kSchema || op == kChannel) {
      add_schema_or_channel(op, content, at, "summary ");
    } else if (op == kStatistics) {
      summary_.has_statistics = true;
      summary_.message_count = in.u64("message_count");
      in.u16("schema_count");
      in.u32("channel_count");
      in.u32("attachment_count");
      in.u32("metadata_count");
      summary_.chunk_count = in.u32("chunk_count");
      summary_.start = static_cast<TimeNs>(in.u64("message_start_time"));
      summary_.end = static_cast<TimeNs>(in.u64("message_end_time"));
      summary_.channel_counts = in.u16_u64_map("channel_message_counts");
    } else if (op == kChunkIndex) {
      in.u64("message_start_time");
      in.u64("message_end_time");
      const uint64_t off = in.u64("chunk_start_offset");
      const uint64_t length = in.u64("chunk_length");
      summary_.chunk_index.emplace_back(off, length);
    }
    pos += kRecordHeaderBytes + len;
  }
}

std::vector<uint8_t> inflate_chunk(const std::string& compression, std::vector<uint8_t> packed,
                                   uint64_t uncompressed_size, const std::string& where) {
  // Nothing is allocated for what the compressed bytes cannot hold: frames that state their
  // content size must state uncompressed_size, and a claim allocated up front may not exceed
  // the codec's largest ratio (a few KB claiming a GB would otherwise cost that GB per read).
  const auto check_claim = [&](const char* codec, bool known, uint64_t stated, uint64_t max_ratio) {
    if (known && stated != uncompressed_size)
      throw BagError(where + ": the " + codec + " frame holds " + std::to_string(stated) +
                     " bytes, uncompressed_size says " + std::to_string(uncompressed_size));
    if (uncompressed_size > max_ratio * packed.size() + 65536)
      throw BagError(where + ": uncompressed_size " + std::to_string(uncompressed_size) + " from " +
                     std::to_string(packed.size()) + " " + codec + " bytes is beyond the codec's ratio");
  };
  std::vector<uint8_t> out;
  if (compression.empty()) {
    out = std::move(packed);
  } else if (compression == "zstd") {
    if (packed.empty()) throw BagError(where + ": zstd decompression failed: the records are not zstd frames (empty)");
    // The content sizes the frames state, summed (a chunk may hold several frames).
    unsigned long long stated = 0;
    for (size_t at = 0; at < packed.size() && stated != ZSTD_CONTENTSIZE_UNKNOWN;) {
      const size_t frame = ZSTD_findFrameCompressedSize(packed.data() + at, packed.size() - at);
      const unsigned long long size =
          ZSTD_isError(frame) ? ZSTD_CONTENTSIZE_ERROR : ZSTD_getFrameContentSize(packed.data() + at, frame);
      if (size == ZSTD_CONTENTSIZE_ERROR)
        throw BagError(where + ": zstd decompression failed: the records are not zstd frames (at byte " +
                       std::to_string(at) + ")");
      stated = size == ZSTD_CONTENTSIZE_UNKNOWN ? size : stated + size;
      at += frame;
    }
    if (stated != ZSTD_CONTENTSIZE_UNKNOWN) {
      check_claim("zstd", true, stated, kMaxZstdRatio);
      out.resize(uncompressed_size);
      const size_t n = ZSTD_decompress(out.data(), out.size(), packed.data(), packed.size());
      if (ZSTD_isError(n)) throw BagError(where + ": zstd decompression failed: " + ZSTD_getErrorName(n));
      out.resize(n);
    } else {
      // A streamed frame: no claim to check up front; the output grows with what it really
      // holds, up to uncompressed_size.
      const std::unique_ptr<ZSTD_DStream, size_t (*)(ZSTD_DStream*)> ds(ZSTD_createDStream(), &ZSTD_freeDStream);
      if (!ds) throw BagError(where + ": zstd: cannot create a decompression stream");
      std::vector<uint8_t> buf(ZSTD_DStreamOutSize());
      ZSTD_inBuffer in{packed.data(), packed.size(), 0};
      for (;;) {
        ZSTD_outBuffer o{buf.data(), buf.size(), 0};
        const size_t r = ZSTD_decompressStream(ds.get(), &o, &in);
        if (ZSTD_isError(r)) throw BagError(where + ": zstd decompression failed: " + ZSTD_getErrorName(r));
        if (out.size() + o.pos > uncompressed_size)
          throw BagError(where + ": the zstd frame holds more than uncompressed_size (" +
                         std::to_string(uncompressed_size) + " bytes)");
        out.insert(out.end(), buf.data(), buf.data() + o.pos);
        if (r == 0 || (o.pos == 0 && in.pos == in.size)) break;  // frame done, or input used up
      }
    }
  } else if (compression == "lz4") {
    LZ4F_dctx* raw = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION)))
      throw BagError(where + ": lz4: cannot create a decompression context");
    const std::unique_ptr<LZ4F_dctx, LZ4F_errorCode_t (*)(LZ4F_dctx*)> ctx(raw, &LZ4F_freeDecompressionContext);
    LZ4F_frameInfo_t info{};
    size_t header = packed.size();
    const size_t rc_info = LZ4F_getFrameInfo(ctx.get(), &info, packed.data(), &header);
    if (LZ4F_isError(rc_info)) throw BagError(where + ": lz4 frame header: " + LZ4F_getErrorName(rc_info));
    check_claim("lz4", info.contentSize != 0, info.contentSize, kMaxLz4Ratio);  // contentSize 0: not stated
    // getFrameInfo consumed the header: decompress from where it stopped.
    out.resize(uncompressed_size);
    size_t in_at = header, out_at = 0, rc = 1;
    while (rc != 0 && in_at < packed.size()) {
      size_t in_n = packed.size() - in_at, out_n = out.size() - out_at;
      rc = LZ4F_decompress(ctx.get(), out.data() + out_at, &out_n, packed.data() + in_at, &in_n, nullptr);
      if (LZ4F_isError(rc)) throw BagError(where + ": lz4 decompression failed: " + LZ4F_getErrorName(rc));
      in_at += in_n;
      out_at += out_n;
      if (in_n == 0 && out_n == 0) break;  // no progress: the output is full
    }
    if (rc != 0) throw BagError(where + ": lz4 data is cut short or larger than uncompressed_size");
    out.resize(out_at);
  } else {
    throw BagError(where + ": unsupported compression '" + compression + "' (this reader reads zstd, lz4 and none)");
  }
  if (out.size() != uncompressed_size)
    throw BagError(where + ": the records decompress to " + std::to_string(out.size()) + " bytes, uncompressed_size says " +
                   std::to_string(uncompressed_size));
  return out;
}

std::vector<uint8_t> McapReader::chunk_records(const Chunk& c) const {
  const std::string where = path_ + ": offset " + std::to_string(c.offset) + ": Chunk record";
  if (c.uncompressed_size > kMaxChunkBytes)
    throw BagError(where + ": uncompressed_size " + std::to_string(c.uncompressed_size) +
                   " is more than this reader accepts (" + std::to_string(kMaxChunkBytes) + " bytes)");
  std::vector<uint8_t> out =
      inflate_chunk(c.compression, bytes_at(c.data_offset, c.compressed_size), c.uncompressed_size, where);
  if (c.crc != 0) {
    const uint32_t crc = crc32(out);
    if (crc != c.crc)
      throw BagError(where + ": CRC mismatch (the chunk says " + hex32(c.crc) + ", its records give " + hex32(crc) + ")");
  }
  return out;
}

void McapReader::count_chunk_messages(Chunk& c) {
  c.counts.clear();
  const auto records = chunk_records(c);
  for_each_inner_record(records, path_ + ": offset " + std::to_string(c.offset) + ": Chunk record",
                        [&](uint8_t op, std::span<const uint8_t> content, const std::string& where) {
                          if (op == kSchema || op == kChannel) {
                            add_schema_or_channel(op, content, c.offset, "Chunk's ");
                          } else if (op == kMessage) {
                            In in(content, where);
                            ++c.counts[in.u16("channel_id")];
                          }
                        });
}

void McapReader::finish_topics() {
  std::map<uint16_t, uint64_t> counts;
  for (const auto& c : chunks_)
    for (const auto& [ch, n] : c.counts) counts[ch] += n;
  for (const auto& m : loose_) ++counts[static_cast<uint16_t>(m.topic_id)];
  for (const auto& [id, ch] : channels_) {
    BagTopic t;
    t.id = id;
    t.name = ch.topic;
    auto s = schemas_.find(ch.schema_id);
    t.type_name = s == schemas_.end() ? "" : s->second.name;
    auto q = ch.metadata.find("qos");
    t.qos = q == ch.metadata.end() ? "sensor" : q->second;
    t.message_count = counts[id];
    const std::string gaps = metadata("gaps:" + ch.topic, "0");
    std::from_chars(gaps.data(), gaps.data() + gaps.size(), t.gap_count);
    topics_.push_back(std::move(t));
  }
  metadata_["complete"] = complete_ ? "1" : "0";
  const std::string start = metadata("start_ns");
  bool have_start = false;
  if (!start.empty()) {
    const auto r = std::from_chars(start.data(), start.data() + start.size(), start_ns_);
    if (r.ec != std::errc() || r.ptr != start.data() + start.size())
      fail("metadata start_ns is not an integer: '" + start + "'");
    have_start = true;
  }
  if (!have_start) start_ns_ = info().first_receive_ns;
}

BagInfo McapReader::info() const {
  BagInfo info;
  info.metadata = metadata_;
  info.topics = topics_;
  info.message_count = rows_;
  info.complete = complete_;
  info.incomplete_reason = incomplete_reason_;
  bool any = false;
  const auto span = [&](TimeNs lo, TimeNs hi) {
    info.first_receive_ns = any ? std::min(info.first_receive_ns, lo) : lo;
    info.last_receive_ns = any ? std::max(info.last_receive_ns, hi) : hi;
    any = true;
  };
  for (const auto& c : chunks_)
    if (!c.counts.empty()) span(c.start, c.end);
  for (const auto& m : loose_) span(m.receive_ns, m.receive_ns);
  return info;
}

// Merges the chunks' messages into receive order: a chunk is opened when its start time
// is reached, so only chunks that overlap in time are in memory together.
class McapReader::Source : public MessageSource {
 public:
  Source(const McapReader* r, const BagQuery& q) : r_(r), q_(q) {
    std::sort(q_.topic_ids.begin(), q_.topic_ids.end());
    const auto& chunks = r_->chunks();
    for (size_t i = 0; i < chunks.size(); ++i) {
      const Chunk& c = chunks[i];
      if (c.counts.empty() || c.end < q_.from_receive_ns || c.start > q_.to_receive_ns) continue;
      bool wanted = q_.topic_ids.empty();
      for (const auto& [ch, n] : c.counts) wanted = wanted || (n > 0 && selected(ch));
      if (wanted) order_.push_back(i);
    }
    std::stable_sort(order_.begin(), order_.end(),
                     [&](size_t a, size_t b) { return chunks[a].start < chunks[b].start; });
    Open loose{{}, 0, std::numeric_limits<size_t>::max()};
    for (const auto& m : r_->loose_messages())
      if (keep(static_cast<uint16_t>(m.topic_id), m.receive_ns)) loose.messages.push_back(m);
    if (!loose.messages.empty()) {
      std::stable_sort(loose.messages.begin(), loose.messages.end(),
                       [](const BagMessage& a, const BagMessage& b) { return a.receive_ns < b.receive_ns; });
      open_.push_back(std::move(loose));
    }
  }

  bool next(BagMessage* out) override {
    for (;;) {
      Open* best = nullptr;
      for (auto& o : open_) {
        const BagMessage& m = o.messages[o.pos];
        if (!best || m.receive_ns < best->messages[best->pos].receive_ns ||
            (m.receive_ns == best->messages[best->pos].receive_ns && o.chunk < best->chunk))
          best = &o;
      }
      if (next_chunk_ < order_.size() &&
          (!best || r_->chunks()[order_[next_chunk_]].start <= best->messages[best->pos].receive_ns)) {
        load(order_[next_chunk_++]);
        continue;
      }
      if (!best) return false;
      *out = std::move(best->messages[best->pos]);
      if (++best->pos == best->messages.size()) open_.erase(open_.begin() + (best - open_.data()));
      return true;
    }
  }

 private:
  struct Open {
    std::vector<BagMessage> messages;
    size_t pos = 0;
    size_t chunk = 0;  // file order, for ties
  };
  bool selected(uint16_t ch) const {
    return q_.topic_ids.empty() || std::binary_search(q_.topic_ids.begin(), q_.topic_ids.end(), int64_t{ch});
  }
  bool keep(uint16_t ch, TimeNs t) const { return selected(ch) && t >= q_.from_receive_ns && t <= q_.to_receive_ns; }
  void load(size_t i) {
    const Chunk& c = r_->chunks()[i];
    const auto records = r_->chunk_records(c);
    Open o{{}, 0, i};
    int64_t row = static_cast<int64_t>(c.first_row);
    for_each_inner_record(records, r_->path() + ": offset " + std::to_string(c.offset) + ": Chunk record",
                          [&](uint8_t op, std::span<const uint8_t> content, const std::string& where) {
                            if (op != kMessage) return;
                            In in(content, where);
                            const MessageFields f = parse_message(in);
                            const int64_t this_row = row++;
                            if (!keep(f.channel, static_cast<TimeNs>(f.log_time))) return;
                            BagMessage m;
                            to_bag_message(f, this_row, &m);
                            o.messages.push_back(std::move(m));
                          });
    std::stable_sort(o.messages.begin(), o.messages.end(),
                     [](const BagMessage& a, const BagMessage& b) { return a.receive_ns < b.receive_ns; });
    if (!o.messages.empty()) open_.push_back(std::move(o));
  }

  const McapReader* r_;
  BagQuery q_;
  std::vector<size_t> order_;  // chunks to read, by start time
  size_t next_chunk_ = 0;
  std::vector<Open> open_;
};

RecordingReader::Cursor McapReader::read(const BagQuery& query) const {
  return Cursor(std::make_unique<Source>(this, query));
}

std::string McapReader::check_integrity() const {
  try {
    std::map<uint16_t, uint64_t> totals;
    for (const auto& m : loose_) ++totals[static_cast<uint16_t>(m.topic_id)];
    for (const Chunk& c : chunks_) {
      const std::string where = path_ + ": offset " + std::to_string(c.offset) + ": Chunk record";
      std::map<uint16_t, uint64_t> counts;
      const auto records = chunk_records(c);  // checks the CRC
      for_each_inner_record(records, where, [&](uint8_t op, std::span<const uint8_t> content, const std::string& w) {
        if (op != kMessage) return;
        In in(content, w);
        const MessageFields f = parse_message(in);
        if (static_cast<TimeNs>(f.log_time) < c.start || static_cast<TimeNs>(f.log_time) > c.end)
          in.fail("log_time " + std::to_string(f.log_time) + " is outside the chunk's message time span");
        ++counts[f.channel];
      });
      if (counts != c.counts)
        return where + ": its Message Index records count " + std::to_string(c.counts.size()) +
               " channel(s) differently from the messages it holds";
      for (const auto& [ch, n] : counts) {
        totals[ch] += n;
        if (!channels_.count(ch)) return where + ": messages on channel " + std::to_string(ch) + ", which no Channel record defines";
      }
    }
    // After the chunks: a damaged chunk is named as such rather than by the data CRC.
    if (data_end_offset_ != 0 && data_end_crc_ != 0) {
      uint32_t crc = 0;
      for (uint64_t at = 0; at < data_end_offset_; at += uint64_t{1} << 20) {
        const auto block = bytes_at(at, std::min<uint64_t>(uint64_t{1} << 20, data_end_offset_ - at));
        crc = crc32_update(crc, block);
      }
      if (crc != data_end_crc_)
        return path_ + ": offset " + std::to_string(data_end_offset_) + ": Data End record: data section CRC mismatch (it says " +
               hex32(data_end_crc_) + ", the bytes give " + hex32(crc) + ")";
    }
    if (!complete_) return {};
    if (!chunks_.empty() || !summary_.chunk_index.empty()) {
      if (summary_.chunk_index.size() != chunks_.size())
        return path_ + ": summary: " + std::to_string(summary_.chunk_index.size()) +
               " Chunk Index records, the data section holds " + std::to_string(chunks_.size()) + " chunks";
      for (size_t i = 0; i < chunks_.size(); ++i)
        if (summary_.chunk_index[i] != std::make_pair(chunks_[i].offset, chunks_[i].length))
          return path_ + ": summary: Chunk Index " + std::to_string(i) + " points at offset " +
                 std::to_string(summary_.chunk_index[i].first) + ", the chunk is at offset " +
                 std::to_string(chunks_[i].offset);
    }
    if (summary_.has_statistics) {
      if (summary_.message_count != rows_)
        return path_ + ": Statistics record: message_count " + std::to_string(summary_.message_count) +
               ", the file holds " + std::to_string(rows_);
      for (const auto& [ch, n] : summary_.channel_counts)
        if (n != (totals.count(ch) ? totals.at(ch) : 0))
          return path_ + ": Statistics record: channel " + std::to_string(ch) + " has " + std::to_string(n) +
                 " messages, the file holds " + std::to_string(totals.count(ch) ? totals.at(ch) : 0);
    }
  } catch (const BagError& e) {
    return e.what();
  }
  return {};
}

}  // namespace gust::record
