// ComponentBus: the fault plan's hold on one component (loss, freeze, kill), on a
// LockstepBus with a plain publisher and subscriber as the component's peers.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "gust/closed_loop/component_bus.hpp"
#include "gust/msgs/messages.hpp"

namespace gust::closed_loop {
namespace {

msg::Imu imu(double value) {
  msg::Imu m;
  m.linear_acceleration().x(value);
  return m;
}

// A component: counts its imu samples and timer ticks, and echoes every imu on "echo".
struct Echo {
  explicit Echo(Bus& bus) : out(bus.advertise<msg::Imu>("echo")) {
    bus.subscribe<msg::Imu>("imu", [this](const msg::Imu& m) {
      seen.push_back(m.linear_acceleration().x());
      out.publish(m);
    });
    bus.timer(10 * kNsPerMs, [this] { ++ticks; });
  }
  Publisher<msg::Imu> out;
  std::vector<double> seen;
  int ticks = 0;
};

TEST(ComponentBus, LossDropsTheGivenShareOfDeliveriesReproducibly) {
  auto run = [](uint64_t seed) {
    LockstepBus bus;
    ComponentBus view(bus, "estimator", seed);
    Echo echo(view);
    auto pub = bus.advertise<msg::Imu>("imu");
    view.set_loss("*", 0.1);  // imu is a sensor-class topic
    for (int i = 0; i < 10000; ++i) {
      pub.publish(imu(i));
      bus.run_for(kNsPerMs);
    }
    EXPECT_EQ(echo.seen.size() + view.dropped(), 10000u);
    return echo.seen;
  };
  const std::vector<double> a = run(7);
  EXPECT_NEAR(static_cast<double>(a.size()), 9000.0, 150.0);
  EXPECT_EQ(run(7), a);   // the same seed loses the same samples
  EXPECT_NE(run(8), a);
}

TEST(ComponentBus, LossOfOneTopicSparesTheOthersAndEnds) {
  LockstepBus bus;
  ComponentBus view(bus, "estimator", 1);
  Echo echo(view);
  auto pub = bus.advertise<msg::Imu>("imu");
  view.set_loss("odometry", 1.0);
  pub.publish(imu(1));
  bus.run_for(kNsPerMs);
  view.set_loss("imu", 1.0);
  pub.publish(imu(2));
  bus.run_for(kNsPerMs);
  view.set_loss("imu", 0.0);
  pub.publish(imu(3));
  bus.run_for(kNsPerMs);
  EXPECT_EQ(echo.seen, (std::vector<double>{1, 3}));
  EXPECT_EQ(view.dropped(), 1u);
}

TEST(ComponentBus, AFrozenComponentNeitherRunsNorPublishesAndGetsTheNewestSampleOnThaw) {
  LockstepBus bus;
  ComponentBus view(bus, "corridor", 1);
  Echo echo(view);
  auto pub = bus.advertise<msg::Imu>("imu");
  std::vector<double> echoed;
  bus.subscribe<msg::Imu>("echo", [&](const msg::Imu& m) { echoed.push_back(m.linear_acceleration().x()); });
  bus.run_until(50 * kNsPerMs);
  const int ticks_before = echo.ticks;
  EXPECT_EQ(ticks_before, 5);
  view.freeze();
  for (double v : {1.0, 2.0, 3.0}) {
    pub.publish(imu(v));
    bus.run_for(20 * kNsPerMs);
  }
  echo.out.publish(imu(99));  // a publication while frozen goes nowhere
  bus.run_for(kNsPerMs);
  EXPECT_TRUE(echo.seen.empty());
  EXPECT_EQ(echo.ticks, ticks_before);
  view.thaw();
  bus.run_for(15 * kNsPerMs);
  EXPECT_EQ(echo.seen, (std::vector<double>{3.0}));  // keep-last-1: only the newest
  EXPECT_EQ(echoed, (std::vector<double>{3.0}));
  EXPECT_GT(echo.ticks, ticks_before);
}

TEST(ComponentBus, AKilledComponentCanBeDestroyedWithSamplesInFlightAndRebuilt) {
  LockstepBus bus;
  auto pub = bus.advertise<msg::Imu>("imu");
  auto view = std::make_unique<ComponentBus>(bus, "mapping", 1);
  auto echo = std::make_unique<Echo>(*view);
  bus.set_latency("imu", 5 * kNsPerMs);
  pub.publish(imu(1));  // queued for the old component
  view->kill();
  echo.reset();  // destroyed while its delivery and its timer are still queued
  view.reset();
  view = std::make_unique<ComponentBus>(bus, "mapping", 2);
  echo = std::make_unique<Echo>(*view);
  pub.publish(imu(2));
  bus.run_for(50 * kNsPerMs);
  EXPECT_EQ(echo->seen, (std::vector<double>{2.0}));
  EXPECT_EQ(echo->ticks, 5);
}

}  // namespace
}  // namespace gust::closed_loop
