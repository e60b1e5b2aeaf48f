// gust_corridor as a user runs it (DDS domain ids 65-69): a bad config, and a
// reference_path from gust_topic pub turned into a corridor that gust_topic echo receives.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;

TEST(GustCorridor, BadConfigExitsTwoNamingTheKey) {
  ChildProcess corridor({GUST_CORRIDOR, "--config", GUST_SOURCE_DIR "/config/mapping.yaml", "--domain", "65"},
                        "corridor_bad.log");
  EXPECT_EQ(corridor.wait(20.0), 2) << corridor.output();
  EXPECT_NE(corridor.output().find("unknown key"), std::string::npos) << corridor.output();
}

// A 2 m straight path at z = 1: no map (require_map false), so the corridor comes from the
// local boxes.
std::string path_yaml() {
  std::string s = "{path_id: 7, goal_id: 1, dt: 0.1, samples: [";
  for (int i = 0; i <= 20; ++i) {
    if (i) s += ", ";
    s += "{t_ns: " + std::to_string(i * 100000000LL) + ", position: {x: " + std::to_string(0.1 * i) +
         ", y: 0.5, z: 1.0}}";
  }
  return s + "]}";
}

TEST(GustCorridor, PublishesACorridorForAPathFromAnotherProcess) {
  const std::string config = ::testing::TempDir() + "corridor_no_map.yaml";
  {
    std::ifstream in(GUST_SOURCE_DIR "/config/corridor.yaml");
    std::ofstream out(config);
    for (std::string line; std::getline(in, line);)
      out << (line.rfind("require_map:", 0) == 0 ? "require_map: false" : line) << "\n";
  }
  ChildProcess corridor({GUST_CORRIDOR, "--domain", "66", "--config", config}, "corridor_dds.log");
  ChildProcess echo({GUST_TOPIC, "--domain", "66", "echo", "corridor", "--count", "1", "--max-items", "40",
                     "--timeout", "40"},
                    "corridor_echo.log");
  ChildProcess pub({GUST_TOPIC, "--domain", "66", "pub", "reference_path", path_yaml(), "--rate", "2", "--count",
                    "80"},
                   "corridor_pub.log");
  ASSERT_EQ(echo.wait(45.0), 0) << echo.output() << "\n--- corridor:\n" << corridor.output() << "\n--- pub:\n"
                                << pub.output();
  const std::string out = echo.output();
  EXPECT_NE(out.find("path_id: 7"), std::string::npos) << out;
  EXPECT_NE(out.find("polytopes:"), std::string::npos) << out;
  EXPECT_NE(out.find("halfspaces:"), std::string::npos) << out;
  EXPECT_NE(out.find("normal:"), std::string::npos) << out;
  EXPECT_NE(out.find("offset:"), std::string::npos) << out;
  EXPECT_NE(out.find("sample_polytope:"), std::string::npos) << out;
  EXPECT_EQ(out.find("polytopes: []"), std::string::npos) << "a corridor, not a failure:\n" << out;
  pub.stop();
  corridor.stop();
  EXPECT_NE(corridor.output().find("corridor: stopped after"), std::string::npos) << corridor.output();
}

}  // namespace
