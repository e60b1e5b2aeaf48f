#include <gtest/gtest.h>

#include <random>

#include "gust/core/lockstep_bus.hpp"
#include "gust/msgs/messages.hpp"

namespace gust {
namespace {

msg::Imu imu_at(TimeNs t, double value) {
  msg::Imu m;
  m.header().stamp_ns(t);
  m.linear_acceleration().x(value);
  return m;
}

TEST(LockstepBus, TimersFireInTimeOrderAndTiesInCreationOrder) {
  LockstepBus bus("uav1");
  std::vector<std::pair<TimeNs, char>> log;
  bus.timer(10 * kNsPerMs, [&] { log.emplace_back(bus.now(), 'a'); });
  bus.timer(25 * kNsPerMs, [&] { log.emplace_back(bus.now(), 'b'); });
  bus.timer(10 * kNsPerMs, [&] { log.emplace_back(bus.now(), 'c'); });
  bus.run_until(50 * kNsPerMs);
  const std::vector<std::pair<TimeNs, char>> expected{
      {10 * kNsPerMs, 'a'}, {10 * kNsPerMs, 'c'}, {20 * kNsPerMs, 'a'}, {20 * kNsPerMs, 'c'},
      {25 * kNsPerMs, 'b'}, {30 * kNsPerMs, 'a'}, {30 * kNsPerMs, 'c'}, {40 * kNsPerMs, 'a'},
      {40 * kNsPerMs, 'c'}, {50 * kNsPerMs, 'a'}, {50 * kNsPerMs, 'b'}, {50 * kNsPerMs, 'c'}};
  EXPECT_EQ(log, expected);
  EXPECT_EQ(bus.now(), 50 * kNsPerMs);
}

TEST(LockstepBus, OneShotsRunAfterDeliveriesAndBeforeTimersAtTheirTime) {
  LockstepBus bus("uav1");
  auto pub = bus.advertise<msg::Imu>("imu");
  std::vector<std::string> log;
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu&) { log.push_back("rx@" + std::to_string(bus.now())); });
  bus.timer(10, [&] { log.push_back("timer@" + std::to_string(bus.now())); });
  bus.schedule_at(10, [&] { log.push_back("once-a@" + std::to_string(bus.now())); });
  bus.schedule_at(10, [&] {
    log.push_back("once-b@" + std::to_string(bus.now()));
    pub.publish(imu_at(bus.now(), 0.0));  // delivered before the timer at the same time
    bus.schedule_at(15, [&] { log.push_back("once-c@" + std::to_string(bus.now())); });
  });
  bus.run_until(20);
  EXPECT_EQ(log, (std::vector<std::string>{"once-a@10", "once-b@10", "rx@10", "timer@10", "once-c@15", "timer@20"}));
  EXPECT_THROW(bus.schedule_at(5, [] {}), std::invalid_argument);
}

TEST(LockstepBus, PublishedSamplesArriveAfterTheCurrentHandlerWithLatency) {
  LockstepBus bus("uav1");
  auto pub = bus.advertise<msg::Imu>("imu");
  std::vector<std::string> log;
  std::vector<TimeNs> arrival;
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu& m) {
    log.push_back("rx " + std::to_string(m.linear_acceleration().x()));
    arrival.push_back(bus.now());
  });
  bus.timer(kNsPerMs, [&] {
    pub.publish(imu_at(bus.now(), 1.0));
    log.push_back("after publish");
  });
  bus.run_until(kNsPerMs);
  EXPECT_EQ(log, (std::vector<std::string>{"after publish", "rx 1.000000"}));
  EXPECT_EQ(arrival, (std::vector<TimeNs>{kNsPerMs}));
  EXPECT_EQ(pub.matched(), 1);

  // With 3 ms latency, samples published at 1 ms (by hand), 2 ms, 3 ms... arrive at
  // 4 ms, 5 ms, 6 ms...
  bus.set_latency("imu", 3 * kNsPerMs);
  pub.publish(imu_at(bus.now(), 2.0));
  bus.run_until(3 * kNsPerMs);
  EXPECT_EQ(arrival.size(), 1u);
  bus.run_until(5 * kNsPerMs);
  EXPECT_EQ(arrival, (std::vector<TimeNs>{kNsPerMs, 4 * kNsPerMs, 5 * kNsPerMs}));
  EXPECT_EQ(bus.published("imu"), 6u);
}

