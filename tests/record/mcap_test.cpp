// MCAP recordings: the records the writer puts in the file (walked here byte by byte
// against the specification), CRCs, chunk and message indexes, zstd / lz4 / no
// compression, round trips (also bag -> MCAP -> bag), a killed writer's and a truncated
// file's complete chunks, and every kind of corrupt file giving a clear error.
#include <gtest/gtest.h>
#include <lz4frame.h>
#include <zstd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "gust/record/bag.hpp"
#include "temp_path.hpp"
#include "gust/record/mcap.hpp"

namespace gust::record {
namespace {

std::string temp_path(const std::string& name) { return testing::temp_path("mcap_test", name); }

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void write_bytes(const std::string& path, const std::vector<uint8_t>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

uint64_t le(const std::vector<uint8_t>& b, size_t at, int n) {
  uint64_t v = 0;
  for (int i = 0; i < n; ++i) v |= static_cast<uint64_t>(b.at(at + i)) << (8 * i);
  return v;
}

std::vector<uint8_t> payload(int i, size_t n = 40) {
  std::vector<uint8_t> b{0, 1, 0, 0};  // CDR little-endian encapsulation
  for (size_t k = 0; k < n; ++k) b.push_back(static_cast<uint8_t>(i * 7 + k));
  return b;
}

template <class F>
void expect_error(const std::string& path, const std::vector<std::string>& fragments, F&& f) {
  try {
    f();
    ADD_FAILURE() << "no BagError for " << path;
  } catch (const BagError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    for (const auto& fr : fragments) EXPECT_NE(what.find(fr), std::string::npos) << "'" << fr << "' not in: " << what;
  }
}

// Three topics, 300 messages over 3 s of receive time (so several chunks), imu seq gaps.
struct Written {
  uint64_t messages = 0;
  std::vector<BagMessage> all;  // in write order
};

Written write_sample(RecordingWriter& w) {
  Written out;
  const int64_t imu = w.add_topic("imu", "gust::msg::Imu", "sensor");
  const int64_t goal = w.add_topic("goal", "gust::msg::Goal", "latched");
  const int64_t clock = w.add_topic("/clock", "gust::test::NoIdl", "command");
  const auto put = [&](int64_t t, TimeNs r, TimeNs s, uint32_t seq, std::vector<uint8_t> d, bool has_seq = true) {
    w.write(t, r, s, seq, d, has_seq);
    out.all.push_back(BagMessage{0, t, r, s, seq, std::move(d)});
  };
  uint32_t seq = 0;
  for (int i = 0; i < 300; ++i) {
    const TimeNs r = kNsPerSec + i * 10 * kNsPerMs;
    seq += (i == 100) ? 4 : 1;  // 3 imu samples missing
    if (i % 3 == 0) put(goal, r, r - 5, static_cast<uint32_t>(i / 3), payload(i, 10));
    put(imu, r, r - 1000, seq, payload(i, 60 + static_cast<size_t>(i % 13)));
    if (i % 50 == 0) put(clock, r, r, 0, payload(i, 8), false);
  }
  out.messages = out.all.size();
  return out;
}

McapWriterOptions small_chunks(const std::string& compression) {
  McapWriterOptions o;
  o.compression = compression;
  o.chunk_bytes = 4096;
  return o;
}

BagWriterOptions sample_options() {
  BagWriterOptions o;
  o.vehicle = "uav7";
  o.software_version = "test-1";
  o.start_ns = 500 * kNsPerMs;
  return o;
}

std::vector<BagMessage> read_all(const RecordingReader& r, const BagQuery& q = {}) {
  std::vector<BagMessage> out;
  auto c = r.read(q);
  BagMessage m;
  while (c.next(&m)) out.push_back(m);
  return out;
}

class McapCompression : public ::testing::TestWithParam<std::string> {};

TEST_P(McapCompression, RoundTripKeepsEveryMessageTopicAndCount) {
  const std::string path = temp_path("roundtrip_" + GetParam() + ".mcap");
  Written w;
  uint64_t chunks = 0;
  {
    McapWriter writer(path, sample_options(), small_chunks(GetParam()));
    w = write_sample(writer);
    EXPECT_EQ(writer.gap_count(), 3u);
    writer.close();
    chunks = writer.chunk_count();
    EXPECT_THROW(writer.write(1, 0, 0, 0, payload(0)), BagError);
  }
  EXPECT_GT(chunks, 5u);
  const auto r = open_recording(path);
  ASSERT_EQ(r->format(), RecordingFormat::kMcap);
  EXPECT_EQ(r->check_integrity(), "");
  const BagInfo info = r->info();
  EXPECT_TRUE(info.complete);
  EXPECT_EQ(info.message_count, w.messages);
  EXPECT_EQ(r->metadata("vehicle"), "uav7");
  EXPECT_EQ(r->metadata("software_version"), "test-1");
  EXPECT_EQ(r->metadata("complete"), "1");
  EXPECT_EQ(r->metadata("gap_count"), "3");
  EXPECT_EQ(r->start_ns(), 500 * kNsPerMs);
  EXPECT_EQ(info.first_receive_ns, kNsPerSec);
  EXPECT_EQ(info.last_receive_ns, kNsPerSec + 299 * 10 * kNsPerMs);
  ASSERT_EQ(info.topics.size(), 3u);
  EXPECT_EQ(info.topics[0].name, "imu");
  EXPECT_EQ(info.topics[0].type_name, "gust::msg::Imu");
  EXPECT_EQ(info.topics[0].qos, "sensor");
  EXPECT_EQ(info.topics[0].message_count, 300u);
  EXPECT_EQ(info.topics[0].gap_count, 3u);
  EXPECT_EQ(info.topics[1].name, "goal");
  EXPECT_EQ(info.topics[1].qos, "latched");
  EXPECT_EQ(info.topics[1].message_count, 100u);
  EXPECT_EQ(info.topics[2].name, "/clock");
  EXPECT_EQ(info.topics[2].type_name, "gust::test::NoIdl");
  EXPECT_EQ(info.topics[2].qos, "command");
  EXPECT_EQ(info.topics[2].message_count, 6u);
  // Every message, in receive order (ties in write order), stamps, seq and bytes intact.
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), w.all.size());
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].topic_id, w.all[i].topic_id) << i;
    EXPECT_EQ(got[i].receive_ns, w.all[i].receive_ns) << i;
    EXPECT_EQ(got[i].source_ns, w.all[i].source_ns) << i;
    EXPECT_EQ(got[i].seq, w.all[i].seq) << i;
    EXPECT_EQ(got[i].data, w.all[i].data) << i;
    EXPECT_EQ(got[i].row_id, static_cast<int64_t>(i + 1)) << i;
  }
  // A query: one topic, a time window.
  BagQuery q;
  q.topic_ids = {2};
  q.from_receive_ns = kNsPerSec + 1000 * kNsPerMs;
  q.to_receive_ns = kNsPerSec + 1990 * kNsPerMs;
  const auto goals = read_all(*r, q);
  ASSERT_EQ(goals.size(), 33u);  // i = 102, 105, ..., 198
  for (const auto& m : goals) {
    EXPECT_EQ(m.topic_id, 2);
    EXPECT_GE(m.receive_ns, q.from_receive_ns);
    EXPECT_LE(m.receive_ns, q.to_receive_ns);
  }
}

