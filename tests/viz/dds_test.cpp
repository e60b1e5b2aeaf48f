// gust_viz in DDS mode (domain 96): topics published by gust_topic reach the scene that the
// server hands out (GET /scene.json), the built page is served, SIGTERM ends it cleanly.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <regex>
#include <thread>

#include "../common/child_process.hpp"

using gust::testing::ChildProcess;

namespace {

// GET over a plain socket; "" when the connection fails.
std::string http_get(int port, const std::string& target) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string out;
  if (connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0) {
    const std::string req = "GET " + target + " HTTP/1.0\r\nHost: localhost\r\n\r\n";
    if (write(fd, req.data(), req.size()) == static_cast<ssize_t>(req.size())) {
      char buf[4096];
      for (ssize_t n; (n = read(fd, buf, sizeof(buf))) > 0;) out.append(buf, static_cast<size_t>(n));
    }
  }
  close(fd);
  return out;
}

// Polls `f` every 100 ms until it returns true or `timeout_s` passed.
template <class F>
bool eventually(double timeout_s, F f) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return f();
}

}  // namespace

TEST(GustVizDds, TopicsReachTheSceneAndThePageIsServed) {
  ChildProcess viz({GUST_VIZ, "--domain", "96", "--port", "0", "--scenario",
                    GUST_SOURCE_DIR "/config/scenarios/wind_corridor.yaml"},
                   "viz_dds.log");
  int port = 0;
  ASSERT_TRUE(eventually(20.0, [&] {
    std::smatch m;
    const std::string out = viz.output();
    if (!std::regex_search(out, m, std::regex("gust_viz: http://127\\.0\\.0\\.1:([0-9]+)/"))) return false;
    port = std::stoi(m[1]);
    return true;
  })) << viz.output();

  ChildProcess status({GUST_TOPIC, "--domain", "96", "pub", "planner_status",
                       "{state: PLANNER_HOLD, reason: dds test, replans: 2}", "--rate", "5", "--count", "100"},
                      "viz_dds_status.log");
  ChildProcess odom({GUST_TOPIC, "--domain", "96", "pub", "odometry",
                     "{position: {x: 1.5, y: -2, z: 3}, orientation: {w: 1, x: 0, y: 0, z: 0}}", "--rate", "20",
                     "--count", "400"},
                    "viz_dds_odom.log");
  std::string scene;
  EXPECT_TRUE(eventually(30.0, [&] {
    scene = http_get(port, "/scene.json");
    return scene.find("\"state\":\"HOLD\"") != std::string::npos &&
           scene.find("\"p\":[1.5,-2,3]") != std::string::npos;
  })) << scene << "\n" << viz.output();
  EXPECT_NE(scene.find("\"reason\":\"dds test\""), std::string::npos) << scene;
  EXPECT_NE(scene.find("\"replans\":2"), std::string::npos) << scene;
  // The scenario's wind zone and name.
  EXPECT_NE(scene.find("{\"name\":\"wind\",\"min\":[5,-6,-1],\"max\":[12,6,4],\"force\":[0,1,0]}"),
            std::string::npos)
      << scene;
  EXPECT_NE(scene.find("wind_corridor (DDS domain 96)"), std::string::npos) << scene;

  const std::string page = http_get(port, "/");
  EXPECT_EQ(page.rfind("HTTP/1.1 200 OK", 0), 0u) << page;
  EXPECT_NE(page.find("gust_viz"), std::string::npos);

  status.stop();
  odom.stop();
  EXPECT_EQ(viz.stop(), 0) << viz.output();
  EXPECT_NE(viz.output().find("gust_viz: stopped after"), std::string::npos) << viz.output();
}

TEST(GustVizDds, BadOptionsExitWithTwo) {
  ChildProcess bad_force({GUST_VIZ, "--port", "0", "--zone-force", "1,2", "--domain", "97"}, "viz_bad_force.log");
  EXPECT_EQ(bad_force.wait(20.0), 2) << bad_force.output();
  EXPECT_NE(bad_force.output().find("--zone-force: '1,2' is not 'x,y,z'"), std::string::npos) << bad_force.output();
  ChildProcess bad_config({GUST_VIZ, "--port", "0", "--config", GUST_SOURCE_DIR "/tests/viz/bad_viz.yaml",
                           "--domain", "97"},
                          "viz_bad_config.log");
  EXPECT_EQ(bad_config.wait(20.0), 2) << bad_config.output();
  EXPECT_NE(bad_config.output().find("map_hz"), std::string::npos) << bad_config.output();
}
