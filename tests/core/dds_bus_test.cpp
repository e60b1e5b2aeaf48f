// DdsBus across two processes and two participants (domain ids 10-19, see tests/README.md).
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "../common/child_process.hpp"
#include "../common/dds_spin.hpp"
#include "gust/core/dds_bus.hpp"
#include "gust/msgs/messages.hpp"

namespace gust {
namespace {

using testing::ChildProcess;
using testing::spin_for;

DdsBusOptions options(int domain) {
  DdsBusOptions o;
  o.domain_id = domain;
  o.profile_file = GUST_SOURCE_DIR "/config/dds/local.xml";
  return o;
}

TEST(DdsBus, TwoProcessesExchangeSamplesOnTheExecutorThread) {
  ChildProcess peer({GUST_DDS_PEER, "--domain", "10", "--dds-profile", GUST_SOURCE_DIR "/config/dds/local.xml",
                     "--mode", "echo"},
                    "dds_peer_echo.log");
  DdsBus bus(options(10));
  auto ping = bus.advertise<msg::TrajectorySetpoint>("ping");
  std::vector<double> got;
  std::thread::id handler_thread;
  bus.subscribe<msg::TrajectorySetpoint>("pong", [&](const msg::TrajectorySetpoint& m) {
    got.push_back(m.position().x());
    handler_thread = std::this_thread::get_id();
  });
  ASSERT_TRUE(spin_for(bus, 15.0, [&] { return ping.matched() > 0; })) << peer.output();
  // Let the peer's writer match our reader too before sending.
  spin_for(bus, 0.5, [] { return false; });
  for (int i = 0; i < 20; ++i) {
    msg::TrajectorySetpoint s;
    s.position().x(i);
    s.header().stamp_ns(bus.now());
    ping.publish(s);
    spin_for(bus, 0.02, [] { return false; });
  }
  ASSERT_TRUE(spin_for(bus, 10.0, [&] { return got.size() >= 20; })) << "got " << got.size();
  for (int i = 0; i < 20; ++i) EXPECT_EQ(got[i], 1000.0 + i);
  EXPECT_EQ(handler_thread, std::this_thread::get_id());
  EXPECT_EQ(bus.resolve("ping"), "uav1/ping");
}

TEST(DdsBus, LateJoinerGetsTheLatchedGoal) {
  ChildProcess peer({GUST_DDS_PEER, "--domain", "11", "--mode", "latch"}, "dds_peer_latch.log");
  // The peer publishes before we exist; transient-local must still deliver it.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  DdsBus bus(options(11));
  double x = 0;
  bus.subscribe<msg::Goal>("goal", [&](const msg::Goal& g) { x = g.x(); });
  EXPECT_TRUE(spin_for(bus, 15.0, [&] { return x != 0; })) << peer.output();
  EXPECT_EQ(x, 42.0);
}

TEST(DdsBus, DiscoverySeesTheTopicsOfAnotherProcess) {
  ChildProcess peer({GUST_DDS_PEER, "--domain", "12", "--mode", "echo"}, "dds_peer_disc.log");
  DdsBus bus(options(12));
  auto has = [&](const std::string& name, const std::string& type) {
    for (const auto& t : bus.discovered_topics())
      if (t.name == name && t.type == type) return true;
    return false;
  };
  EXPECT_TRUE(spin_for(bus, 15.0, [&] {
    return has("uav1/pong", "gust::msg::TrajectorySetpoint") && has("uav1/goal", "gust::msg::Goal") &&
           has("uav1/ping", "gust::msg::TrajectorySetpoint");
  }));
}

TEST(DdsBus, WaitForAcknowledgmentsReturnsOnceTheReaderHasTheSample) {
  DdsBus writer_bus(options(16));
  auto events = writer_bus.advertise<msg::SimEvent>("sim_events");
  // No reader matched: nothing to wait for.
  EXPECT_TRUE(events.wait_for_acknowledgments(kNsPerSec));
  DdsBus reader_bus(options(16));
  std::vector<std::string> got;
  reader_bus.subscribe<msg::SimEvent>("sim_events", [&](const msg::SimEvent& e) { got.push_back(e.description()); });
  ASSERT_TRUE(spin_for(writer_bus, 15.0, [&] { return events.matched() > 0; }));
  msg::SimEvent e;
  e.kind(msg::SIM_FINISHED);
  e.description("done");
  events.publish(e);
  EXPECT_TRUE(events.wait_for_acknowledgments(2 * kNsPerSec));
  // Acknowledged means in the reader's queue: the next spin hands it over.
  reader_bus.spin_once(10 * kNsPerMs);
  spin_for(reader_bus, 2.0, [&] { return !got.empty(); });
  EXPECT_EQ(got, std::vector<std::string>{"done"});
}

TEST(DdsBus, TimersRunAtTheirPeriod) {
  DdsBus bus(options(13));
  int ticks = 0;
  bus.timer(10 * kNsPerMs, [&] { ++ticks; });
  spin_for(bus, 0.5, [] { return false; });
  EXPECT_GE(ticks, 35);  // 50 nominal; a loaded CI machine may be late, never early
  EXPECT_LE(ticks, 51);
}

TEST(DdsBus, BadOptionsAreRejectedWithTheCause) {
  DdsBusOptions o;
  o.domain_id = 300;
  try {
    DdsBus bus(o);
    FAIL() << "domain 300 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("domain id 300 is out of range"), std::string::npos);
  }
  o.domain_id = 14;
  o.profile_file = "/nonexistent/profile.xml";
  try {
    DdsBus bus(o);
    FAIL() << "missing profile accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'/nonexistent/profile.xml' cannot be opened"), std::string::npos);
  }
  const std::string bad = "bad_profile.xml";
  std::ofstream(bad) << "<dds><profiles><participant profile_name=\"x\"><rtps><bogus>";
  o.profile_file = bad;
  try {
    DdsBus bus(o);
    FAIL() << "corrupt profile accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("not a valid Fast DDS XML profiles file"), std::string::npos);
  }
}