INSTANTIATE_TEST_SUITE_P(Mcap, McapCompression, ::testing::Values("zstd", "lz4", "none"));

// The file walked record by record as the specification lays it out.
TEST(Mcap, WriterLaysOutTheSpecificationsRecords) {
  const std::string path = temp_path("layout.mcap");
  {
    McapWriter w(path, sample_options(), small_chunks("none"));
    write_sample(w);
  }
  const auto b = file_bytes(path);
  const std::vector<uint8_t> magic(kMcapMagic.begin(), kMcapMagic.end());
  ASSERT_GT(b.size(), 100u);
  EXPECT_EQ(std::vector<uint8_t>(b.begin(), b.begin() + 8), magic);
  EXPECT_EQ(std::vector<uint8_t>(b.end() - 8, b.end()), magic);
  // Footer: opcode 2, length 20, then summary_start, summary_offset_start, summary_crc.
  const size_t footer = b.size() - 8 - 29;
  ASSERT_EQ(b[footer], 0x02);
  ASSERT_EQ(le(b, footer + 1, 8), 20u);
  const uint64_t summary_start = le(b, footer + 9, 8);
  const uint64_t summary_offset_start = le(b, footer + 17, 8);
  const auto summary_crc = static_cast<uint32_t>(le(b, footer + 25, 4));
  EXPECT_EQ(summary_crc, crc32(std::span(b).subspan(summary_start, footer + 25 - summary_start)));
  // Data section: Header first, DataEnd last with the CRC of everything before it.
  ASSERT_EQ(b[8], 0x01);
  std::map<uint8_t, int> data_ops;
  std::vector<uint8_t> order;
  size_t pos = 8, data_end = 0;
  uint64_t messages_indexed = 0;
  while (pos < summary_start) {
    const uint8_t op = b[pos];
    const uint64_t len = le(b, pos + 1, 8);
    ++data_ops[op];
    if (order.empty() || order.back() != op) order.push_back(op);
    if (op == 0x06) {
      // Chunk: start, end, uncompressed_size, crc, compression "", records.
      const uint64_t usize = le(b, pos + 9 + 16, 8);
      const auto crc = static_cast<uint32_t>(le(b, pos + 9 + 24, 4));
      EXPECT_EQ(le(b, pos + 9 + 28, 4), 0u);  // compression name length: none
      EXPECT_EQ(le(b, pos + 9 + 32, 8), usize);
      EXPECT_EQ(crc, crc32(std::span(b).subspan(pos + 9 + 40, usize)));
      EXPECT_LE(le(b, pos + 9, 8), le(b, pos + 9 + 8, 8));
    }
    if (op == 0x07) messages_indexed += le(b, pos + 9 + 2, 4) / 16;
    if (op == 0x0F) {
      data_end = pos;
      EXPECT_EQ(le(b, pos + 9, 4), crc32(std::span(b).subspan(0, pos)));
    }
    pos += 9 + len;
  }
  EXPECT_EQ(pos, summary_start);
  EXPECT_EQ(data_end + 13, summary_start);  // DataEnd is the last data record
  EXPECT_EQ(data_ops[0x01], 1);
  EXPECT_EQ(data_ops[0x03], 3);             // one Schema per type
  EXPECT_EQ(data_ops[0x04], 3);             // one Channel per topic
  EXPECT_EQ(data_ops[0x05], 0);             // every message is in a chunk
  EXPECT_GT(data_ops[0x06], 5);
  EXPECT_GE(data_ops[0x0C], 2);             // the first "gust" Metadata and the final one
  EXPECT_EQ(messages_indexed, 406u);
  // Summary: records grouped by opcode, each group named by a Summary Offset record.
  std::vector<uint8_t> groups;
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> group_span;
  pos = summary_start;
  while (pos < summary_offset_start) {
    const uint8_t op = b[pos];
    if (groups.empty() || groups.back() != op) {
      groups.push_back(op);
      group_span[op].first = pos;
    }
    pos += 9 + le(b, pos + 1, 8);
    group_span[op].second = pos - group_span[op].first;
    if (op == 0x0B) {
      // Statistics: message_count, schema_count, channel_count, ... chunk_count.
      const size_t at = group_span[op].first + 9;
      EXPECT_EQ(le(b, at, 8), 406u);
      EXPECT_EQ(le(b, at + 8, 2), 3u);
      EXPECT_EQ(le(b, at + 10, 4), 3u);
      EXPECT_EQ(le(b, at + 22, 4), static_cast<uint64_t>(data_ops[0x06]));
    }
  }
  EXPECT_EQ(groups, (std::vector<uint8_t>{0x03, 0x04, 0x0B, 0x0D, 0x08}));
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> offsets;
  while (pos < footer) {
    ASSERT_EQ(b[pos], 0x0E);
    offsets[b[pos + 9]] = {le(b, pos + 10, 8), le(b, pos + 18, 8)};
    pos += 9 + le(b, pos + 1, 8);
  }
  EXPECT_EQ(offsets, group_span);
  // The Schema is the type's IDL; the Channel says cdr and carries the qos.
  const std::string text(b.begin(), b.end());
  EXPECT_NE(text.find("omgidl"), std::string::npos);
  EXPECT_NE(text.find("struct Imu"), std::string::npos);
  EXPECT_NE(text.find("cdr"), std::string::npos);
  EXPECT_NE(text.find("latched"), std::string::npos);
}

