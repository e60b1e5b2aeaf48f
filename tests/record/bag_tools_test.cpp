// gust_bag check and gust_replay on damaged bags, as a user runs them: every payload is
// decoded by check, each bad row is named, and a replay that meets a read error (a
// corrupt SQLite page) or an undecodable sample exits 1 naming the bag and the row,
// after replaying what it could. Real-time replay uses DDS domain 82.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>

#include "../common/child_process.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/record/bag.hpp"
#include "imu_bag.hpp"

namespace gust::record {
namespace {

using gust::testing::ChildProcess;

std::string temp_path(const std::string& name) {
  const std::string p =
      (std::filesystem::temp_directory_path() / ("gust_bag_tools_" + std::to_string(getpid()) + "_" + name)).string();
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p + s);
  return p;
}

template <class T>
std::vector<uint8_t> cdr(const T& m) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(msgs::serialize_cdr(message_type<T>(), &m, &bytes));
  return bytes;
}

// Depth clouds at 10 Hz for 17 s: a wall about 3 m ahead, the x of every point of cloud
// i a value unique to it, so its overflow pages can be found in the file.
constexpr int kClouds = 171;
constexpr int kPointsPerCloud = 1000;
float marker_of(int i) { return 3.0f + 0.001f * static_cast<float>(i); }

msg::PointCloud cloud(int i) {
  msg::PointCloud m;
  m.header(msgs::make_header(kNsPerSec + i * 100 * kNsPerMs, static_cast<uint32_t>(i), "sensor"));
  m.sensor_orientation().w(1.0);
  m.sensor_position().z(1.0);
  auto& pts = m.points();
  pts.resize(3 * kPointsPerCloud);
  for (int k = 0; k < kPointsPerCloud; ++k) {
    pts[3 * k] = marker_of(i);
    pts[3 * k + 1] = -1.0f + 0.002f * static_cast<float>(k);
    pts[3 * k + 2] = 1.0f;
  }
  return m;
}

std::string depth_bag(const std::string& name) {
  const std::string path = temp_path(name);
  BagWriterOptions wo;
  wo.start_ns = kNsPerSec;
  BagWriter w(path, wo);
  const int64_t t = w.add_topic("depth_points", message_type<msg::PointCloud>().name, "sensor");
  for (int i = 0; i < kClouds; ++i) {
    const msg::PointCloud m = cloud(i);
    w.write(t, m.header().stamp_ns(), m.header().stamp_ns(), m.header().seq(), cdr(m));
  }
  w.close();
  return path;
}

// Breaks the overflow chain of cloud `i`'s payload: the first overflow page holding its
// marker that links to another gets an impossible next-page number, so SQLite reports
// "database disk image is malformed" when (and only when) that row's data is read.
bool corrupt_overflow_page_of(const std::string& path, int i) {
  std::vector<uint8_t> file;
  {
    std::ifstream in(path, std::ios::binary);
    file.assign(std::istreambuf_iterator<char>(in), {});
  }
  if (file.size() < 100) return false;
  size_t page = (static_cast<size_t>(file[16]) << 8) | file[17];
  if (page == 1) page = 65536;
  const float marker = marker_of(i);
  const auto is_marker = [&](size_t at) { return std::memcmp(&file[at], &marker, 4) == 0; };
  for (size_t at = 0; at + 28 <= file.size(); ++at) {
    // x of three points in a row (every 12 bytes): the cloud's own data.
    if (!is_marker(at) || !is_marker(at + 12) || !is_marker(at + 24)) continue;
    const size_t p0 = at - at % page;
    if (p0 == 0 || at < p0 + 4) continue;
    const uint32_t next = (uint32_t{file[p0]} << 24) | (uint32_t{file[p0 + 1]} << 16) | (uint32_t{file[p0 + 2]} << 8) |
                          uint32_t{file[p0 + 3]};
    const uint32_t pages = static_cast<uint32_t>(file.size() / page);
    if (next < 2 || next > pages) continue;  // a b-tree page, or the chain's last page
    file[p0] = 0x7f;
    file[p0 + 1] = file[p0 + 2] = file[p0 + 3] = 0xff;
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(file.data()),
                                                                   static_cast<std::streamsize>(file.size()));
    return true;
  }
  return false;
}

std::string imu_bag(const std::string& name, int n, const std::map<int, std::vector<uint8_t>>& garbage) {
  const std::string path = temp_path(name);
  testing::write_imu_bag(path, n, garbage);
  return path;
}

// Garbage of three kinds: random bytes, a PoseMeasurement's bytes (another type, longer
// than an Imu: its start decodes as one), a cut-off Imu.
std::map<int, std::vector<uint8_t>> three_garbage_rows() {
  std::vector<uint8_t> random(120);
  for (size_t k = 0; k < random.size(); ++k) random[k] = static_cast<uint8_t>((k * 73 + 11) % 251);
  msg::PoseMeasurement g;
  g.position().x(1.0);
  msg::Imu imu;
  std::vector<uint8_t> cut = cdr(imu);
  cut.resize(cut.size() / 2);
  return {{3, random}, {5, cdr(g)}, {8, cut}};
}

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

