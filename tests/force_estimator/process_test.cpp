// gust_force_estimator as a user runs it: a bad config, and gust_sim (payload scenario,
// real time) + gust_force_estimator as separate processes on one DDS domain, the force
// read back by a third process (gust_topic echo). DDS domain ids 50-59.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include "../common/child_process.hpp"

namespace {

using gust::testing::ChildProcess;
const std::string kScenarios = GUST_SOURCE_DIR "/config/scenarios/";

struct EchoedForce {
  double x = 0, y = 0, z = 0;
  bool valid = false;
};

// The `force:` block and `valid:` of every YAML document gust_topic printed.
std::vector<EchoedForce> parse_forces(const std::string& out) {
  std::vector<EchoedForce> r;
  for (size_t p = out.find("\nforce:\n"); p != std::string::npos; p = out.find("\nforce:\n", p + 1)) {
    EchoedForce f;
    if (std::sscanf(out.c_str() + p, "\nforce:\n  x: %lf\n  y: %lf\n  z: %lf", &f.x, &f.y, &f.z) != 3) continue;
    const size_t v = out.find("\nvalid: ", p);
    f.valid = v != std::string::npos && out.compare(v, 13, "\nvalid: true\n") == 0;
    r.push_back(f);
  }
  return r;
}

bool wait_for(const ChildProcess& p, const std::string& text, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (p.output().find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

TEST(GustForceEstimator, BadConfigExitsTwoNamingTheKey) {
  ChildProcess fe({GUST_FORCE_ESTIMATOR, "--config", kScenarios + "hover.yaml", "--domain", "51"}, "fe_bad.log");
  EXPECT_EQ(fe.wait(20.0), 2) << fe.output();
  EXPECT_NE(fe.output().find("unknown key 'name'"), std::string::npos) << fe.output();
}

// The payload scenario's 0.19 kg on a 1.13 kg vehicle is -1.65 m/s^2 on world z for a
// model with the nominal mass; the estimator gets that vehicle's mass.
TEST(GustSimForceEstimator, EstimatesThePayloadForceAcrossProcesses) {
  const std::string config = "fe_payload.yaml";
  std::ofstream(config) << "estimator:\n  vehicle:\n    mass_kg: 1.13\n";
  ChildProcess sim({GUST_SIM, "--scenario", kScenarios + "payload.yaml", "--domain", "50", "--duration", "15"},
                   "fe_sim.log");
  ChildProcess fe({GUST_FORCE_ESTIMATOR, "--domain", "50", "--config", config}, "fe_process.log");
  // Echo once the estimate is usable (the first keyframes are INITIALIZING).
  ASSERT_TRUE(wait_for(fe, "status initializing -> ok", 12.0)) << fe.output() << "\n--- sim:\n" << sim.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ChildProcess echo({GUST_TOPIC, "--domain", "50", "echo", "external_force", "--count", "3", "--timeout", "10"},
                    "fe_echo.log");
  ASSERT_EQ(echo.wait(15.0), 0) << echo.output() << "\n--- estimator:\n" << fe.output();
  const auto forces = parse_forces(echo.output());
  ASSERT_EQ(forces.size(), 3u) << echo.output();
  for (const auto& f : forces) {
    EXPECT_TRUE(f.valid) << echo.output();
    EXPECT_NEAR(f.z, -1.65, 0.5) << echo.output();
    EXPECT_NEAR(f.x, 0.0, 0.5) << echo.output();
    EXPECT_NEAR(f.y, 0.0, 0.5) << echo.output();
  }
  fe.stop();
  const std::string log = fe.output();
  EXPECT_NE(log.find("force_estimator: stopped after"), std::string::npos) << log;
  EXPECT_NE(log.find("0 inputs dropped"), std::string::npos) << log;
}

}  // namespace
