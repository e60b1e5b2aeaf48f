// The latency gust_ros2_bridge adds (issue 17's target: <= 1 ms median), over DDS.
//
// DdsBus participants in this process, on DDS domain 129 over UDP on the loopback
// (config/dds/local.xml), each spinning on its own thread:
//   driver    a VIO and a depth camera: nav_msgs/Odometry at 200 Hz and an organised
//             320 x 240 sensor_msgs/PointCloud2 (x y z rgb float32, 1.2 MB) at 10 Hz, each
//             stamped with its send time;
//   bridge    Ros2BridgeComponent with the default config (Gust topics on --wire ros2);
//   consumer  the reader; latency = arrival - stamp (one wall clock).
// Two phases on fresh participants: "direct" (the consumer reads the driver's ROS messages,
// as a ROS 2 node would) and "bridged" (it reads the bridge's pose_measurement and
// depth_points, as a Gust component does). Added latency = bridged - direct, of the median
// and of the p99. (Reading both in one phase pairs the samples, but the 1.2 MB clouds then
// compete for the loopback: that measures the contention, not the bridge.)
//   gust_bench_ros2_bridge [--seconds S]
// Prints one line per stream, then one JSON object (the last stdout line). Never asserts.
#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gust/core/dds_bus.hpp"
#include "gust/ros2_bridge/ros2_bridge_component.hpp"
#include "gust/ros2_bridge/ros_time.hpp"