TEST(GustBagCheck, EveryUndecodablePayloadIsReportedAndFails) {
  const std::string path = imu_bag("garbage.db", 12, three_garbage_rows());
  ChildProcess check({GUST_BAG, "check", path}, temp_path("check_garbage.log"));
  EXPECT_EQ(check.wait(30.0), 1) << check.output();
  const std::string out = check.output();
  EXPECT_EQ(count_of(out, path + ": row "), 3) << out;
  // Row ids are 1-based; index is the sample's position in its topic.
  EXPECT_NE(out.find(path + ": row 4: topic 'imu' (gust::msg::Imu) sample 3, receive_ns 40000000 (0.040 s): "),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(path + ": row 6: topic 'imu' (gust::msg::Imu) sample 5, receive_ns 60000000 (0.060 s): 100 bytes, "
                            "but the gust::msg::Imu they decode to is 76 bytes (trailing data: garbage or another type)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(path + ": row 9: topic 'imu' (gust::msg::Imu) sample 8, receive_ns 90000000 (0.090 s): "
                            "truncated or corrupt CDR: does not decode as gust::msg::Imu"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find(path + ": FAILED: 3 of 12 rows read do not decode"), std::string::npos) << out;

  const std::string good = imu_bag("good.db", 12, {});
  ChildProcess ok({GUST_BAG, "check", good}, temp_path("check_good.log"));
  EXPECT_EQ(ok.wait(30.0), 0) << ok.output();
  EXPECT_NE(ok.output().find(good + ": ok (12 messages, every payload decodes)"), std::string::npos) << ok.output();
}

TEST(GustBagCheck, ACorruptPageIsReportedAndFails) {
  const std::string path = depth_bag("check_corrupt.db");
  ASSERT_TRUE(corrupt_overflow_page_of(path, 100));
  ChildProcess check({GUST_BAG, "check", path}, temp_path("check_corrupt.log"));
  EXPECT_EQ(check.wait(60.0), 1) << check.output();
  EXPECT_NE(check.output().find("FAILED"), std::string::npos) << check.output();
}

TEST(GustReplay, LockstepExitsOneAtACorruptPageKeepingWhatWasReplayed) {
  const std::string path = depth_bag("lockstep_corrupt.db");
  ASSERT_TRUE(corrupt_overflow_page_of(path, 100));
  const std::string out = temp_path("lockstep_out.db");
  ChildProcess replay({GUST_REPLAY, path, "--lockstep", "--run", "mapping", "-o", out, "--json"},
                      temp_path("lockstep_corrupt.log"));
  ASSERT_EQ(replay.wait(120.0), 1) << replay.output();
  const std::string log = replay.output();
  // The bag, the row before the damage, SQLite's reason.
  EXPECT_NE(log.find(path + ": corrupt data after row 100 (100 rows read;"), std::string::npos) << log;
  EXPECT_NE(log.find("malformed"), std::string::npos) << log;
  EXPECT_NE(log.find("replay: FAILED"), std::string::npos) << log;
  // The 100 clouds before it were replayed, and the outputs they produced were kept.
  EXPECT_NE(log.find("{\"published\":100,\"decode_errors\":0,\"read_error\":true"), std::string::npos) << log;
  BagReader outputs(out);
  EXPECT_EQ(outputs.metadata("complete"), "1");
  const BagTopic* map = outputs.find_topic("occupancy_map");
  ASSERT_NE(map, nullptr);
  EXPECT_GT(outputs.info().message_count, 0u);
}

TEST(GustReplay, UndecodableSamplesAreSkippedNamedAndExitOne) {
  const std::string path = imu_bag("replay_garbage.db", 12, three_garbage_rows());
  // Lockstep: the 9 good samples are replayed, the 3 bad ones named (the first in full).
  ChildProcess lockstep({GUST_REPLAY, path, "--lockstep", "--run", "mapping", "--json"},
                        temp_path("replay_garbage_lockstep.log"));
  ASSERT_EQ(lockstep.wait(60.0), 1) << lockstep.output();
  EXPECT_NE(lockstep.output().find("{\"published\":9,\"decode_errors\":3,"), std::string::npos) << lockstep.output();
  EXPECT_NE(lockstep.output().find("3 sample(s) did not decode and were skipped, the first: " + path +
                                   ": row 4 (topic 'imu', receive_ns 40000000): "),
            std::string::npos)
      << lockstep.output();
  // Real time over DDS: the same.
  ChildProcess realtime({GUST_REPLAY, path, "--domain", "82", "--wait", "0", "--rate", "4", "--json"},
                        temp_path("replay_garbage_realtime.log"));
  ASSERT_EQ(realtime.wait(60.0), 1) << realtime.output();
  EXPECT_NE(realtime.output().find("{\"published\":9,\"decode_errors\":3,"), std::string::npos) << realtime.output();
  EXPECT_NE(realtime.output().find(path + ": row 4 (topic 'imu'"), std::string::npos) << realtime.output();
}

TEST(GustReplay, RealTimeExitsOneAtACorruptPage) {
  const std::string path = depth_bag("realtime_corrupt.db");
  ASSERT_TRUE(corrupt_overflow_page_of(path, 100));
  ChildProcess replay({GUST_REPLAY, path, "--domain", "82", "--wait", "0", "--rate", "20", "--json"},
                      temp_path("realtime_corrupt.log"));
  ASSERT_EQ(replay.wait(60.0), 1) << replay.output();
  EXPECT_NE(replay.output().find(path + ": corrupt data after row 100"), std::string::npos) << replay.output();
  EXPECT_NE(replay.output().find("{\"published\":100,"), std::string::npos) << replay.output();
}

}  // namespace
}  // namespace gust::record
