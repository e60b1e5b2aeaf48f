// Record a lockstep run, replay its sensor topics into the same components and get the
// same outputs, bit for bit; replay timing, remapping, looping and bad samples.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "gust/core/lockstep_bus.hpp"
#include "gust/force_estimator/force_estimator_component.hpp"
#include "gust/mapping/mapping_component.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/record/recorder.hpp"
#include "gust/record/replayer.hpp"
#include "gust/sim/sim_component.hpp"
#include "imu_bag.hpp"

namespace gust::record {
namespace {

std::string temp_path(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("gust_record_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto p = dir / name;
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(p.string() + s);
  return p.string();
}

struct Sample {
  std::string topic;
  TimeNs receive_ns;
  std::vector<uint8_t> data;
  bool operator==(const Sample&) const = default;
};

std::vector<Sample> samples_of(const std::string& path, const std::string& topic) {
  BagReader r(path);
  const BagTopic* t = r.find_topic(topic);
  if (!t) return {};
  BagQuery q;
  q.topic_ids = {t->id};
  auto c = r.read(q);
  BagMessage m;
  std::vector<Sample> out;
  while (c.next(&m)) out.push_back({topic, m.receive_ns, m.data});
  return out;
}

// gust_sim + gust_mapping in lockstep for 4 s of forest flight, everything recorded.
std::string record_live_run() {
  const std::string path = temp_path("live.db");
  LockstepBus bus;
  sim::Scenario scenario = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/forest_wind.yaml");
  sim::SimComponent sim(bus, scenario, sim::SimComponentConfig{});
  mapping::MappingComponent mapping(bus, mapping::MappingComponentConfig{});
  BagWriterOptions wo;
  wo.start_ns = bus.now();
  BagWriter writer(path, wo);
  Recorder recorder(bus, writer, RecorderConfig{});
  bus.run_until(4 * kNsPerSec);
  EXPECT_FALSE(recorder.failed());
  EXPECT_GT(recorder.recorded(), 2000u);
  writer.close();
  return path;
}

// The recording's depth clouds into a fresh mapping component; its maps recorded.
std::string replay_into_mapping(const std::string& live, const std::string& name) {
  const std::string path = temp_path(name);
  BagReader reader(live);
  LockstepBus bus("uav1", reader.start_ns());
  mapping::MappingComponent mapping(bus, mapping::MappingComponentConfig{});
  ReplayOptions ro;
  ro.include = {"imu", "rotor_speeds", "pose_measurement", "depth_points"};
  Replayer replayer(bus, reader, ro);
  BagWriterOptions wo;
  wo.start_ns = bus.now();
  BagWriter writer(path, wo);
  RecorderConfig rc;
  rc.include = {"occupancy_map"};
  Recorder recorder(bus, writer, rc);
  replayer.schedule_exact(bus);
  bus.run_until(reader.info().last_receive_ns + kNsPerSec);
  EXPECT_TRUE(replayer.finished());
  EXPECT_EQ(replayer.decode_errors(), 0u);
  writer.close();
  return path;
}

TEST(RecordReplay, ReplayedSensorsGiveTheLiveRunsMapsBitForBit) {
  const std::string live = record_live_run();
  BagReader reader(live);
  const BagInfo info = reader.info();
  EXPECT_EQ(info.topics.size(), msgs::topic_catalog().size());
  for (const auto& t : info.topics) EXPECT_EQ(t.gap_count, 0u) << t.name;
  EXPECT_NEAR(static_cast<double>(reader.find_topic("imu")->message_count), 1600, 2);

  const auto live_maps = samples_of(live, "occupancy_map");
  ASSERT_GT(live_maps.size(), 20u);
  const std::string replay1 = replay_into_mapping(live, "replay1.db");
  const std::string replay2 = replay_into_mapping(live, "replay2.db");
  auto maps1 = samples_of(replay1, "occupancy_map");
  // The replay runs a second past the recording's end; compare the recorded span.
  std::erase_if(maps1, [](const Sample& s) { return s.receive_ns > 4 * kNsPerSec; });
  EXPECT_EQ(maps1.size(), live_maps.size());
  EXPECT_TRUE(maps1 == live_maps) << "same maps at the same bus times";
  auto maps2 = samples_of(replay2, "occupancy_map");
  std::erase_if(maps2, [](const Sample& s) { return s.receive_ns > 4 * kNsPerSec; });
  EXPECT_TRUE(maps2 == maps1) << "and on every run";
}

// The regression case: record sim + force estimator live, replay only the sensor
// topics into a fresh estimator, and get the live run's forces exactly.
force_estimator::ForceEstimatorComponentConfig estimator_config(const sim::Scenario& s) {
  force_estimator::ForceEstimatorComponentConfig c;
  c.estimator.mass_kg = s.vehicle.mass_kg;
  c.estimator.thrust_coefficient = s.vehicle.thrust_coefficient;
  c.estimator.drag_coefficient = s.vehicle.drag_coefficient;
  c.estimator.max_solve_time_s = 10.0;  // iteration cap only: wall time would break identity
  return c;
}

TEST(RecordReplay, ReplayedSensorsGiveTheLiveRunsForcesExactly) {
  sim::Scenario scenario = sim::load_scenario_file(GUST_SOURCE_DIR "/config/scenarios/payload.yaml");
  scenario.sensors.depth.enabled = false;
  const std::string live = temp_path("live_force.db");
  {
    LockstepBus bus;
    sim::SimComponent sim(bus, scenario, sim::SimComponentConfig{});
    force_estimator::ForceEstimatorComponent fe(bus, estimator_config(scenario));
    BagWriterOptions wo;
    wo.start_ns = bus.now();
    BagWriter writer(live, wo);
    RecorderConfig rc;
    rc.include = {"imu", "rotor_speeds", "pose_measurement", "external_force"};
    Recorder recorder(bus, writer, rc);
    bus.run_until(4 * kNsPerSec);
  }
  const auto live_forces = samples_of(live, "external_force");
  ASSERT_GT(live_forces.size(), 60u);  // 20 Hz keyframes
  const std::string replayed = temp_path("replayed_force.db");
  {
    BagReader reader(live);
    LockstepBus bus("uav1", reader.start_ns());
    force_estimator::ForceEstimatorComponent fe(bus, estimator_config(scenario));
    ReplayOptions ro;
    ro.include = {"imu", "rotor_speeds", "pose_measurement"};
    Replayer replayer(bus, reader, ro);
    BagWriterOptions wo;
    wo.start_ns = bus.now();
    BagWriter writer(replayed, wo);
    RecorderConfig rc;
    rc.include = {"external_force"};
    Recorder recorder(bus, writer, rc);
    replayer.schedule_exact(bus);
    bus.run_until(4 * kNsPerSec);
  }
  const auto forces = samples_of(replayed, "external_force");
  ASSERT_EQ(forces.size(), live_forces.size());
  // Every field identical except solve_ms, which is the wall time the solve took.
  const auto decode = [](const Sample& s) {
    msg::ExternalForce f;
    EXPECT_TRUE(msgs::deserialize_cdr(message_type<msg::ExternalForce>(), s.data, &f));
    f.solve_ms(0.0);
    return f;
  };
  for (size_t i = 0; i < forces.size(); ++i) {
    EXPECT_EQ(forces[i].receive_ns, live_forces[i].receive_ns) << i;
    EXPECT_TRUE(decode(forces[i]) == decode(live_forces[i])) << "keyframe " << i;
  }
  // And they are forces: the payload's -1.65 m/s^2 on z at the end.
  EXPECT_NEAR(decode(forces.back()).force().z(), -1.65, 0.2);
}

// A small recording of imu samples at 10 ms; the third one cut to 6 bytes if asked.
std::string imu_bag(const std::string& name, int n, bool corrupt_third = false) {
  const std::string path = temp_path(name);
  std::map<int, std::vector<uint8_t>> garbage;
  if (corrupt_third) {
    msg::Imu third;
    std::vector<uint8_t> bytes;
    EXPECT_TRUE(msgs::serialize_cdr(message_type<msg::Imu>(), &third, &bytes));
    bytes.resize(6);
    garbage[2] = bytes;
  }
  testing::write_imu_bag(path, n, garbage);
  return path;
}

TEST(Replayer, RateOffsetRemapAndLoopShapeTheTiming) {
  const std::string path = imu_bag("timing.db", 10);
  BagReader reader(path);
  LockstepBus bus("uav1", 5 * kNsPerSec);
  ReplayOptions ro;
  ro.rate = 2.0;
  ro.offset_s = 0.03;  // skip the first two samples (10, 20 ms)
  ro.remap = {{"imu", "imu_raw"}};
  ro.loop = true;
  Replayer replayer(bus, reader, ro);
  std::vector<std::pair<TimeNs, double>> got;
  bus.subscribe<msg::Imu>("imu_raw", [&](const msg::Imu& m) { got.emplace_back(bus.now(), m.linear_acceleration().x()); });
  replayer.schedule_exact(bus);
  bus.run_until(5 * kNsPerSec + 100 * kNsPerMs);
  ASSERT_GE(got.size(), 12u);
  // Sample 2 (30 ms) is at offset 0; then every 10 ms of recording is 5 ms of bus time.
  EXPECT_EQ(got[0], (std::pair<TimeNs, double>{5 * kNsPerSec, 2.0}));
  EXPECT_EQ(got[1], (std::pair<TimeNs, double>{5 * kNsPerSec + 5 * kNsPerMs, 3.0}));
  EXPECT_EQ(got[7].second, 9.0);
  // The loop starts over one millisecond (of recording) after the last sample.
  EXPECT_EQ(got[8].second, 2.0);
  EXPECT_EQ(got[8].first - got[7].first, kNsPerMs / 2);
  EXPECT_GE(replayer.loops(), 1u);
  EXPECT_EQ(replayer.topics(), (std::vector<std::string>{"imu_raw"}));
}

TEST(Replayer, CorruptSamplesAreSkippedAndCountedUnknownTypesRefused) {
  const std::string path = imu_bag("corrupt.db", 5, true);
  BagReader reader(path);
  LockstepBus bus;
  Replayer replayer(bus, reader, ReplayOptions{});
  int n = 0;
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu&) { ++n; });
  replayer.schedule_exact(bus);
  bus.run_until(kNsPerSec);
  EXPECT_EQ(n, 4);
  EXPECT_EQ(replayer.decode_errors(), 1u);
  EXPECT_TRUE(replayer.finished());
  EXPECT_TRUE(replayer.failed());
  EXPECT_EQ(replayer.error(), "");
  EXPECT_EQ(replayer.failure(), "1 sample(s) did not decode and were skipped, the first: " + path +
                                    ": row 3 (topic 'imu', receive_ns 30000000): truncated or corrupt CDR: does not "
                                    "decode as gust::msg::Imu");

