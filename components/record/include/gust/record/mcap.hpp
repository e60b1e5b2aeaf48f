// MCAP recordings (https://mcap.dev/spec, major version 0): what Foxglove and the other
// MCAP tools open. Plain storage, no DDS; the same interfaces as the SQLite bag
// (gust/record/recording.hpp).
//
// What McapWriter writes:
//   magic, Header (profile "", library "gust <version>"),
//   data section:  per type a Schema (encoding "omgidl", name = the DDS type name, data =
//                  the self-contained IDL text of the project's idl/ file defining it),
//                  per topic a Channel (topic = the recorded name, message encoding "cdr",
//                  metadata {"qos": "sensor"|"latched"|"command"}), both written when the
//                  topic is added; Chunks of Message records (channel id, sequence = the
//                  header seq, log_time = receive_ns, publish_time = source_ns, data = CDR
//                  with encapsulation), compressed with zstd or lz4 (or none), each followed
//                  by its Message Index records; "gust" Metadata records (vehicle,
//                  software_version, format_version, start_ns, gap counts ("gaps:<topic>"),
//                  complete "0"; a new one whenever a gap count changed when a chunk is
//                  written, the final one at close() with end_ns, message_count and
//                  complete "1"); DataEnd with the CRC32 of the data section.
//   summary:       Schemas, Channels, Statistics, Metadata Index, Chunk Indexes, grouped,
//                  then the Summary Offset records, and the Footer with the summary CRC.
// Each chunk also carries the CRC32 of its uncompressed records.
// Kill guarantee: a chunk is written (one write() with its indexes) when its records reach
// chunk_bytes, when it spans chunk_period of receive time, and on flush() (the recorder
// calls it every flush_period_s). A killed writer leaves a valid prefix: McapReader
// recovers every complete chunk of a file without summary or footer and reports it
// incomplete (what was in the open chunk is lost, as with the bag's open batch).
//
// McapReader: checks the magic and Header, scans the data section (chunk headers and
// indexes, without decompressing), reads the summary when the file has a Footer (its CRC
// is checked), and decompresses a chunk only when its messages are read (its CRC checked).
// Files from other writers read too: chunked or not, compressed or not, schemas and
// channels in or out of chunks. Every failure is a BagError naming the file, the byte
// offset, the record and what failed ("f.mcap: offset 1234: Chunk record: CRC mismatch
// ..."), never a crash.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <map>
#include <span>
#include <string>
#include <vector>

#include "gust/record/recording.hpp"

namespace gust::record {

inline constexpr std::array<uint8_t, 8> kMcapMagic{0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};

// CRC-32 (ISO-HDLC, as zlib): the checksum MCAP uses. `crc` continues a running value.
uint32_t crc32_update(uint32_t crc, std::span<const uint8_t> data);
inline uint32_t crc32(std::span<const uint8_t> data) { return crc32_update(0, data); }

// The self-contained OMG IDL text defining `type_name` ("gust::msg::Imu"): common.idl,
// then the idl/ file that defines the type (its #include lines dropped). Embedded at build
// time from idl/. "" when no project IDL file defines it.
std::string idl_schema_text(const std::string& type_name);

struct McapWriterOptions {
  std::string compression = "zstd";   // "zstd" | "lz4" | "none"
  size_t chunk_bytes = 1 << 20;       // uncompressed records per chunk, > 0
  TimeNs chunk_period = kNsPerSec;    // a chunk spans at most this much receive time, > 0
  std::string library = "gust";       // Header.library
  // Empty when valid, else the field and the rule.
  std::string validate() const;
};

class McapWriter : public RecordingWriter {
 public:
  // Creates `path` (refuses to overwrite unless `overwrite`) and writes magic, Header and
  // the first "gust" Metadata. Throws BagError.
  McapWriter(const std::string& path, const BagWriterOptions& options, const McapWriterOptions& mcap,
             bool overwrite = false);
  ~McapWriter() override;  // close()s

  // Writes the Schema (first topic of the type) and the Channel at once. Up to 65535 topics.
  int64_t add_topic(const std::string& name, const std::string& type_name, const std::string& qos) override;
  void write(int64_t topic_id, TimeNs receive_ns, TimeNs source_ns, uint32_t seq, std::span<const uint8_t> data,
             bool has_seq = true) override;
  // Writes the open chunk (if any) and, when a gap count changed, a "gust" Metadata record.
  void flush() override;
  // The open chunk, the final Metadata, DataEnd, summary, Footer. Idempotent.
  void close() override;

  uint64_t chunk_count() const { return chunks_.size(); }

 private:
  struct ChunkIndexEntry {
    TimeNs start = 0, end = 0;
    uint64_t offset = 0, length = 0;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length = 0;
    uint64_t compressed_size = 0, uncompressed_size = 0;
  };
  struct Channel {
    uint16_t schema_id = 0;
    std::string topic, qos;
  };
  void write_chunk();
  void write_metadata(bool complete);
  // Appends to the file (data section bytes also go into the running data CRC).
  void append(const std::vector<uint8_t>& bytes, bool data_section);