TEST(Mcap, SchemaIsTheSelfContainedIdlOfTheType) {
  const std::string imu = idl_schema_text("gust::msg::Imu");
  EXPECT_NE(imu.find("struct Imu"), std::string::npos);
  EXPECT_NE(imu.find("struct Header"), std::string::npos);  // from common.idl
  EXPECT_NE(imu.find("module gust"), std::string::npos);
  EXPECT_EQ(imu.find("#include"), std::string::npos);
  EXPECT_LT(imu.find("struct Header"), imu.find("struct Imu"));
  EXPECT_NE(idl_schema_text("gust::msg::Header").find("struct Header"), std::string::npos);
  EXPECT_EQ(idl_schema_text("gust::test::NoIdl"), "");
  EXPECT_EQ(idl_schema_text(""), "");
}

TEST(Mcap, CrcIsTheStandardCrc32) {
  const std::string s = "123456789";
  EXPECT_EQ(crc32(std::span(reinterpret_cast<const uint8_t*>(s.data()), s.size())), 0xCBF43926u);
  EXPECT_EQ(crc32({}), 0u);
}

TEST(Mcap, BagToMcapToBagLosesNothing) {
  const std::string bag = temp_path("source.db"), mcap = temp_path("converted.mcap"), back = temp_path("back.db");
  {
    BagWriter w(bag, sample_options());
    write_sample(w);
  }
  const auto src = open_recording(bag);
  ASSERT_EQ(src->format(), RecordingFormat::kGustBag);
  McapWriterOptions mo;
  mo.compression = "lz4";
  const auto r1 = convert_recording(*src, mcap, RecordingFormat::kMcap, false, &mo);
  EXPECT_EQ(r1.messages, 406u);
  const auto mid = open_recording(mcap);
  EXPECT_EQ(mid->format(), RecordingFormat::kMcap);
  EXPECT_EQ(mid->check_integrity(), "");
  const auto r2 = convert_recording(*mid, back, RecordingFormat::kGustBag);
  EXPECT_EQ(r2.messages, 406u);
  BagReader out(back);
  for (const RecordingReader* r : std::vector<const RecordingReader*>{mid.get(), &out}) {
    SCOPED_TRACE(r->path());
    const BagInfo a = src->info(), b = r->info();
    EXPECT_TRUE(b.complete);
    EXPECT_EQ(a.message_count, b.message_count);
    EXPECT_EQ(a.first_receive_ns, b.first_receive_ns);
    EXPECT_EQ(a.last_receive_ns, b.last_receive_ns);
    EXPECT_EQ(src->start_ns(), r->start_ns());
    for (const char* k : {"vehicle", "software_version", "start_ns", "end_ns", "message_count", "gap_count", "format_version"})
      EXPECT_EQ(src->metadata(k), r->metadata(k)) << k;
    ASSERT_EQ(a.topics.size(), b.topics.size());
    for (size_t i = 0; i < a.topics.size(); ++i) {
      EXPECT_EQ(a.topics[i].name, b.topics[i].name);
      EXPECT_EQ(a.topics[i].type_name, b.topics[i].type_name);
      EXPECT_EQ(a.topics[i].qos, b.topics[i].qos);
      EXPECT_EQ(a.topics[i].message_count, b.topics[i].message_count);
      EXPECT_EQ(a.topics[i].gap_count, b.topics[i].gap_count) << a.topics[i].name;
    }
    const auto ma = read_all(*src), mb = read_all(*r);
    ASSERT_EQ(ma.size(), mb.size());
    for (size_t i = 0; i < ma.size(); ++i) {
      EXPECT_EQ(src->topic_by_id(ma[i].topic_id)->name, r->topic_by_id(mb[i].topic_id)->name) << i;
      EXPECT_EQ(ma[i].receive_ns, mb[i].receive_ns) << i;
      EXPECT_EQ(ma[i].source_ns, mb[i].source_ns) << i;
      EXPECT_EQ(ma[i].seq, mb[i].seq) << i;
      EXPECT_EQ(ma[i].data, mb[i].data) << i;
    }
  }
  EXPECT_EQ(out.metadata("complete"), "1");
}