TEST(LockstepBus, LatchedTopicReachesALateSubscriber) {
  LockstepBus bus("uav1");
  auto pub = bus.advertise<msg::Goal>("goal");
  msg::Goal g;
  g.x(7.0);
  pub.publish(g);
  bus.run_until(kNsPerSec);
  double got = 0;
  bus.subscribe<msg::Goal>("goal", [&](const msg::Goal& m) { got = m.x(); });
  bus.run_until(2 * kNsPerSec);
  EXPECT_EQ(got, 7.0);
  // A sensor stream is not latched: a late subscriber gets nothing old.
  auto imu = bus.advertise<msg::Imu>("imu");
  imu.publish(imu_at(0, 1.0));
  bus.run_until(3 * kNsPerSec);
  int n = 0;
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu&) { ++n; });
  bus.run_until(4 * kNsPerSec);
  EXPECT_EQ(n, 0);
}

TEST(LockstepBus, TopicsAreNamespacedAndTypeChecked) {
  LockstepBus a("uav1");
  EXPECT_EQ(a.resolve("imu"), "uav1/imu");
  EXPECT_EQ(a.resolve("/clock"), "clock");
  auto imu = a.advertise<msg::Imu>("imu");
  // Delivery is lossless: nothing to wait for.
  EXPECT_TRUE(imu.wait_for_acknowledgments(0));
  EXPECT_THROW(a.subscribe<msg::Goal>("imu", [](const msg::Goal&) {}), std::logic_error);
  EXPECT_THROW(a.timer(0, [] {}), std::invalid_argument);
}

TEST(LockstepBus, StopEndsTheRunAfterTheCurrentEvent) {
  LockstepBus bus;
  int ticks = 0;
  bus.timer(kNsPerMs, [&] {
    if (++ticks == 3) bus.stop();
  });
  bus.run_until(kNsPerSec);
  EXPECT_EQ(ticks, 3);
  EXPECT_EQ(bus.now(), 3 * kNsPerMs);
  EXPECT_TRUE(bus.stopped());
}

// Two components exchanging data at incommensurate rates with a seeded generator:
// the whole output stream is bit-identical run after run.
std::vector<double> run_pipeline(uint64_t seed) {
  LockstepBus bus("uav1");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  auto raw = bus.advertise<msg::Imu>("imu");
  auto filtered = bus.advertise<msg::ExternalForce>("external_force");
  double state = 0;
  std::vector<double> out;
  bus.set_latency("imu", 1'300'000);
  bus.timer(2'500'000, [&] { raw.publish(imu_at(bus.now(), noise(rng))); });
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu& m) {
    state = 0.9 * state + 0.1 * m.linear_acceleration().x() + 1e-12 * to_sec(bus.now() - m.header().stamp_ns());
  });
  bus.timer(7'000'000, [&] {
    msg::ExternalForce f;
    f.force().x(state);
    filtered.publish(f);
  });
  bus.subscribe<msg::ExternalForce>("external_force", [&](const msg::ExternalForce& f) { out.push_back(f.force().x()); });
  bus.run_until(5 * kNsPerSec);
  return out;
}

TEST(LockstepBus, SameSeedGivesBitIdenticalOutputs) {
  const auto a = run_pipeline(3);
  const auto b = run_pipeline(3);
  const auto c = run_pipeline(4);
  ASSERT_EQ(a.size(), 714u);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
}

}  // namespace
msg::TrajectorySetpoint setpoint_x(double x) {
  msg::TrajectorySetpoint m;
  m.position().x(x);
  return m;
}

