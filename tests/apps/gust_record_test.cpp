// gust_record, gust_bag and gust_replay as a user runs them, over DDS.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;
const std::string kScenarios = GUST_SOURCE_DIR "/config/scenarios/";

std::string fresh(const std::string& name) {
  const std::string p = (std::filesystem::temp_directory_path() / (std::to_string(getpid()) + "_" + name)).string();
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p + s);
  return p;
}

// {"name":"imu","type":"gust::msg::Imu","count":N,"gaps":G}: N and G of one topic.
std::pair<long, long> count_and_gaps(const std::string& json, const std::string& topic) {
  const size_t p = json.find("{\"name\":\"" + topic + "\"");
  if (p == std::string::npos) return {-1, -1};
  const size_t c = json.find("\"count\":", p), g = json.find("\"gaps\":", p);
  return {std::stol(json.substr(c + 8)), std::stol(json.substr(g + 7))};
}

// Full sensor load (forest: 400 Hz IMU, 15 Hz clouds of ~8k points, 100 Hz truth) from a
// real-time gust_sim: nothing is lost.
TEST(GustRecord, RecordsTheSimulatorsFullSensorLoadWithoutLoss) {
  const std::string bag = fresh("full_load.db");
  ChildProcess sim({GUST_SIM, "--scenario", kScenarios + "forest_wind.yaml", "--domain", "27", "--duration", "30",
                    "--log-level", "warn"},
                   "record_sim.log");
  ChildProcess rec({GUST_RECORD, "--domain", "27", "-o", bag, "--duration", "5"}, "record_rec.log");
  ASSERT_EQ(rec.wait(30.0), 0) << rec.output();
  ChildProcess info({GUST_BAG, "info", bag, "--json"}, "record_info.log");
  ASSERT_EQ(info.wait(20.0), 0) << info.output();
  const std::string json = info.output();
  EXPECT_NE(json.find("\"complete\":true"), std::string::npos) << json;
  const auto imu = count_and_gaps(json, "imu");
  EXPECT_GT(imu.first, 1700) << json;  // ~5 s at 400 Hz, less discovery time
  for (const char* t : {"imu", "rotor_speeds", "pose_measurement", "depth_points", "ground_truth"}) {
    const auto cg = count_and_gaps(json, t);
    EXPECT_GT(cg.first, 0) << t << "\n" << json;
    EXPECT_EQ(cg.second, 0) << t << " lost samples\n" << json;
  }
  // Replayed in lockstep into an in-process mapping: the same maps on every run.
  std::string digests[2];
  for (int i = 0; i < 2; ++i) {
    ChildProcess replay({GUST_REPLAY, bag, "--lockstep", "--include", "depth_points", "--run", "mapping", "-o",
                         bag + ".out" + std::to_string(i), "--overwrite", "--json", "--log-level", "warn"},
                        "record_replay" + std::to_string(i) + ".log");
    ASSERT_EQ(replay.wait(60.0), 0) << replay.output();
    const std::string out = replay.output();
    const size_t p = out.find("\"occupancy_map\":\"");
    ASSERT_NE(p, std::string::npos) << out;
    digests[i] = out.substr(p, 36);
  }
  EXPECT_EQ(digests[0], digests[1]);
  // Export works on what was recorded.
  ChildProcess csv({GUST_BAG, "export", bag, "ground_truth", "--format", "csv", "-o", bag + ".csv"}, "record_csv.log");
  ASSERT_EQ(csv.wait(20.0), 0) << csv.output();
  std::ifstream in(bag + ".csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header.rfind("receive_ns,header.stamp_ns,header.seq,header.frame_id,position.x", 0), 0u) << header;
}

TEST(GustRecord, AKilledRecorderLeavesAReadableFile) {
  const std::string bag = fresh("killed.db");
  ChildProcess sim({GUST_SIM, "--scenario", kScenarios + "hover.yaml", "--domain", "28", "--duration", "30",
                    "--log-level", "warn"},
                   "killed_sim.log");
  ChildProcess rec({GUST_RECORD, "--domain", "28", "-o", bag, "--include", "imu"}, "killed_rec.log");
  // Wait until a batch has been committed (flush every 0.5 s), then SIGKILL.
  for (int i = 0; i < 100 && rec.output().find("samples (") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  rec.kill_now();
  ChildProcess info({GUST_BAG, "info", bag, "--json"}, "killed_info.log");
  ASSERT_EQ(info.wait(20.0), 0) << info.output();
  EXPECT_NE(info.output().find("\"complete\":false"), std::string::npos) << info.output();
  EXPECT_GT(count_and_gaps(info.output(), "imu").first, 500) << info.output();
}

TEST(GustBag, BadFilesExitNonZeroNamingTheProblem) {
  const std::string text = fresh("not_a_bag.db");
  std::ofstream(text) << "hello, I am a text file and certainly not an SQLite database at all\n";
  ChildProcess a({GUST_BAG, "info", text}, "bag_bad_text.log");
  EXPECT_EQ(a.wait(20.0), 1) << a.output();
  EXPECT_NE(a.output().find(text), std::string::npos) << a.output();
  EXPECT_NE(a.output().find("not a Gust bag"), std::string::npos) << a.output();
  // A file that does not exist is a command-line error: exit 2, naming it.
  ChildProcess b({GUST_BAG, "export", text + ".missing", "imu"}, "bag_bad_missing.log");
  EXPECT_EQ(b.wait(20.0), 2) << b.output();
  EXPECT_NE(b.output().find("File does not exist: " + text + ".missing"), std::string::npos) << b.output();
  ChildProcess c({GUST_REPLAY, text}, "bag_bad_replay.log");
  EXPECT_EQ(c.wait(20.0), 1) << c.output();
  EXPECT_NE(c.output().find("not a Gust bag"), std::string::npos) << c.output();
}

// gust_replay over DDS re-publishes a recording to another process (domain 29).
TEST(GustReplay, RepublishesARecordingOverDds) {
  const std::string bag = fresh("replay_src.db");
  // A recording made over DDS of a short real-time run.
  ChildProcess sim({GUST_SIM, "--scenario", kScenarios + "hover.yaml", "--domain", "29", "--duration", "30",
                    "--log-level", "warn"},
                   "replay_sim.log");
  ChildProcess rec({GUST_RECORD, "--domain", "29", "-o", bag, "--duration", "2", "--include", "pose_measurement"},
                   "replay_rec.log");
  ASSERT_EQ(rec.wait(30.0), 0) << rec.output();
  sim.stop();
  ChildProcess echo({GUST_TOPIC, "--domain", "29", "echo", "pose_replayed", "--count", "3", "--timeout", "30"},
                    "replay_echo.log");
  ChildProcess replay({GUST_REPLAY, bag, "--domain", "29", "--remap", "pose_measurement:=pose_replayed", "--loop",
                       "--wait", "1"},
                      "replay_replay.log");
  ASSERT_EQ(echo.wait(40.0), 0) << echo.output() << "\n--- replay:\n" << replay.output();
  EXPECT_NE(echo.output().find("position:"), std::string::npos) << echo.output();
}

}  // namespace