// Chunks are written as they fill: a writer killed with SIGKILL while a chunk is open
// leaves a file whose every written chunk reads back, reported incomplete.
TEST(Mcap, KilledWriterLeavesEveryCompleteChunk) {
  const std::string path = temp_path("killed.mcap");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    McapWriter w(path, sample_options(), small_chunks("zstd"));
    const int64_t imu = w.add_topic("imu", "gust::msg::Imu", "sensor");
    for (uint32_t i = 0; i < 200; ++i) {
      w.write(imu, kNsPerSec + i * kNsPerMs, 0, i * 2, payload(static_cast<int>(i), 100));  // a gap before each
      if (i == 149) w.flush();  // 150 samples written, the rest stay in the open chunk
    }
    kill(getpid(), SIGKILL);
    _exit(3);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const auto r = open_recording(path);
  const BagInfo info = r->info();
  EXPECT_FALSE(info.complete);
  EXPECT_EQ(r->metadata("complete"), "0");
  EXPECT_NE(info.incomplete_reason.find("Data End"), std::string::npos) << info.incomplete_reason;
  EXPECT_GE(info.message_count, 150u);
  EXPECT_LT(info.message_count, 200u);
  EXPECT_EQ(r->metadata("vehicle"), "uav7");
  EXPECT_EQ(r->start_ns(), 500 * kNsPerMs);
  EXPECT_GE(info.topics.at(0).gap_count, 149u);  // from the Metadata written with the flush
  const auto got = read_all(*r);
  ASSERT_EQ(got.size(), info.message_count);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].seq, 2 * i);
    EXPECT_EQ(got[i].data, payload(static_cast<int>(i), 100));
  }
  EXPECT_EQ(r->check_integrity(), "");
}

