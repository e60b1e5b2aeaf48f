// Added latency through gust_px4 over DDS on this machine: Px4Component on its own DdsBus
// participant between a PX4 side (what the Micro XRCE-DDS Agent would be) and a Gust side,
// three participants in this process on DDS domain 119 over UDP on the loopback
// (config/dds/local.xml), each spun on its own thread.
//   sensor path:  PX4 vehicle_odometry -> gust_px4 -> Gust pose_measurement
//   command path: Gust trajectory_setpoint -> gust_px4 -> PX4 trajectory_setpoint
// Each sample carries its sequence number in a position coordinate (through the frame
// change); latency = receive - send on one steady clock. The same payload sent directly
// from the PX4 side to the Gust side (one DDS hop, the same types) is the baseline;
// added = through - direct per sample (both sent within microseconds, so under the same
// load), i.e. the bridge's extra hop plus its processing; its median and p99.
//   gust_bench_px4 [--samples N] [--rate HZ]
// Prints one line per path, then one JSON object (the last stdout line). Never asserts.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gust/core/dds_bus.hpp"
#include "gust/px4/px4_component.hpp"

namespace {

namespace px4m = px4_msgs::msg::dds_;
using gust::px4::kArmingStateArmed;
using gust::px4::kNavStateOffboard;
using gust::px4::kPoseFrameNed;

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

gust::DdsBusOptions options(const std::string& name) {
  gust::DdsBusOptions o;
  o.domain_id = 119;
  o.profile_file = GUST_SOURCE_DIR "/config/dds/local.xml";
  o.participant_name = name;
  return o;
}

// Receive times per sequence number, one vector per path.
struct Latencies {
  std::mutex mutex;
  std::vector<double> sent;
  std::vector<double> received;
  explicit Latencies(int n) : sent(n, 0), received(n, 0) {}
  void on_receive(double seq) {
    const double t = now_ms();
    const auto i = static_cast<long>(seq + 0.5);
    std::lock_guard<std::mutex> lock(mutex);
    if (i >= 0 && i < static_cast<long>(received.size()) && received[i] == 0) received[i] = t;
  }
  std::vector<double> values() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<double> v;
    for (size_t i = 0; i < sent.size(); ++i)
      if (sent[i] > 0 && received[i] > 0) v.push_back(received[i] - sent[i]);
    return v;
  }
};

struct Row {
  double median, p99;
  size_t received;
};
Row row(Latencies& l) {
  const auto v = l.values();
  return {percentile(v, 0.5), percentile(v, 0.99), v.size()};
}
// Per sample i received on both paths: (through_i - direct_i), sent within microseconds of
// each other, so both met the same load.
Row added(Latencies& through, Latencies& direct) {
  std::lock_guard<std::mutex> a(through.mutex), b(direct.mutex);
  std::vector<double> v;
  for (size_t i = 0; i < through.sent.size(); ++i)
    if (through.received[i] > 0 && direct.received[i] > 0)
      v.push_back((through.received[i] - through.sent[i]) - (direct.received[i] - direct.sent[i]));
  return {percentile(v, 0.5), percentile(v, 0.99), v.size()};
}

}  // namespace

