// The bag file format: round trip, ordering, gap counting, a killed writer's file, and
// every kind of bad file giving a clear error (never a crash).
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "gust/record/bag.hpp"
#include "temp_path.hpp"

namespace gust::record {
namespace {

std::string temp_path(const std::string& name) { return testing::temp_path("bag_test", name); }

std::vector<uint8_t> bytes_of(int i) { return {0, 1, 0, 0, static_cast<uint8_t>(i), static_cast<uint8_t>(i >> 8)}; }

template <class F>
void expect_bag_error(const std::string& path, const std::string& fragment, F&& f) {
  try {
    f();
    ADD_FAILURE() << "no BagError for " << path;
  } catch (const BagError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
  }
}

TEST(Bag, RoundTripKeepsOrderStampsAndCountsGaps) {
  const std::string path = temp_path("roundtrip.db");
  {
    BagWriterOptions o;
    o.batch_messages = 3;
    o.vehicle = "uav7";
    o.software_version = "test";
    o.start_ns = 1000;
    BagWriter w(path, o);
    const int64_t imu = w.add_topic("imu", "gust::msg::Imu", "sensor");
    const int64_t goal = w.add_topic("goal", "gust::msg::Goal", "latched");
    // seq 1, 2, 5, 6 on imu: 2 missing.
    w.write(imu, 2000, 1990, 1, bytes_of(1));
    w.write(goal, 2500, 2400, 0, bytes_of(2));
    w.write(imu, 3000, 2990, 2, bytes_of(3));
    w.write(imu, 3000, 2995, 5, bytes_of(4));  // same receive time: insertion order kept
    w.write(imu, 4000, 3990, 6, bytes_of(5));
    EXPECT_EQ(w.gap_count(), 2u);
    EXPECT_THROW(w.add_topic("imu", "gust::msg::Imu", "sensor"), BagError);
    EXPECT_THROW(w.write(99, 0, 0, 0, bytes_of(0)), BagError);
  }
  BagReader r(path);
  EXPECT_EQ(r.metadata("vehicle"), "uav7");
  EXPECT_EQ(r.metadata("software_version"), "test");
  EXPECT_EQ(r.start_ns(), 1000);
  const BagInfo info = r.info();
  EXPECT_TRUE(info.complete);
  EXPECT_EQ(info.message_count, 5u);
  EXPECT_EQ(info.first_receive_ns, 2000);
  EXPECT_EQ(info.last_receive_ns, 4000);
  ASSERT_EQ(info.topics.size(), 2u);
  EXPECT_EQ(info.topics[0].name, "imu");
  EXPECT_EQ(info.topics[0].message_count, 4u);
  EXPECT_EQ(info.topics[0].gap_count, 2u);
  EXPECT_EQ(info.topics[1].qos, "latched");
  auto c = r.read();
  BagMessage m;
  std::vector<int> order;
  while (c.next(&m)) order.push_back(m.data[4]);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 3, 4, 5}));
  // Topic and time filters.
  BagQuery q;
  q.topic_ids = {r.find_topic("imu")->id};
  q.from_receive_ns = 2500;
  auto c2 = r.read(q);
  ASSERT_TRUE(c2.next(&m));
  EXPECT_EQ(m.receive_ns, 3000);
  EXPECT_EQ(m.source_ns, 2990);
  EXPECT_EQ(m.seq, 2u);
  EXPECT_EQ(m.data, bytes_of(3));
  EXPECT_EQ(r.check_integrity(), "");
}

TEST(Bag, RefusesToOverwriteARecording) {
  const std::string path = temp_path("exists.db");
  { BagWriter w(path, {}); }
  expect_bag_error(path, "file exists", [&] { BagWriter w(path, {}); });
  EXPECT_NO_THROW(BagWriter(path, {}, true));
}

TEST(Bag, AKilledWriterLeavesItsCommittedBatchesReadable) {
  const std::string path = temp_path("killed.db");
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    BagWriterOptions o;
    o.batch_messages = 1000;
    auto* w = new BagWriter(path, o);  // never destroyed: the process dies mid-batch
    const int64_t t = w->add_topic("imu", "gust::msg::Imu", "sensor");
    for (int i = 0; i < 9500; ++i) w->write(t, i, i, static_cast<uint32_t>(i), bytes_of(i));
    _exit(0);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  BagReader r(path);
  const BagInfo info = r.info();
  EXPECT_FALSE(info.complete);
  EXPECT_EQ(info.message_count, 9000u) << "every committed batch, nothing of the open one";
  auto c = r.read();
  BagMessage m;
  uint64_t n = 0;
  while (c.next(&m)) ++n;
  EXPECT_EQ(n, 9000u);
}

TEST(Bag, BadFilesGiveAClearError) {
  const std::string missing = temp_path("missing.db");
  expect_bag_error(missing, "no such file", [&] { BagReader r(missing); });

  const std::string text = temp_path("text.db");
  std::ofstream(text) << "this is not a database, just some text that is long enough to look like a header\n";
  expect_bag_error(text, "", [&] { BagReader r(text); });

  const std::string other = temp_path("other.db");
  {
    sqlite3* db = nullptr;
    sqlite3_open(other.c_str(), &db);
    sqlite3_exec(db, "CREATE TABLE t(x)", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  expect_bag_error(other, "not a Gust bag: no table", [&] { BagReader r(other); });

  const std::string newer = temp_path("newer.db");
  { BagWriter w(newer, {}); }
  {
    sqlite3* db = nullptr;
    sqlite3_open(newer.c_str(), &db);
    sqlite3_exec(db, "UPDATE metadata SET value = '99' WHERE key = 'format_version'", nullptr, nullptr, nullptr);
    sqlite3_close(db);
  }
  expect_bag_error(newer, "bag format 99 is not readable by this build", [&] { BagReader r(newer); });

  // Truncated: the first part of a real bag. Either the open or the read reports it.
  const std::string full = temp_path("full.db");
  {
    BagWriterOptions o;
    o.batch_messages = 100;
    BagWriter w(full, o);
    const int64_t t = w.add_topic("imu", "gust::msg::Imu", "sensor");
    std::vector<uint8_t> big(2000, 7);
    for (int i = 0; i < 2000; ++i) w.write(t, i, i, static_cast<uint32_t>(i), big);
  }
  const auto size = std::filesystem::file_size(full);
  for (double frac : {0.05, 0.3, 0.6, 0.9}) {
    const std::string cut = temp_path("cut" + std::to_string(static_cast<int>(frac * 100)) + ".db");
    {
      std::ifstream in(full, std::ios::binary);
      std::vector<char> buf(static_cast<size_t>(static_cast<double>(size) * frac));
      in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
      std::ofstream(cut, std::ios::binary).write(buf.data(), static_cast<std::streamsize>(buf.size()));
    }
    bool reported = false;
    try {
      BagReader r(cut);
      uint64_t n = 0;
      BagMessage m;
      auto c = r.read();
      while (c.next(&m)) ++n;
      r.info();
      reported = !r.check_integrity().empty() || n < 2000;
    } catch (const BagError& e) {
      reported = std::string(e.what()).find(cut) != std::string::npos;
    }
    EXPECT_TRUE(reported) << "truncated at " << frac;
  }
}

}  // namespace
}  // namespace gust::record