// A file cut anywhere (a kill mid-write, a full disk) reads back its complete chunks.
TEST(Mcap, TruncatedFileRecoversItsCompleteChunks) {
  const std::string path = temp_path("whole.mcap"), cut = temp_path("cut.mcap");
  {
    McapWriter w(path, sample_options(), small_chunks("zstd"));
    write_sample(w);
  }
  const McapReader whole(path);
  const auto& chunks = whole.chunks();
  ASSERT_GT(chunks.size(), 4u);
  const auto b = file_bytes(path);
  // Cut inside chunk 3: chunks 0..2 survive, with their messages.
  uint64_t before = 0;
  for (size_t i = 0; i < 3; ++i)
    for (const auto& [ch, n] : chunks[i].counts) before += n;
  for (uint64_t at : {chunks[3].offset + 5, chunks[3].offset + chunks[3].length / 2, chunks[3].offset + chunks[3].length + 3}) {
    SCOPED_TRACE(at);
    write_bytes(cut, std::vector<uint8_t>(b.begin(), b.begin() + static_cast<std::ptrdiff_t>(at)));
    const McapReader r(cut);
    const BagInfo info = r.info();
    EXPECT_FALSE(info.complete);
    EXPECT_NE(info.incomplete_reason.find("truncated"), std::string::npos) << info.incomplete_reason;
    const bool chunk3_whole = at > chunks[3].offset + chunks[3].length;
    uint64_t expected = before;
    if (chunk3_whole)
      for (const auto& [ch, n] : chunks[3].counts) expected += n;
    EXPECT_EQ(info.message_count, expected);
    EXPECT_EQ(read_all(r).size(), expected);
    EXPECT_EQ(r.topics().size(), 3u);
  }
  // Cut after the data section: everything is there, still reported incomplete.
  write_bytes(cut, std::vector<uint8_t>(b.begin(), b.end() - 40));
  const McapReader r(cut);
  EXPECT_FALSE(r.info().complete);
  EXPECT_EQ(r.info().message_count, 406u);
}