// Under a discovery server (ROS_DISCOVERY_SERVER) a plain participant learns only the
// endpoints matching its own; one with discover_all_endpoints (gust_topic) learns them all.
TEST(DdsBus, UnderADiscoveryServerAToolSeesEveryEndpoint) {
  const char* server_binary = "/usr/bin/fast-discovery-server";
  if (access(server_binary, X_OK) != 0)
    FAIL() << server_binary << " not found: scripts/setup installs it (Debian fastdds-tools)";
  // A port of this process (parallel runs), on the loopback only.
  const std::string address = "127.0.0.1:" + std::to_string(30000 + getpid() % 2000);
  ChildProcess server({server_binary, "-i", "0", "-l", "127.0.0.1", "-p", address.substr(address.find(':') + 1)},
                      "dds_discovery_server.log");
  for (int i = 0; i < 100 && server.output().find("Server is running") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_NE(server.output().find("Server is running"), std::string::npos) << server.output();
  setenv("ROS_DISCOVERY_SERVER", address.c_str(), 1);
  DdsBus writer_bus(options(15));
  auto ping = writer_bus.advertise<msg::TrajectorySetpoint>("ping");
  DdsBusOptions tool_options = options(15);
  tool_options.discover_all_endpoints = true;
  DdsBus tool(tool_options);
  DdsBus plain(options(15));
  auto sees_ping = [](const DdsBus& bus) {
    for (const auto& t : bus.discovered_topics())
      if (t.name == "uav1/ping" && t.writers > 0) return true;
    return false;
  };
  EXPECT_TRUE(spin_for(tool, 15.0, [&] { return sees_ping(tool); })) << server.output();
  spin_for(plain, 2.0, [] { return false; });
  EXPECT_FALSE(sees_ping(plain)) << "a plain client saw an endpoint that matches none of its own";
  unsetenv("ROS_DISCOVERY_SERVER");
}

// Issue 17: a process started with --wire ros2 is on the wire under ROS 2's names
// (domain 120, the ROS 2 range of tests/README.md): a gust-named bus sees its topics as
// "rt/uav1/..." of "gust_msgs::msg::dds_::<Type>_", and a ros2-named bus exchanges samples
// with it (same CDR, the type support registered under the ROS name).
TEST(DdsBus, AProcessStartedWithWireRos2IsSeenUnderTheRosNames) {
  ChildProcess peer({GUST_DDS_PEER, "--domain", "120", "--dds-profile", GUST_SOURCE_DIR "/config/dds/local.xml",
                     "--mode", "echo", "--wire", "ros2"},
                    "dds_peer_ros2.log");
  DdsBus observer(options(120));
  DdsBusOptions ros_options = options(120);
  ros_options.wire = WireNaming::kRos2;
  DdsBus bus(ros_options);
  auto seen = [&](const std::string& name, const std::string& type) {
    for (const auto& t : observer.discovered_topics())
      if (t.name == name && t.type == type && t.writers + t.readers > 0) return true;
    return false;
  };
  EXPECT_TRUE(spin_for(observer, 15.0, [&] {
    return seen("rt/uav1/pong", "gust_msgs::msg::dds_::TrajectorySetpoint_") &&
           seen("rt/uav1/ping", "gust_msgs::msg::dds_::TrajectorySetpoint_") &&
           seen("rt/uav1/goal", "gust_msgs::msg::dds_::Goal_");
  })) << peer.output();
  for (const auto& t : observer.discovered_topics()) {
    EXPECT_NE(t.name, "uav1/pong") << "the peer also used Gust's naming";
    EXPECT_TRUE(gust_name_from_wire(t.name, t.type)) << t.name << " " << t.type;
  }
  EXPECT_EQ(bus.wire_topic("uav1/ping", message_type<msg::TrajectorySetpoint>()), "rt/uav1/ping");

  auto ping = bus.advertise<msg::TrajectorySetpoint>("ping");
  std::vector<double> got;
  bus.subscribe<msg::TrajectorySetpoint>("pong", [&](const msg::TrajectorySetpoint& m) { got.push_back(m.position().x()); });
  ASSERT_TRUE(spin_for(bus, 15.0, [&] { return ping.matched() > 0; })) << peer.output();
  spin_for(bus, 0.5, [] { return false; });
  for (int i = 0; i < 5; ++i) {
    msg::TrajectorySetpoint s;
    s.position().x(i);
    ping.publish(s);
    spin_for(bus, 0.02, [] { return false; });
  }
  ASSERT_TRUE(spin_for(bus, 10.0, [&] { return got.size() >= 5; })) << "got " << got.size();
  for (int i = 0; i < 5; ++i) EXPECT_EQ(got[i], 1000.0 + i);
}

TEST(DdsBus, AMalformedDiscoveryServerListIsRejectedWithTheValue) {
  setenv("ROS_DISCOVERY_SERVER", "10.0.0.1:99999", 1);
  DdsBusOptions o = options(17);
  o.discover_all_endpoints = true;
  try {
    DdsBus bus(o);
    FAIL() << "port 99999 accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("ROS_DISCOVERY_SERVER='10.0.0.1:99999' is not a list of discovery servers"),
              std::string::npos)
        << e.what();
  }
  unsetenv("ROS_DISCOVERY_SERVER");
}

}  // namespace
}  // namespace gust
