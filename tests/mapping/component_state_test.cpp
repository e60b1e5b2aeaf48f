// MappingComponent's state_file on a LockstepBus: a restarted component continues the
// previous one's map (published at once, revision above the old one); an old, future or
// corrupt file is not restored; a failed write is counted, never thrown.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>

#include "gust/core/config.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/mapping/mapping_component.hpp"
#include "gust/mapping/occupancy_view.hpp"
#include "gust/mapping/synthetic_depth.hpp"

namespace gust::mapping {
namespace {

namespace fs = std::filesystem;

// A directory of its own for each test, removed afterwards.
class MappingStateFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("gust_mapping_state_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
            "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file() const { return (dir_ / "mapping.state").string(); }
  MappingComponentConfig config() const {
    MappingComponentConfig c;
    c.state_file = file();
    return c;
  }
  fs::path dir_;
};

// A wall 3 m ahead of a sensor at the origin looking along +x.
const synthetic::Box kWall{{3.05, -4.0, -2.0}, {3.25, 4.0, 2.0}};

msg::PointCloud wall_cloud(TimeNs stamp, const Eigen::Vector3d& sensor = Eigen::Vector3d::Zero()) {
  synthetic::DepthCamera cam;
  cam.width = 80;
  cam.height = 60;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = sensor;
  const auto pts = synthetic::render({kWall}, cam, pose);
  msg::PointCloud c;
  c.header(msgs::make_header(stamp, 0, "sensor"));
  c.sensor_position(msgs::to_msg(sensor));
  c.sensor_orientation(msgs::to_msg(Eigen::Quaterniond::Identity()));
  c.width(static_cast<uint32_t>(cam.width));
  c.height(static_cast<uint32_t>(cam.height));
  std::vector<float> raw;
  for (const auto& p : pts) raw.insert(raw.end(), {p.x(), p.y(), p.z()});
  c.points(raw);
  return c;
}

// Maps published on a bus, the last one kept.
struct MapProbe {
  explicit MapProbe(Bus& bus) {
    bus.subscribe<msg::OccupancyMap>("occupancy_map", [this](const msg::OccupancyMap& m) {
      ++count;
      last = m;
    });
  }
  // Occupancy of the last map (decoded as the frontend and corridor do).
  std::optional<OccupancyView> view() const {
    if (!last) return std::nullopt;
    return OccupancyView::parse(last->octomap_binary(), last->resolution(), msgs::to_eigen(last->min_bound()),
                                msgs::to_eigen(last->max_bound()));
  }
  int count = 0;
  std::optional<msg::OccupancyMap> last;
};

// n wall clouds at 15 Hz into depth_points, the bus running meanwhile.
void feed_wall(LockstepBus& bus, int n) {
  auto pub = bus.advertise<msg::PointCloud>("depth_points");
  for (int i = 0; i < n; ++i) {
    pub.publish(wall_cloud(bus.now()));
    bus.run_for(from_hz(15.0));
  }
}

// Component A maps the wall for 3 s at 15 Hz on a bus starting at `start`; returns its
// last published revision. The state file is written meanwhile.
uint64_t map_the_wall(const MappingComponentConfig& config, TimeNs start, TimeNs* end) {
  LockstepBus bus("uav1", start);
  MapProbe probe(bus);
  MappingComponent a(bus, config);
  EXPECT_FALSE(a.restored_state());
  feed_wall(bus, 45);
  EXPECT_GE(a.state_writes(), 2u);
  EXPECT_EQ(a.state_write_failures(), 0u);
  EXPECT_GT(probe.count, 0);
  *end = bus.now();
  return probe.last ? probe.last->revision() : 0;
}

TEST_F(MappingStateFile, RestartedComponentPublishesThePreviousMapAtOnceWithAHigherRevision) {
  TimeNs end = 0;
  const uint64_t a_revision = map_the_wall(config(), 100 * kNsPerSec, &end);
  ASSERT_TRUE(fs::exists(file()));
  EXPECT_FALSE(fs::exists(file() + ".tmp"));

  // B starts 0.5 s after A died, same state file: A's wall is in its first map.
  LockstepBus bus("uav1", end + kNsPerSec / 2);
  MapProbe probe(bus);
  MappingComponent b(bus, config());
  EXPECT_TRUE(b.restored_state()) << b.state_not_restored_reason();
  EXPECT_EQ(b.state_not_restored_reason(), "");
  bus.run_for(0);
  ASSERT_EQ(probe.count, 1);  // without a single cloud
  EXPECT_GT(probe.last->revision(), a_revision);
  const auto view = probe.view();
  ASSERT_TRUE(view);
  int occupied = 0;
  for (double y = -1.05; y <= 1.06; y += 0.1)
    for (double z = -0.75; z <= 0.76; z += 0.1) occupied += view->state({3.05, y, z}) == VoxelState::kOccupied;
  EXPECT_EQ(occupied, 22 * 16);
  EXPECT_EQ(view->state({1.55, 0.05, 0.05}), VoxelState::kFree);

  // Its revisions keep increasing once it maps more (the wall seen from 3 m to the left).
  auto pub = bus.advertise<msg::PointCloud>("depth_points");
  const uint64_t first = probe.last->revision();
  pub.publish(wall_cloud(bus.now(), {0.0, 3.0, 0.0}));
  bus.run_for(from_sec(0.2));
  EXPECT_GT(probe.last->revision(), first);
}

TEST_F(MappingStateFile, OldFutureOrCorruptFilesAreNotRestored) {
  TimeNs end = 0;
  map_the_wall(config(), 100 * kNsPerSec, &end);
  {
    // 10 s later: older than state_max_age_s (5 s).
    LockstepBus bus("uav1", end + 10 * kNsPerSec);
    MapProbe probe(bus);
    MappingComponent c(bus, config());
    EXPECT_FALSE(c.restored_state());
    EXPECT_NE(c.state_not_restored_reason().find("too old: its last scan is 10."), std::string::npos)
        << c.state_not_restored_reason();
    bus.run_for(from_sec(2.0));
    EXPECT_EQ(probe.count, 0);  // nothing mapped, nothing published
    EXPECT_EQ(c.builder().revision(), 0u);
  }
  {
    // A bus clock before the file's stamp (e.g. a new simulation from t = 0).
    LockstepBus bus("uav1", 0);
    MappingComponent c(bus, config());
    EXPECT_FALSE(c.restored_state());
    EXPECT_NE(c.state_not_restored_reason().find("in the future"), std::string::npos)
        << c.state_not_restored_reason();
  }
  {
    // Another resolution.
    MappingComponentConfig coarse = config();
    coarse.map.resolution = 0.2;
    coarse.map.prune_margin = 1.0;
    LockstepBus bus("uav1", end);
    MappingComponent c(bus, coarse);
    EXPECT_FALSE(c.restored_state());
    EXPECT_EQ(c.state_not_restored_reason(), "resolution 0.1 m, this map's is 0.2 m");
  }
  {
    // Truncated by hand.
    fs::resize_file(file(), fs::file_size(file()) / 2);
    LockstepBus bus("uav1", end);
    MappingComponent c(bus, config());
    EXPECT_FALSE(c.restored_state());
    EXPECT_NE(c.state_not_restored_reason().find("truncated"), std::string::npos) << c.state_not_restored_reason();
  }
  {
    fs::remove(file());
    LockstepBus bus("uav1", end);
    MappingComponent c(bus, config());
    EXPECT_FALSE(c.restored_state());
    EXPECT_EQ(c.state_not_restored_reason(), "no such file");
  }
}

TEST_F(MappingStateFile, FailedWritesAreCountedAndMappingGoesOn) {
  MappingComponentConfig c = config();
  c.state_file = (dir_ / "missing_dir" / "mapping.state").string();
  LockstepBus bus("uav1", kNsPerSec);
  MapProbe probe(bus);
  MappingComponent a(bus, c);
  feed_wall(bus, 30);
  EXPECT_GE(a.state_write_failures(), 1u);
  EXPECT_EQ(a.state_writes(), 0u);
  EXPECT_GT(probe.count, 0);
  EXPECT_EQ(a.builder().state({3.05, 0.0, 0.0}), VoxelState::kOccupied);
}

TEST(MappingComponentConfig, StateKeysLoadValidateAndDefaultOff) {
  const auto shipped = MappingComponentConfig::load(ConfigNode::load_file(GUST_SOURCE_DIR "/config/mapping.yaml"));
  EXPECT_EQ(shipped.state_file, "");
  EXPECT_DOUBLE_EQ(shipped.state_period_s, 1.0);
  EXPECT_DOUBLE_EQ(shipped.state_max_age_s, 5.0);

  const auto c = MappingComponentConfig::load(
      ConfigNode::load_string("state_file: /tmp/x.state\nstate_period_s: 0.5\nstate_max_age_s: 2\n", "t.yaml"));
  EXPECT_EQ(c.state_file, "/tmp/x.state");
  EXPECT_DOUBLE_EQ(c.state_period_s, 0.5);
  EXPECT_DOUBLE_EQ(c.state_max_age_s, 2.0);

  auto error_of = [](const std::string& yaml) {
    try {
      MappingComponentConfig::load(ConfigNode::load_string(yaml, "t.yaml"));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string period = error_of("state_period_s: 0\n");
  EXPECT_NE(period.find("state_period_s"), std::string::npos) << period;
  EXPECT_NE(period.find("in [0.100000, 60.000000]"), std::string::npos) << period;
  const std::string age = error_of("state_period_s: 2\nstate_max_age_s: 1\n");
  EXPECT_NE(age.find("state_max_age_s"), std::string::npos) << age;
  EXPECT_NE(age.find("less than state_period_s"), std::string::npos) << age;
}

}  // namespace
}  // namespace gust::mapping