TEST(Mcap, CorruptFilesGiveAClearError) {
  const std::string good = temp_path("good.mcap"), bad = temp_path("bad.mcap");
  {
    McapWriter w(good, sample_options(), small_chunks("zstd"));
    write_sample(w);
  }
  const auto b = file_bytes(good);
  const McapReader ref(good);
  const auto& c = ref.chunks().at(1);
  const auto with = [&](const std::function<void(std::vector<uint8_t>&)>& edit) {
    auto copy = b;
    edit(copy);
    write_bytes(bad, copy);
  };
  // Not MCAP.
  write_bytes(bad, {'h', 'e', 'l', 'l', 'o', ' ', 'w', 'o', 'r', 'l', 'd'});
  expect_error(bad, {"not an MCAP file: bad magic at offset 0", "68 65 6c"}, [&] { McapReader r(bad); });
  expect_error(bad, {"bad magic"}, [&] { open_recording(bad); });  // named .mcap, not SQLite
  write_bytes(bad, {0x89, 'M', 'C'});
  expect_error(bad, {"shorter than the 8-byte magic"}, [&] { McapReader r(bad); });
  // Magic, then no Header.
  with([](auto& x) { x.resize(12); });
  expect_error(bad, {"offset 8", "truncated Header"}, [&] { McapReader r(bad); });
  with([](auto& x) { x[8] = 0x05; });
  expect_error(bad, {"offset 8", "expected the Header record"}, [&] { McapReader r(bad); });
  // Chunk CRC: a byte of the stored CRC changed; the read stops at that chunk.
  with([&](auto& x) { x[c.offset + 9 + 24] ^= 0xFF; });
  {
    const McapReader r(bad);
    const std::string where = "offset " + std::to_string(c.offset) + ": Chunk record: CRC mismatch";
    expect_error(bad, {where}, [&] { read_all(r); });
    EXPECT_NE(r.check_integrity().find(where), std::string::npos) << r.check_integrity();
    uint64_t first = 0;
    for (const auto& [ch, n] : ref.chunks()[0].counts) first += n;
    auto cursor = r.read();
    BagMessage m;
    uint64_t n = 0;
    try {
      while (cursor.next(&m)) ++n;
    } catch (const BagError&) {
    }
    EXPECT_EQ(n, first);  // what came before the bad chunk was handed out
  }
  // Compressed data damaged: zstd's frame magic gone.
  with([&](auto& x) { x[c.data_offset] ^= 0xFF; });
  expect_error(bad, {"offset " + std::to_string(c.offset) + ": Chunk record: zstd decompression failed"},
               [&] { read_all(McapReader(bad)); });
  // Unknown compression.
  with([&](auto& x) { x[c.offset + 9 + 32] = 'q'; });
  expect_error(bad, {"Chunk record: unsupported compression 'qstd'"}, [&] { read_all(McapReader(bad)); });
  // A record whose length runs past the footer (no recovery: the file claims to be whole).
  with([&](auto& x) { x[c.offset + 1 + 6] = 0x7F; });
  expect_error(bad, {"offset " + std::to_string(c.offset) + ": Chunk record: length", "runs past the Footer"},
               [&] { McapReader r(bad); });
  // Opcode 0.
  with([&](auto& x) { x[c.offset] = 0; });
  expect_error(bad, {"offset " + std::to_string(c.offset), "invalid opcode 0x00"}, [&] { McapReader r(bad); });
  // Summary CRC.
  const uint64_t summary_start = le(b, b.size() - 8 - 29 + 9, 8);
  with([&](auto& x) { x[summary_start + 12] ^= 0x01; });
  expect_error(bad, {"offset " + std::to_string(summary_start) + ": summary section: CRC mismatch"},
               [&] { McapReader r(bad); });
  // Data section CRC (a byte of a message payload in an uncompressed file).
  const std::string plain = temp_path("plain.mcap");
  {
    McapWriter w(plain, sample_options(), small_chunks("none"));
    write_sample(w);
  }
  auto p = file_bytes(plain);
  const McapReader pref(plain);
  const auto& pc = pref.chunks().at(2);
  const auto fix_chunk_crc = [&](std::vector<uint8_t>& x) {
    const uint32_t crc = crc32(std::span(x).subspan(pc.data_offset, pc.uncompressed_size));
    for (int i = 0; i < 4; ++i) x[pc.offset + 9 + 24 + i] = static_cast<uint8_t>(crc >> (8 * i));
  };
  p[pc.data_offset + 40] ^= 0x10;  // a payload byte of the chunk's first message
  write_bytes(bad, p);
  {
    const McapReader r(bad);
    EXPECT_NE(r.check_integrity().find("Chunk record: CRC mismatch"), std::string::npos) << r.check_integrity();
  }
  // With the chunk's CRC made to match, only the data section's CRC tells.
  fix_chunk_crc(p);
  write_bytes(bad, p);
  {
    const McapReader r(bad);
    EXPECT_EQ(read_all(r).size(), 406u);
    EXPECT_NE(r.check_integrity().find("Data End record: data section CRC mismatch"), std::string::npos)
        << r.check_integrity();
  }
  // A message record inside a chunk whose length overruns the chunk (CRC made to match).
  p = file_bytes(plain);
  const std::vector<uint8_t> huge{0, 0, 0, 0, 1, 0, 0, 0};
  std::copy(huge.begin(), huge.end(), p.begin() + static_cast<std::ptrdiff_t>(pc.data_offset + 1));
  fix_chunk_crc(p);
  write_bytes(bad, p);
  expect_error(bad, {"Chunk record, inner record at byte 0", "runs past the chunk's end"},
               [&] { read_all(McapReader(bad)); });
}

