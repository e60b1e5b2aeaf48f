// gust_ros2_bridge's algorithms (no DDS, no bus): stamps, PointCloud2 layouts, frames, the
// pose history, marker geometry and the strict config.
#include <gtest/gtest.h>

#include <cstring>
#include <limits>

#include "gust/core/config.hpp"
#include "gust/ros2_bridge/bridge_config.hpp"
#include "gust/ros2_bridge/frames.hpp"
#include "gust/ros2_bridge/markers.hpp"
#include "gust/ros2_bridge/point_cloud2.hpp"
#include "gust/ros2_bridge/ros_time.hpp"

namespace gust::ros2_bridge {
namespace {

TEST(RosTime, NanosecondsRoundTripExactlyBothWays) {
  for (const TimeNs t : {TimeNs{0}, TimeNs{1}, TimeNs{999'999'999}, TimeNs{1'000'000'000},
                         TimeNs{1'766'050'000'123'456'789}, TimeNs{-1}, TimeNs{-1'000'000'001},
                         TimeNs{std::numeric_limits<int32_t>::max()} * kNsPerSec + 999'999'999,
                         TimeNs{std::numeric_limits<int32_t>::min()} * kNsPerSec}) {
    const auto r = to_ros_time(t);
    ASSERT_TRUE(r) << t;
    EXPECT_LT(r->nanosec, 1'000'000'000u) << t;
    EXPECT_EQ(from_ros_time(*r), t);
  }
  const auto r = to_ros_time(1'766'050'000'123'456'789);
  EXPECT_EQ(r->sec, 1'766'050'000);
  EXPECT_EQ(r->nanosec, 123'456'789u);
  const auto minus = to_ros_time(-1);
  EXPECT_EQ(minus->sec, -1);
  EXPECT_EQ(minus->nanosec, 999'999'999u);
}

TEST(RosTime, StampsRosCannotCarryAreRefused) {
  EXPECT_FALSE(to_ros_time((TimeNs{std::numeric_limits<int32_t>::max()} + 1) * kNsPerSec));
  EXPECT_FALSE(to_ros_time(TimeNs{std::numeric_limits<int32_t>::min()} * kNsPerSec - 1));
  EXPECT_FALSE(from_ros_time({5, 1'000'000'000u}));
  EXPECT_EQ(from_ros_time({5, 999'999'999u}), 5'999'999'999);
}

// A RealSense-style cloud: x y z float32 at 0 4 8, rgb float32 at 16, point_step 20.
struct Cloud {
  CloudLayoutSpec spec;
  std::vector<uint8_t> data;
};
template <class T>
void put(std::vector<uint8_t>* d, size_t at, T v, bool big_endian) {
  uint8_t b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian)
    for (size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  std::memcpy(d->data() + at, b, sizeof(T));
}
Cloud realsense_cloud(const std::vector<Eigen::Vector3f>& points, bool big_endian = false, uint32_t row_pad = 0) {
  Cloud c;
  c.spec.width = static_cast<uint32_t>(points.size());
  c.spec.height = 1;
  c.spec.fields = {{"x", 0, kFloat32, 1}, {"y", 4, kFloat32, 1}, {"z", 8, kFloat32, 1}, {"rgb", 16, kFloat32, 1}};
  c.spec.is_bigendian = big_endian;
  c.spec.point_step = 20;
  c.spec.row_step = c.spec.width * 20 + row_pad;
  c.data.assign(c.spec.row_step, 0xAB);
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) put<float>(&c.data, i * 20 + 4 * k, points[i][k], big_endian);
  c.spec.data_size = c.data.size();
  return c;
}

TEST(PointCloud2, ARealSenseLayoutDecodesInEitherByteOrder) {
  const std::vector<Eigen::Vector3f> pts = {{0.5f, -0.25f, 2.0f}, {1.0f, 2.0f, 3.0f}};
  for (const bool big : {false, true}) {
    const Cloud c = realsense_cloud(pts, big, 12);
    std::string problem;
    const auto layout = xyz_layout(c.spec, &problem);
    ASSERT_TRUE(layout) << problem;
    const DecodedCloud d = decode_xyz(*layout, c.data, Eigen::Matrix3f::Identity());
    ASSERT_EQ(d.xyz.size(), 6u);
    for (size_t i = 0; i < 2; ++i)
      for (int k = 0; k < 3; ++k) EXPECT_EQ(d.xyz[3 * i + k], pts[i][k]) << big;
    EXPECT_EQ(d.invalid, 0u);
  }
}

TEST(PointCloud2, Float64AndOrganisedRowsWithPaddingDecode) {
  CloudLayoutSpec s;
  s.width = 2;
  s.height = 2;
  s.fields = {{"z", 16, kFloat64, 1}, {"y", 8, kFloat64, 1}, {"x", 0, kFloat64, 1}};
  s.point_step = 24;
  s.row_step = 56;  // 8 bytes of padding per row
  std::vector<uint8_t> data(s.row_step * s.height, 0);
  for (uint32_t r = 0; r < 2; ++r)
    for (uint32_t col = 0; col < 2; ++col)
      for (int k = 0; k < 3; ++k) put<double>(&data, r * 56 + col * 24 + 8 * k, 10.0 * r + col + 0.1 * k, false);
  s.data_size = data.size();
  std::string problem;
  const auto layout = xyz_layout(s, &problem);
  ASSERT_TRUE(layout) << problem;
  const DecodedCloud d = decode_xyz(*layout, data, Eigen::Matrix3f::Identity());
  ASSERT_EQ(d.xyz.size(), 12u);
  EXPECT_FLOAT_EQ(d.xyz[9], 11.0f);   // row 1, column 1, x
  EXPECT_FLOAT_EQ(d.xyz[11], 11.2f);  // its z
}

TEST(PointCloud2, InvalidPointsAreSkippedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Both decoders: the native float32 one and the general one (big endian here).
  for (const bool big : {false, true}) {
    const Cloud c = realsense_cloud(
        {{nan, nan, nan}, {0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<float>::infinity(), 1}, {2e6f, 0, 1}}, big);
    const auto layout = xyz_layout(c.spec, nullptr);
    ASSERT_TRUE(layout);
    const DecodedCloud d = decode_xyz(*layout, c.data, Eigen::Matrix3f::Identity());
    EXPECT_EQ(d.invalid, 4u) << big;
    ASSERT_EQ(d.xyz.size(), 3u) << big;
    EXPECT_EQ(d.xyz[0], 1.0f) << big;
  }
}

TEST(PointCloud2, WrongLayoutsAreRefusedNamingTheProblem) {
  const auto problem_of = [](const CloudLayoutSpec& s) {
    std::string p;
    EXPECT_FALSE(xyz_layout(s, &p));
    return p;
  };
  const Cloud good = realsense_cloud({{1, 2, 3}});
  CloudLayoutSpec s = good.spec;
  s.fields.erase(s.fields.begin() + 2);
  EXPECT_EQ(problem_of(s), "no field 'z'");
  s = good.spec;
  s.fields[1].offset = 18;
  EXPECT_EQ(problem_of(s), "field 'y' at offset 18 + 4 bytes is outside point_step 20");
  s = good.spec;
  s.fields[0].datatype = kInt16;
  EXPECT_EQ(problem_of(s), "field 'x' has datatype 3: x y z must be FLOAT32 (7) or FLOAT64 (8)");
  s = good.spec;
  s.fields[3].datatype = 9;
  EXPECT_EQ(problem_of(s), "field 'rgb' has datatype 9, which is none of PointField's (1..8)");
  s = good.spec;
  s.fields[2].count = 3;
  EXPECT_EQ(problem_of(s), "field 'z' has count 3, not 1");
  s = good.spec;
  s.fields.push_back({"x", 12, kFloat32, 1});
  EXPECT_EQ(problem_of(s), "field 'x' appears twice");
  s = good.spec;
  s.data_size = 19;
  EXPECT_EQ(problem_of(s), "data has 19 bytes, row_step 20 * height 1 = 20");
  s = good.spec;
  s.row_step = 10;
  EXPECT_EQ(problem_of(s), "row_step 10 is less than width 1 * point_step 20");
  s = good.spec;
  s.width = 0xFFFFFFFFu;
  s.height = 0xFFFFFFFFu;  // no overflow: 64-bit products
  EXPECT_NE(problem_of(s).find("row_step"), std::string::npos);
}

TEST(Frames, TheOpticalFrameLooksAlongTheSensorsX) {
  const Eigen::Matrix3d r = optical_to_sensor();
  EXPECT_TRUE((r * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitX()));   // forward
  EXPECT_TRUE((r * Eigen::Vector3d::UnitX()).isApprox(-Eigen::Vector3d::UnitY()));  // right
  EXPECT_TRUE((r * Eigen::Vector3d::UnitY()).isApprox(-Eigen::Vector3d::UnitZ()));  // down
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(Frames, YawAndCovarianceSigmas) {
  EXPECT_NEAR(yaw_of(from_yaw(2.5)), 2.5, 1e-12);
  EXPECT_NEAR(yaw_of(from_yaw(-3.0)), -3.0, 1e-12);
  std::array<double, 36> c{};
  EXPECT_FALSE(sigma_of_block(c, 0));  // all zero: unknown
  c[0] = 0.01;
  c[7] = 0.04;
  c[14] = 0.0009;
  c[21] = 0.0001;
  c[35] = 0.0004;
  EXPECT_NEAR(*sigma_of_block(c, 0), 0.2, 1e-12);
  EXPECT_NEAR(*sigma_of_block(c, 3), 0.02, 1e-12);
  c[28] = -1;  // negative: unknown
  EXPECT_FALSE(sigma_of_block(c, 3));
}

TEST(Frames, PoseHistoryInterpolatesBetweenPosesAndRefusesGaps) {
  PoseHistory h;
  EXPECT_FALSE(h.at(0, kNsPerSec));
  h.add(1 * kNsPerSec, {Eigen::Vector3d(0, 0, 1), from_yaw(0.0)});
  h.add(1 * kNsPerSec + 100 * kNsPerMs, {Eigen::Vector3d(1, 0, 1), from_yaw(0.2)});
  EXPECT_FALSE(h.add(1 * kNsPerSec, {}));  // not newer
  const auto mid = h.at(1 * kNsPerSec + 25 * kNsPerMs, 200 * kNsPerMs);
  ASSERT_TRUE(mid);
  EXPECT_TRUE(mid->translation.isApprox(Eigen::Vector3d(0.25, 0, 1)));
  EXPECT_NEAR(yaw_of(mid->rotation), 0.05, 1e-9);
  EXPECT_FALSE(h.at(1 * kNsPerSec + 25 * kNsPerMs, 50 * kNsPerMs));  // poses 100 ms apart
  EXPECT_TRUE(h.at(1 * kNsPerSec + 150 * kNsPerMs, 50 * kNsPerMs));  // 50 ms after the newest
  EXPECT_FALSE(h.at(1 * kNsPerSec + 151 * kNsPerMs, 50 * kNsPerMs));
  EXPECT_FALSE(h.at(kNsPerSec - 1, kNsPerSec));  // before the history
}

TEST(Markers, ACubesEdgesAreListedOnce) {
  std::vector<viz::Halfspace> cube;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[k] = 1;
    cube.push_back({n, 1.0});
    cube.push_back({-n, 1.0});
  }
  const auto mesh = viz::polytope_mesh(cube, Eigen::Vector3d::Constant(-5), Eigen::Vector3d::Constant(5));
  ASSERT_TRUE(mesh);
  const auto points = polytope_edge_points(*mesh);
  ASSERT_EQ(points.size(), 24u);  // 12 edges
  for (size_t i = 0; i < points.size(); i += 2) EXPECT_NEAR((points[i] - points[i + 1]).norm(), 2.0, 1e-9);
}

std::string config_error(const std::string& yaml) {
  try {
    const ConfigNode root = ConfigNode::load_string(yaml, "<test>");
    Ros2BridgeConfig::load(root);
    root.finish();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Ros2BridgeConfig, TheShippedFileHoldsTheDefaults) {
  const ConfigNode root = ConfigNode::load_file(GUST_SOURCE_DIR "/config/ros2_bridge.yaml");
  const Ros2BridgeConfig c = Ros2BridgeConfig::load(root);
  root.finish();
  const Ros2BridgeConfig d;
  EXPECT_EQ(c.world_frame_id, d.world_frame_id);
  EXPECT_EQ(c.point_cloud_topic, d.point_cloud_topic);
  EXPECT_EQ(c.markers_topic, d.markers_topic);
  EXPECT_EQ(c.camera_frame_id, d.camera_frame_id);
  EXPECT_EQ(c.camera_position_in_body, d.camera_position_in_body);
  EXPECT_EQ(c.max_pose_gap, d.max_pose_gap);
  EXPECT_EQ(c.default_position_sigma, d.default_position_sigma);
  EXPECT_EQ(c.line_width, d.line_width);
}

TEST(Ros2BridgeConfig, BadValuesAreRejectedNamingKeyValueAndRule) {
  EXPECT_NE(config_error("topics: {imu: imu}").find("'imu' must be absolute"), std::string::npos);
  EXPECT_NE(config_error("topics: {imu: /a//b}").find("empty part"), std::string::npos);
  EXPECT_NE(config_error("topics: {imu: /a/1b}").find("starting with a digit"), std::string::npos);
  EXPECT_NE(config_error("topics: {imu: /a-b}").find("has '-'"), std::string::npos);
  EXPECT_EQ(config_error("topics: {imu: ''}"), "");
  EXPECT_NE(config_error("camera: {orientation_in_body: [1, 1, 0, 0]}").find("camera.orientation_in_body"),
            std::string::npos);
  EXPECT_NE(config_error("camera: {orientation_in_body: [1, 0, 0]}").find("4 numbers"), std::string::npos);
  EXPECT_NE(config_error("camera: {max_pose_gap_s: 0}").find("must be in (0, 1] s"), std::string::npos);
  EXPECT_NE(config_error("camera: {pose_source: tf}").find("camera.pose_source"), std::string::npos);
  EXPECT_NE(config_error("topics: {odometry: ''}").find("ros_odometry needs topics.odometry"), std::string::npos);
  EXPECT_EQ(config_error("topics: {odometry: ''}\ncamera: {pose_source: gust_odometry}"), "");
  EXPECT_NE(config_error("world_frame_id: ''").find("must name a frame"), std::string::npos);
  EXPECT_NE(config_error("markers: {line_width: -1}").find("markers.line_width"), std::string::npos);
  EXPECT_NE(config_error("camera: {bogus: 1}").find("bogus"), std::string::npos);
}

}  // namespace
}  // namespace gust::ros2_bridge