  McapWriterOptions mcap_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;     // bytes written so far
  uint32_t data_crc_ = 0;   // over the data section so far
  std::map<std::string, uint16_t> schema_ids_;  // type name -> id
  std::vector<std::vector<uint8_t>> schema_records_;   // serialized, for the summary
  std::vector<std::vector<uint8_t>> channel_records_;
  std::map<uint16_t, Channel> channels_;
  // The open chunk.
  std::vector<uint8_t> chunk_;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (log_time, offset)
  TimeNs chunk_start_ = 0, chunk_end_ = 0;
  std::vector<ChunkIndexEntry> chunks_;
  std::vector<std::pair<uint64_t, uint64_t>> metadata_records_;  // (offset, length)
  std::map<int64_t, uint64_t> gaps_written_;  // gap counts in the last Metadata record
  std::map<uint16_t, uint64_t> channel_counts_;
};

// Decompresses one chunk's records ("" = none, "zstd", "lz4") to exactly uncompressed_size
// bytes, allocating no more than the compressed bytes can hold: frames that state their
// size must state uncompressed_size, a size allocated up front may not exceed the codec's
// largest ratio (lz4 256:1, zstd 32768:1), and zstd frames that state no size are streamed.
// Throws BagError prefixed by `where`.
std::vector<uint8_t> inflate_chunk(const std::string& compression, std::vector<uint8_t> packed,
                                   uint64_t uncompressed_size, const std::string& where);

class McapReader : public RecordingReader {
 public:
  // Opens and indexes the file. Throws BagError on a file that is not MCAP or is corrupt
  // in what opening reads (magic, Header, record framing, Footer, summary CRC, ...). A
  // file that ends early (a killed writer) opens: info().complete is false and
  // info().incomplete_reason says where the data ends.
  explicit McapReader(const std::string& path);
  ~McapReader() override;

  RecordingFormat format() const override { return RecordingFormat::kMcap; }
  BagInfo info() const override;
  // Receive (log_time) order, ties in file order; a chunk is decompressed and its CRC
  // checked when reached (a BagError names the chunk's offset and what failed).
  Cursor read(const BagQuery& query = {}) const override;
  // Every chunk decompressed with its CRC, the message indexes, the DataEnd CRC, the
  // summary's chunk indexes and statistics against what the data section holds.
  std::string check_integrity() const override;

  bool complete() const { return complete_; }
  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }

  // One Chunk record of the data section (public for the cursor).
  struct Chunk {
    uint64_t offset = 0;          // of the record
    uint64_t length = 0;          // of the record, opcode and length included
    TimeNs start = 0, end = 0;    // message log_time span
    uint64_t uncompressed_size = 0;
    uint32_t crc = 0;
    std::string compression;
    uint64_t data_offset = 0;     // of the compressed records in the file
    uint64_t compressed_size = 0;
    uint64_t first_row = 0;       // row id of its first message
    std::map<uint16_t, uint64_t> counts;  // messages per channel
    bool indexed = false;         // Message Index records followed it
  };
  // Decompresses and CRC-checks a chunk's records. Throws BagError.
  std::vector<uint8_t> chunk_records(const Chunk& c) const;
  const std::vector<Chunk>& chunks() const { return chunks_; }
  // Messages written outside chunks (other writers), in file order.
  const std::vector<BagMessage>& loose_messages() const { return loose_; }

 private:
  class Source;
  struct Record {
    uint8_t op = 0;
    uint64_t offset = 0;   // of the opcode
    uint64_t length = 0;   // of the content
  };
  void read_at(uint64_t offset, void* out, size_t n) const;
  std::vector<uint8_t> bytes_at(uint64_t offset, uint64_t n) const;
  void scan_data_section();
  void read_summary(uint64_t summary_start, uint64_t footer_offset);
  void add_schema_or_channel(uint8_t op, std::span<const uint8_t> content, uint64_t offset, const char* where);
  void count_chunk_messages(Chunk& c);
  void finish_topics();

  std::FILE* file_ = nullptr;
  uint64_t size_ = 0;
  bool complete_ = false;
  std::string incomplete_reason_;
  std::string profile_, library_;
  uint64_t data_end_offset_ = 0;   // of the DataEnd record (0 = none)
  uint32_t data_end_crc_ = 0;
  struct SchemaInfo {
    std::string name, encoding;
  };
  std::map<uint16_t, SchemaInfo> schemas_;
  struct ChannelInfo {
    uint16_t schema_id = 0;
    std::string topic, encoding;
    std::map<std::string, std::string> metadata;
  };
  std::map<uint16_t, ChannelInfo> channels_;
  std::vector<Chunk> chunks_;
  std::vector<BagMessage> loose_;
  uint64_t rows_ = 0;  // messages found
  // Summary (complete files).
  struct Summary {
    bool has_statistics = false;
    uint64_t message_count = 0;
    uint32_t chunk_count = 0;
    TimeNs start = 0, end = 0;
    std::map<uint16_t, uint64_t> channel_counts;
    std::vector<std::pair<uint64_t, uint64_t>> chunk_index;  // (chunk offset, chunk length)
  } summary_;
};

}  // namespace gust::record