namespace {

using gust::TimeNs;

double percentile_ms(std::vector<double> v, double q) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

// Latencies (arrival - stamp, one wall clock) of one stream.
struct Stream {
  int sent = 0;
  std::vector<double> latency_ms;
  void arrived(TimeNs stamp) { latency_ms.push_back(1e-6 * static_cast<double>(gust::wall_clock_ns() - stamp)); }
};

std_msgs::msg::dds_::Header_ header(TimeNs t, const char* frame) {
  std_msgs::msg::dds_::Header_ h;
  const auto r = gust::ros2_bridge::to_ros_time(t);
  h.stamp().sec(r->sec);
  h.stamp().nanosec(r->nanosec);
  h.frame_id(frame);
  return h;
}
TimeNs stamp_of(const std_msgs::msg::dds_::Header_& h) {
  return gust::ros2_bridge::from_ros_time({h.stamp().sec(), h.stamp().nanosec()}).value_or(0);
}

sensor_msgs::msg::dds_::PointCloud2_ camera_cloud(uint32_t width, uint32_t height) {
  sensor_msgs::msg::dds_::PointCloud2_ c;
  c.height(height);
  c.width(width);
  const char* names[4] = {"x", "y", "z", "rgb"};
  for (uint32_t i = 0; i < 4; ++i) {
    sensor_msgs::msg::dds_::PointField_ f;
    f.name(names[i]);
    f.offset(4 * i);
    f.datatype(7);
    f.count(1);
    c.fields().push_back(f);
  }
  c.point_step(16);
  c.row_step(16 * width);
  c.data().resize(size_t{16} * width * height);
  for (uint32_t r = 0; r < height; ++r)
    for (uint32_t col = 0; col < width; ++col) {
      // A wall 3 m ahead in the optical frame (z forward), spanning the image.
      const float p[4] = {(static_cast<float>(col) - width / 2.0f) * 0.01f, (static_cast<float>(r) - height / 2.0f) * 0.01f,
                          3.0f, 0.0f};
      std::memcpy(c.data().data() + 16 * (size_t{r} * width + col), p, sizeof p);
    }
  c.is_dense(true);
  return c;
}

struct PhaseResult {
  Stream odometry, cloud;
  std::string bridge_summary;
};

// One phase on fresh participants: the driver's streams read directly (bridged false) or
// through a Ros2BridgeComponent on its own participant (true).
PhaseResult run(double seconds, bool bridged) {
  gust::DdsBusOptions o;
  o.domain_id = 129;
  o.profile_file = GUST_SOURCE_DIR "/config/dds/local.xml";
  o.wire = gust::WireNaming::kRos2;
  o.participant_name = "bench_driver";
  gust::DdsBus driver(o);
  o.participant_name = "bench_bridge";
  gust::DdsBus bridge_bus(o);
  o.participant_name = "bench_consumer";
  gust::DdsBus consumer(o);
  const gust::ros2_bridge::Ros2BridgeConfig config;
  std::unique_ptr<gust::ros2_bridge::Ros2BridgeComponent> bridge;
  PhaseResult r;
  if (bridged) {
    bridge = std::make_unique<gust::ros2_bridge::Ros2BridgeComponent>(bridge_bus, config);
    consumer.subscribe<gust::msg::PoseMeasurement>(
        "pose_measurement", [&](const gust::msg::PoseMeasurement& m) { r.odometry.arrived(m.header().stamp_ns()); });
    consumer.subscribe<gust::msg::PointCloud>(
        "depth_points", [&](const gust::msg::PointCloud& m) { r.cloud.arrived(m.header().stamp_ns()); });
  } else {
    consumer.subscribe<nav_msgs::msg::dds_::Odometry_>(
        config.odometry_topic, [&](const nav_msgs::msg::dds_::Odometry_& m) { r.odometry.arrived(stamp_of(m.header())); });
    consumer.subscribe<sensor_msgs::msg::dds_::PointCloud2_>(
        config.point_cloud_topic,
        [&](const sensor_msgs::msg::dds_::PointCloud2_& m) { r.cloud.arrived(stamp_of(m.header())); });
  }
  auto odom_pub = driver.advertise<nav_msgs::msg::dds_::Odometry_>(config.odometry_topic);
  auto cloud_pub = driver.advertise<sensor_msgs::msg::dds_::PointCloud2_>(config.point_cloud_topic);

  std::atomic<bool> stop{false};
  std::thread bridge_thread([&] { bridge_bus.spin(&stop); });
  std::thread consumer_thread([&] { consumer.spin(&stop); });
  for (int i = 0; i < 500 && (odom_pub.matched() < 1 || cloud_pub.matched() < 1); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the bridge's own writers matched too

  nav_msgs::msg::dds_::Odometry_ odom;
  odom.child_frame_id(config.body_frame_id);
  odom.pose().pose().position().z(1.0);
  odom.pose().pose().orientation().w(1.0);
  sensor_msgs::msg::dds_::PointCloud2_ frame = camera_cloud(320, 240);
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; std::chrono::steady_clock::now() - start < std::chrono::duration<double>(seconds); ++k) {
    odom.header(header(gust::wall_clock_ns(), config.world_frame_id.c_str()));
    odom_pub.publish(odom);
    ++r.odometry.sent;
    if (k % 20 == 10) {  // 10 Hz, between two odometry samples (posed by the one just sent)
      frame.header(header(gust::wall_clock_ns(), config.camera_frame_id.c_str()));
      cloud_pub.publish(frame);
      ++r.cloud.sent;
    }
    std::this_thread::sleep_until(start + std::chrono::microseconds(5000 * (k + 1)));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  stop = true;
  bridge_thread.join();
  consumer_thread.join();
  if (bridge) {
    const auto& c = bridge->counters();
    r.bridge_summary = "odometry " + std::to_string(c.odometry.forwarded) + " forwarded / " +
                       std::to_string(c.odometry.dropped) + " dropped, clouds " + std::to_string(c.clouds.forwarded) +
                       " forwarded / " + std::to_string(c.clouds.dropped) + " dropped " + c.clouds.last_problem;
  }
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seconds" && i + 1 < argc) {
      seconds = std::atof(argv[++i]);
    } else {
      std::fprintf(stderr, "gust_bench_ros2_bridge: unknown argument %s (usage: [--seconds S])\n", a.c_str());
      return 2;
    }
  }
  const PhaseResult direct = run(seconds, false);
  const PhaseResult bridged = run(seconds, true);
  std::string json = "{\"bench\": \"ros2_bridge\", \"target_added_median_ms\": 1.0";
  for (int i = 0; i < 2; ++i) {
    const char* name = i == 0 ? "odometry" : "cloud";
    const Stream& d = i == 0 ? direct.odometry : direct.cloud;
    const Stream& b = i == 0 ? bridged.odometry : bridged.cloud;
    const double d50 = percentile_ms(d.latency_ms, 0.5), d99 = percentile_ms(d.latency_ms, 0.99);
    const double b50 = percentile_ms(b.latency_ms, 0.5), b99 = percentile_ms(b.latency_ms, 0.99);
    std::printf("%s: direct %zu/%d received, latency median %.3f ms, p99 %.3f ms; through the bridge %zu/%d, median "
                "%.3f ms, p99 %.3f ms; added: median %.3f ms, p99 %.3f ms\n",
                name, d.latency_ms.size(), d.sent, d50, d99, b.latency_ms.size(), b.sent, b50, b99, b50 - d50,
                b99 - d99);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  ", \"%s_direct_median_ms\": %.4f, \"%s_direct_p99_ms\": %.4f, \"%s_bridged_median_ms\": %.4f, "
                  "\"%s_bridged_p99_ms\": %.4f, \"%s_added_median_ms\": %.4f, \"%s_added_p99_ms\": %.4f, "
                  "\"%s_received\": %zu, \"%s_sent\": %d",
                  name, d50, name, d99, name, b50, name, b99, name, b50 - d50, name, b99 - d99, name,
                  b.latency_ms.size(), name, b.sent);
    json += buf;
  }
  std::printf("bridge: %s\n", bridged.bridge_summary.c_str());
  std::printf("%s}\n", json.c_str());
  return 0;
}