int main(int argc, char** argv) {
  int samples = 2000;
  double rate_hz = 200.0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--samples") samples = std::max(10, std::atoi(argv[i + 1]));
    else if (a == "--rate") rate_hz = std::max(1.0, std::atof(argv[i + 1]));
    else {
      std::fprintf(stderr, "gust_bench_px4: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  gust::DdsBus px4_bus(options("gust_bench_px4_px4side"));
  gust::DdsBus bridge_bus(options("gust_bench_px4_bridge"));
  gust::DdsBus gust_bus(options("gust_bench_px4_gustside"));
  gust::px4::Px4ComponentConfig config;
  config.pose_rate_hz = 1000.0;  // every sample, but for a late-woken sender's catch-up ones (< 0.9 ms apart)
  gust::px4::Px4Component bridge(bridge_bus, config);
  const auto names = gust::px4::px4_topic_names();

  Latencies odo_through(samples), odo_direct(samples), sp_through(samples), sp_direct(samples);
  gust_bus.subscribe<gust::msg::PoseMeasurement>(
      "pose_measurement", [&](const gust::msg::PoseMeasurement& m) { odo_through.on_receive(m.position().y()); });
  gust_bus.subscribe<px4m::VehicleOdometry_>(
      "/rt/bench/direct_odometry", [&](const px4m::VehicleOdometry_& m) { odo_direct.on_receive(m.position()[0]); });
  px4_bus.subscribe<px4m::TrajectorySetpoint_>(names.trajectory_setpoint, [&](const px4m::TrajectorySetpoint_& m) {
    sp_through.on_receive(m.position()[1]);
  });
  px4_bus.subscribe<gust::msg::TrajectorySetpoint>(
      "/bench/direct_setpoint", [&](const gust::msg::TrajectorySetpoint& m) { sp_direct.on_receive(m.position().x()); });
  auto odo_pub = px4_bus.advertise<px4m::VehicleOdometry_>(names.vehicle_odometry);
  auto odo_direct_pub = px4_bus.advertise<px4m::VehicleOdometry_>("/rt/bench/direct_odometry");
  auto status_pub = px4_bus.advertise<px4m::VehicleStatus_>(names.vehicle_status);
  auto sp_pub = gust_bus.advertise<gust::msg::TrajectorySetpoint>("trajectory_setpoint", gust::AdvertiseOptions{{}, 100});
  auto sp_direct_pub = gust_bus.advertise<gust::msg::TrajectorySetpoint>("/bench/direct_setpoint");

  std::atomic<bool> stop{false};
  std::thread t1([&] { px4_bus.spin(&stop); });
  std::thread t2([&] { bridge_bus.spin(&stop); });
  std::thread t3([&] { gust_bus.spin(&stop); });

  const auto boot = std::chrono::steady_clock::now() - std::chrono::seconds(30);
  auto px4_us = [&] {
    return static_cast<uint64_t>(
        std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - boot).count());
  };
  auto odometry = [&](double seq) {
    px4m::VehicleOdometry_ m;
    m.timestamp(px4_us());
    m.timestamp_sample(m.timestamp());
    m.pose_frame(kPoseFrameNed);
    m.position({static_cast<float>(seq), 0, -1});  // north = seq -> ENU y
    m.q({1, 0, 0, 0});
    m.position_variance({0.01f, 0.01f, 0.01f});
    m.orientation_variance({0.001f, 0.001f, 0.001f});
    return m;
  };
  auto setpoint = [&](double seq) {
    gust::msg::TrajectorySetpoint sp;
    sp.header(gust::msgs::make_header(gust_bus.now(), 0, "world"));
    sp.position(gust::msgs::to_msg(Eigen::Vector3d(seq, 0, 1)));  // ENU x = seq -> NED y
    sp.source_id("nmpc");
    return sp;
  };
  auto status = [&] {
    px4m::VehicleStatus_ s;
    s.timestamp(px4_us());
    s.nav_state(kNavStateOffboard);
    s.arming_state(kArmingStateArmed);
    status_pub.publish(s);
  };

  // Discovery, then the bridge into offboard (PX4 side reports offboard + armed).
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while ((odo_pub.matched() == 0 || sp_pub.matched() == 0 || odo_direct_pub.matched() == 0 ||
          sp_direct_pub.matched() == 0) &&
         std::chrono::steady_clock::now() < wait_end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  for (int i = 0; i < 100 && bridge.state_machine().state() != gust::px4::OffboardState::kOffboard; ++i) {
    status();
    odo_pub.publish(odometry(-1));
    sp_pub.publish(setpoint(-1));
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const bool offboard = bridge.state_machine().state() == gust::px4::OffboardState::kOffboard;

  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < samples; ++i) {
    if (i % 40 == 0) status();
    // Alternate paths so they share conditions; the send time is taken just before each write.
    odo_through.sent[i] = now_ms();
    odo_pub.publish(odometry(i));
    odo_direct.sent[i] = now_ms();
    odo_direct_pub.publish(odometry(i));
    sp_through.sent[i] = now_ms();
    sp_pub.publish(setpoint(i));
    sp_direct.sent[i] = now_ms();
    sp_direct_pub.publish(setpoint(i));
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  t1.join();
  t2.join();
  t3.join();

  const Row ot = row(odo_through), od = row(odo_direct), st = row(sp_through), sd = row(sp_direct);
  const Row oa = added(odo_through, odo_direct), sa = added(sp_through, sp_direct);
  std::printf("bridge in offboard: %s\n", offboard ? "yes" : "NO (setpoints were not forwarded)");
  const auto& c = bridge.counters();
  std::printf("bridge: odometry %llu in (%llu dropped), %llu poses out; setpoints %llu in, %llu out\n",
              static_cast<unsigned long long>(c.odometry_in), static_cast<unsigned long long>(c.odometry_rejected),
              static_cast<unsigned long long>(c.poses_out), static_cast<unsigned long long>(c.setpoints_in),
              static_cast<unsigned long long>(c.setpoints_out));
  std::printf("odometry -> pose_measurement: through %.3f ms median, %.3f ms p99 (%zu/%d); direct %.3f / %.3f ms\n",
              ot.median, ot.p99, ot.received, samples, od.median, od.p99);
  std::printf("  added by gust_px4 (per-sample difference): %.3f ms median, %.3f ms p99\n", oa.median, oa.p99);
  std::printf("trajectory_setpoint -> PX4: through %.3f ms median, %.3f ms p99 (%zu/%d); direct %.3f / %.3f ms\n",
              st.median, st.p99, st.received, samples, sd.median, sd.p99);
  std::printf("  added by gust_px4 (per-sample difference): %.3f ms median, %.3f ms p99\n", sa.median, sa.p99);
  std::printf(
      "{\"samples\": %d, \"rate_hz\": %.0f, \"offboard\": %s, "
      "\"odometry_through_ms_median\": %.3f, \"odometry_through_ms_p99\": %.3f, "
      "\"odometry_direct_ms_median\": %.3f, \"odometry_direct_ms_p99\": %.3f, "
      "\"odometry_added_ms_median\": %.3f, \"odometry_added_ms_p99\": %.3f, \"odometry_received\": %zu, "
      "\"setpoint_through_ms_median\": %.3f, \"setpoint_through_ms_p99\": %.3f, "
      "\"setpoint_direct_ms_median\": %.3f, \"setpoint_direct_ms_p99\": %.3f, "
      "\"setpoint_added_ms_median\": %.3f, \"setpoint_added_ms_p99\": %.3f, \"setpoint_received\": %zu}\n",
      samples, rate_hz, offboard ? "true" : "false", ot.median, ot.p99, od.median, od.p99, oa.median, oa.p99,
      ot.received, st.median, st.p99, sd.median, sd.p99, sa.median, sa.p99, st.received);
  return 0;
}