TEST(Mcap, FormatIsChosenByContent) {
  const std::string mcap_named_db = temp_path("really_mcap.db"), bag_named_mcap = temp_path("really_bag.mcap");
  {
    McapWriter w(mcap_named_db, sample_options(), small_chunks("lz4"));
    write_sample(w);
  }
  {
    BagWriter w(bag_named_mcap, sample_options());
    write_sample(w);
  }
  EXPECT_EQ(open_recording(mcap_named_db)->format(), RecordingFormat::kMcap);
  EXPECT_EQ(open_recording(bag_named_mcap)->format(), RecordingFormat::kGustBag);
  EXPECT_EQ(open_recording(mcap_named_db)->info().message_count, 406u);
  EXPECT_EQ(format_for_path("x.mcap"), RecordingFormat::kMcap);
  EXPECT_EQ(format_for_path("x.db"), RecordingFormat::kGustBag);
  EXPECT_EQ(format_for_path("x.gustbag"), RecordingFormat::kGustBag);
}

TEST(Mcap, WriterRefusesBadOptionsAndOverwrites) {
  const std::string path = temp_path("opts.mcap");
  McapWriterOptions o;
  o.compression = "gzip";
  expect_error("McapWriter", {"compression must be zstd, lz4 or none (got 'gzip')"},
               [&] { McapWriter w(path, sample_options(), o); });
  { McapWriter w(path, sample_options(), McapWriterOptions{}); }
  expect_error(path, {"file exists"}, [&] { McapWriter w(path, sample_options(), McapWriterOptions{}); });
  McapWriter w(path, sample_options(), McapWriterOptions{}, true);
  w.add_topic("imu", "gust::msg::Imu", "sensor");
  expect_error(path, {"topic 'imu'"}, [&] { w.add_topic("imu", "gust::msg::Imu", "sensor"); });
  expect_error(path, {"unknown topic id 9"}, [&] { w.write(9, 0, 0, 0, payload(0)); });
}

}  // namespace
// inflate_chunk allocates only what the compressed bytes can hold (fuzzing found a 64 KB file
// whose chunk claimed 67 MB: 80 MB of memory and 0.5 s per read).
TEST(Mcap, InflateChunkTrustsNoClaimBeyondTheFrame) {
  std::vector<uint8_t> records(50000);
  for (size_t i = 0; i < records.size(); ++i) records[i] = static_cast<uint8_t>((i * 7919) % 251);
  const auto error_of = [](const std::string& codec, const std::vector<uint8_t>& packed, uint64_t claim) {
    try {
      inflate_chunk(codec, packed, claim, "chunk");
      return std::string();
    } catch (const BagError& e) {
      return std::string(e.what());
    }
  };
  // zstd with the content size in its header (ZSTD_compress, as the writer does).
  std::vector<uint8_t> sized(ZSTD_compressBound(records.size()));
  sized.resize(ZSTD_compress(sized.data(), sized.size(), records.data(), records.size(), 3));
  EXPECT_EQ(inflate_chunk("zstd", sized, records.size(), "chunk"), records);
  EXPECT_NE(error_of("zstd", sized, 67119825).find("the zstd frame holds 50000 bytes, uncompressed_size says 67119825"),
            std::string::npos);
  // A streamed zstd frame (no content size): decompressed in steps, the claim checked on the way.
  std::vector<uint8_t> streamed(ZSTD_compressBound(records.size()));
  {
    ZSTD_CCtx* cc = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(cc, ZSTD_c_contentSizeFlag, 0);
    ZSTD_outBuffer out{streamed.data(), streamed.size(), 0};
    ZSTD_inBuffer in{records.data(), records.size(), 0};
    ASSERT_EQ(ZSTD_compressStream2(cc, &out, &in, ZSTD_e_end), 0u);
    streamed.resize(out.pos);
    ZSTD_freeCCtx(cc);
  }
  ASSERT_EQ(ZSTD_getFrameContentSize(streamed.data(), streamed.size()), ZSTD_CONTENTSIZE_UNKNOWN);
  EXPECT_EQ(inflate_chunk("zstd", streamed, records.size(), "chunk"), records);
  EXPECT_NE(error_of("zstd", streamed, 1u << 30).find("the records decompress to 50000 bytes"), std::string::npos);
  EXPECT_NE(error_of("zstd", streamed, 1000).find("holds more than uncompressed_size (1000 bytes)"), std::string::npos);
  // lz4 without a content size (as the writer does): at most 256:1.
  LZ4F_preferences_t prefs{};
  std::vector<uint8_t> lz(LZ4F_compressFrameBound(records.size(), &prefs));
  lz.resize(LZ4F_compressFrame(lz.data(), lz.size(), records.data(), records.size(), &prefs));
  EXPECT_EQ(inflate_chunk("lz4", lz, records.size(), "chunk"), records);
  EXPECT_NE(error_of("lz4", lz, 1u << 30).find("beyond the codec's ratio"), std::string::npos);
  EXPECT_NE(error_of("lz4", lz, 60000).find("the records decompress to 50000 bytes, uncompressed_size says 60000"),
            std::string::npos);
  // Not a frame at all, and no compression.
  EXPECT_NE(error_of("zstd", {1, 2, 3, 4, 5, 6, 7, 8}, 8).find("not zstd frames (at byte 0)"), std::string::npos);
  // Two frames in one chunk: their stated sizes add up.
  std::vector<uint8_t> two = sized;
  two.insert(two.end(), sized.begin(), sized.end());
  std::vector<uint8_t> twice = records;
  twice.insert(twice.end(), records.begin(), records.end());
  EXPECT_EQ(inflate_chunk("zstd", two, twice.size(), "chunk"), twice);
  EXPECT_NE(error_of("zstd", two, records.size()).find("frame holds 100000 bytes"), std::string::npos);
  EXPECT_EQ(inflate_chunk("", records, records.size(), "chunk"), records);
  EXPECT_NE(error_of("", records, 7).find("the records decompress to 50000 bytes, uncompressed_size says 7"),
            std::string::npos);
}

}  // namespace gust::record