TEST(LockstepBus, ExclusiveTopicDeliversOnlyTheStrongestLiveWriter) {
  ASSERT_EQ(message_type<msg::TrajectorySetpoint>().ownership, Ownership::kExclusive);
  ASSERT_EQ(message_type<msg::TrajectorySetpoint>().ownership_deadline, 200 * kNsPerMs);
  LockstepBus bus("uav1");
  std::vector<double> got;
  bus.subscribe<msg::TrajectorySetpoint>("trajectory_setpoint",
                                         [&](const msg::TrajectorySetpoint& m) { got.push_back(m.position().x()); });
  auto weak = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint", AdvertiseOptions{{}, 1});
  auto strong = std::make_unique<Publisher<msg::TrajectorySetpoint>>(
      bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint", AdvertiseOptions{{}, 100}));
  bool strong_on = true;
  bus.timer(10 * kNsPerMs, [&] {
    weak.publish(setpoint_x(1.0));
    if (strong_on && strong) strong->publish(setpoint_x(2.0));
  });
  bus.run_until(kNsPerSec);
  // The weak writer owned the topic until the strong one first wrote (same tick, later).
  ASSERT_EQ(got.size(), 101u);
  EXPECT_EQ(got.front(), 1.0);
  for (size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i], 2.0) << i;
  EXPECT_EQ(bus.ownership_drops("trajectory_setpoint"), 99u);
  // The strong writer falls silent: the weak one takes over once the strong one's last
  // sample is older than the 200 ms deadline.
  got.clear();
  strong_on = false;
  bus.run_until(2 * kNsPerSec);
  ASSERT_EQ(got.size(), 80u);  // ticks at 1.21 .. 2.00 s
  for (double x : got) EXPECT_EQ(x, 1.0);
  // It writes again: it owns the topic again at once (the weak sample of the same tick
  // went first and still got through).
  got.clear();
  strong_on = true;
  bus.run_until(2 * kNsPerSec + 20 * kNsPerMs);
  EXPECT_EQ(got, (std::vector<double>{1.0, 2.0, 2.0}));
  // A strong writer that is gone (Publisher destroyed) owns nothing.
  strong.reset();
  got.clear();
  bus.run_until(2 * kNsPerSec + 30 * kNsPerMs);
  EXPECT_EQ(got, (std::vector<double>{1.0}));
}

TEST(LockstepBus, ExclusiveTopicAtEqualStrengthKeepsTheFirstWriter) {
  LockstepBus bus("uav1");
  std::vector<double> got;
  bus.subscribe<msg::TrajectorySetpoint>("trajectory_setpoint",
                                         [&](const msg::TrajectorySetpoint& m) { got.push_back(m.position().x()); });
  auto second = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");
  auto first = bus.advertise<msg::TrajectorySetpoint>("trajectory_setpoint");
  first.publish(setpoint_x(1.0));  // first to write, though advertised second
  second.publish(setpoint_x(2.0));
  first.publish(setpoint_x(3.0));
  bus.run_until(kNsPerMs);
  EXPECT_EQ(got, (std::vector<double>{1.0, 3.0}));
  // Shared topics deliver every writer.
  std::vector<double> imu;
  bus.subscribe<msg::Imu>("imu", [&](const msg::Imu& m) { imu.push_back(m.linear_acceleration().x()); });
  auto a = bus.advertise<msg::Imu>("imu", AdvertiseOptions{{}, 5});
  auto b = bus.advertise<msg::Imu>("imu");
  a.publish(imu_at(0, 1.0));
  b.publish(imu_at(0, 2.0));
  bus.run_until(2 * kNsPerMs);
  EXPECT_EQ(imu, (std::vector<double>{1.0, 2.0}));
}

}  // namespace gust