  const std::string alien = temp_path("alien.db");
  {
    BagWriter w(alien, {});
    const int64_t t = w.add_topic("thing", "other::Thing", "sensor");
    w.write(t, 1, 1, 0, std::vector<uint8_t>{0, 1, 0, 0});
  }
  BagReader alien_reader(alien);
  try {
    Replayer r(bus, alien_reader, ReplayOptions{});
    ADD_FAILURE() << "unknown type accepted";
  } catch (const BagError& e) {
    EXPECT_NE(std::string(e.what()).find("topic 'thing' has type 'other::Thing', which this build does not know"),
              std::string::npos)
        << e.what();
  }
  ReplayOptions none;
  none.include = {"nothing*"};
  EXPECT_THROW(Replayer(bus, reader, none), BagError);
  ReplayOptions bad;
  bad.rate = 0;
  EXPECT_THROW(Replayer(bus, reader, bad), std::invalid_argument);
}

TEST(RecorderConfig, LoadsPatternsAndRejectsBadValues) {
  auto root = ConfigNode::load_string("include: ['imu', 'pose_*']\nexclude: ['pose_x']\nflush_period_s: 0.2\n", "<t>");
  const RecorderConfig c = RecorderConfig::load(root);
  root.finish();
  EXPECT_EQ(c.include, (std::vector<std::string>{"imu", "pose_*"}));
  EXPECT_TRUE(topic_selected("pose_measurement", c.include, c.exclude));
  EXPECT_FALSE(topic_selected("pose_x", c.include, c.exclude));
  EXPECT_FALSE(topic_selected("odometry", c.include, c.exclude));
  auto bad = ConfigNode::load_string("flush_period_s: 0\n", "<bad>");
  try {
    RecorderConfig::load(bad);
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("flush_period_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace gust::record
