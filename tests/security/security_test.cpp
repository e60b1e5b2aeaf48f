// DDS-Security on real processes (docs/security.md): a keystore written by
// scripts/security into the test folder, gust_topic and the component apps with
// --security. Domains 102-104 (tests/README.md).
//   - a participant without a certificate sees no data of the certified ones, and its
//     goal never reaches the frontend's identity; a certified mission's goal does;
//   - an identity without permission to publish trajectory_setpoint cannot create the
//     writer, and one that forged its permissions (signed by its own CA) is refused by
//     the vehicle's identity: nothing reaches it; the nmpc identity's setpoint does;
//   - a tampered permissions or governance file, a missing key, a key of another
//     identity, an unknown identity stop the app at start with exit 2 naming the file
//     and the problem.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../common/child_process.hpp"
#include "keystore.hpp"

namespace {

using gust::testing::ChildProcess;
using gust::testing::make_keystore;

const std::string kApps = GUST_APPS_DIR;
const std::string kTopic = kApps + "/gust_topic";

// Waits until `part` is in the process's output or timeout_s passed.
bool wait_for(const ChildProcess& p, const std::string& part, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (p.output().find(part) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return p.output().find(part) != std::string::npos;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  const size_t at = s.find(from);
  if (at == std::string::npos) throw std::runtime_error("'" + from + "' not found");
  return s.replace(at, from.size(), to);
}

class Security : public ::testing::Test {
 protected:
  // A failure to make the keystore fails every test (an exception here would only skip them).
  static void SetUpTestSuite() {
    try {
      keys_ = make_keystore("security_test_keystore");
    } catch (const std::exception& e) {
      keystore_error_ = e.what();
    }
  }
  void SetUp() override { ASSERT_TRUE(keystore_error_.empty()) << keystore_error_; }
  static std::string keys_, keystore_error_;
};
std::string Security::keys_, Security::keystore_error_;

TEST_F(Security, AParticipantWithoutACertificateSeesNoDataAndItsGoalNeverReachesTheFrontend) {
  // The frontend's identity listens for goals; an eavesdropper without a certificate too.
  ChildProcess frontend({kTopic, "--domain", "102", "--security", keys_, "--identity", "frontend", "echo", "goal"},
                        "nocert_frontend.log");
  ChildProcess eavesdropper({kTopic, "--domain", "102", "echo", "goal"}, "nocert_eavesdropper.log");
  std::this_thread::sleep_for(std::chrono::seconds(1));
  // The intruder publishes first: without a certificate it only reaches the eavesdropper.
  ChildProcess intruder({kTopic, "--domain", "102", "pub", "goal", "{id: 666, x: 6.66}", "--wait", "4"},
                        "nocert_intruder.log");
  ASSERT_EQ(intruder.wait(30), 0) << intruder.output();
  ChildProcess mission({kTopic, "--domain", "102", "--security", keys_, "pub", "goal", "{id: 7, x: 7.5}", "--wait", "10"},
                       "nocert_mission.log");
  ASSERT_EQ(mission.wait(30), 0) << mission.output();
  EXPECT_TRUE(wait_for(frontend, "id: 7", 10)) << "the certified mission's goal reaches the frontend\n"
                                               << frontend.output();
  std::this_thread::sleep_for(std::chrono::seconds(1));
  frontend.stop();
  eavesdropper.stop();
  EXPECT_EQ(frontend.output().find("id: 666"), std::string::npos) << frontend.output();
  EXPECT_EQ(eavesdropper.output().find("id: 7\n"), std::string::npos) << "the eavesdropper saw the mission's goal\n"
                                                                     << eavesdropper.output();
  // Between the two participants without certificates, plain DDS works: the test could see.
  EXPECT_NE(eavesdropper.output().find("id: 666"), std::string::npos) << eavesdropper.output();
}

TEST_F(Security, AnIdentityWithoutPermissionToPublishSetpointsIsRefused) {
  // The vehicle's identity (sim) listens for setpoints.
  ChildProcess vehicle({kTopic, "--domain", "103", "--security", keys_, "--identity", "sim", "echo",
                        "trajectory_setpoint"},
                       "setpoint_vehicle.log");
  std::this_thread::sleep_for(std::chrono::seconds(1));

  // The mission and the viewer may not publish setpoints: their writer is not created.
  for (const char* identity : {"mission", "viz"}) {
    ChildProcess p({kTopic, "--domain", "103", "--security", keys_, "--identity", identity, "pub",
                    "trajectory_setpoint", "{source_id: nmpc, thrust: 6.66}", "--wait", "2"},
                   std::string("setpoint_") + identity + ".log");
    EXPECT_EQ(p.wait(30), 2) << p.output();
    EXPECT_NE(p.output().find("cannot create writer on 'uav1/trajectory_setpoint' (DDS-Security is on: the usual "
                              "cause is that identity '" +
                              std::string(identity) + "' is not permitted to publish it"),
              std::string::npos)
        << p.output();
  }

  // A certified mission that forged its permissions, signed by a CA of its own, passes its
  // own checks (raw Fast DDS properties in an XML profile), but the vehicle verifies the
  // permissions against the domain's CA and refuses it.
  const std::string forger = make_keystore("security_test_forger", "--identities mission");
  const std::string forged = forger + "/forged_permissions.xml";
  write(forged, replaced(read(keys_ + "/mission/permissions.xml"), "<topic>*/goal</topic>",
                         "<topic>*/goal</topic><topic>*/trajectory_setpoint</topic>"));
  ASSERT_EQ(std::system(("openssl smime -sign -text -in '" + forged + "' -out '" + forged + ".p7s' -signer '" + forger +
                         "/ca.pem' -inkey '" + forger + "/ca.key'")
                            .c_str()),
            0);
  auto property = [](const std::string& name, const std::string& value) {
    return "<property><name>" + name + "</name><value>" + value + "</value></property>";
  };
  const std::string profile = forger + "/profile.xml";
  write(profile,
        "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\"><profiles>"
        "<participant profile_name=\"gust_participant\"><rtps><propertiesPolicy><properties>" +
            property("dds.sec.auth.plugin", "builtin.PKI-DH") +
            property("dds.sec.auth.builtin.PKI-DH.identity_ca", "file://" + keys_ + "/ca.pem") +
            property("dds.sec.auth.builtin.PKI-DH.identity_certificate", "file://" + keys_ + "/mission/cert.pem") +
            property("dds.sec.auth.builtin.PKI-DH.private_key", "file://" + keys_ + "/mission/key.pem") +
            property("dds.sec.access.plugin", "builtin.Access-Permissions") +
            property("dds.sec.access.builtin.Access-Permissions.permissions_ca", "file://" + forger + "/ca.pem") +
            property("dds.sec.access.builtin.Access-Permissions.governance", "file://" + forger + "/governance.p7s") +
            property("dds.sec.access.builtin.Access-Permissions.permissions", "file://" + forged + ".p7s") +
            property("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC") +
            "</properties></propertiesPolicy></rtps></participant></profiles></dds>\n");
  ChildProcess rogue({kTopic, "--domain", "103", "--dds-profile", profile, "pub", "trajectory_setpoint",
                      "{source_id: nmpc, thrust: 6.66}", "--wait", "6", "--rate", "20", "--count", "40"},
                     "setpoint_forged.log");
  ASSERT_EQ(rogue.wait(40), 0) << "the forger's own participant accepts its permissions\n" << rogue.output();
  EXPECT_NE(rogue.output().find("no subscriber on uav1/trajectory_setpoint yet"), std::string::npos)
      << "the vehicle matched the forger\n"
      << rogue.output();

  // The nmpc identity may: its setpoint arrives (the channel works).
  ChildProcess nmpc({kTopic, "--domain", "103", "--security", keys_, "--identity", "nmpc", "pub",
                     "trajectory_setpoint", "{source_id: nmpc, thrust: 9.81}", "--wait", "10"},
                    "setpoint_nmpc.log");
  ASSERT_EQ(nmpc.wait(30), 0) << nmpc.output();
  EXPECT_TRUE(wait_for(vehicle, "thrust: 9.81", 10)) << vehicle.output();
  vehicle.stop();
  EXPECT_EQ(vehicle.output().find("6.66"), std::string::npos) << "a refused setpoint reached the vehicle\n"
                                                              << vehicle.output();
}

// A copy of the keystore whose files the test may damage.
std::string copy_of(const std::string& keys, const std::string& name) {
  const std::string dir = std::filesystem::absolute(name).string();
  std::filesystem::remove_all(dir);
  std::filesystem::copy(keys, dir, std::filesystem::copy_options::recursive);
  return dir;
}

void expect_refused_at_start(const std::vector<std::string>& argv, const std::string& log,
                             const std::string& message) {
  ChildProcess p(argv, log);
  EXPECT_EQ(p.wait(30), 2) << p.output();
  EXPECT_NE(p.output().find(message), std::string::npos) << "expected: " << message << "\n" << p.output();
}

TEST_F(Security, ATamperedPermissionsFileIsRejectedAtStartNamingTheFile) {
  const std::string dir = copy_of(keys_, "security_tampered_keystore");
  // The mission grants itself setpoints in its signed permissions: the signature no longer holds.
  const std::string p7s = dir + "/mission/permissions.p7s";
  write(p7s, replaced(read(p7s), "<topic>*/goal</topic>", "<topic>*/trajectory_setpoint</topic>"));
  const std::string why = ": its signature does not verify against the CA (the document was changed after it was "
                          "signed, or another CA signed it)";
  expect_refused_at_start({kTopic, "--domain", "104", "--security", dir, "pub", "trajectory_setpoint", "{}"},
                          "tampered_topic.log", "DDS-Security keystore file " + p7s + why);
  // The same through the environment, for a component app.
  const std::string nmpc_p7s = dir + "/nmpc/permissions.p7s";
  write(nmpc_p7s, replaced(read(nmpc_p7s), "<topic>*/corridor</topic>", "<topic>*/goal</topic>"));
  setenv("GUST_SECURITY_DIR", dir.c_str(), 1);
  expect_refused_at_start({kApps + "/gust_nmpc", "--domain", "104", "--config", GUST_SOURCE_DIR "/config/nmpc.yaml"},
                          "tampered_nmpc.log", "DDS-Security keystore file " + nmpc_p7s + why);
  unsetenv("GUST_SECURITY_DIR");
  // The governance too.
  const std::string gov = dir + "/governance.p7s";
  write(gov, replaced(read(gov), "<data_protection_kind>ENCRYPT", "<data_protection_kind>NONE"));
  expect_refused_at_start({kTopic, "--domain", "104", "--security", dir, "--identity", "record", "echo", "goal"},
                          "tampered_governance.log", "DDS-Security keystore file " + gov + why);
}

TEST_F(Security, AMissingOrForeignKeyAndAnUnknownIdentityStopTheAppAtStart) {
  const std::string dir = copy_of(keys_, "security_broken_keystore");
  std::filesystem::remove(dir + "/corridor/key.pem");
  expect_refused_at_start({kApps + "/gust_corridor", "--domain", "104", "--security", dir}, "missing_key.log",
                          "DDS-Security keystore file " + dir + "/corridor/key.pem: does not exist");
  std::filesystem::copy_file(dir + "/viz/key.pem", dir + "/mapping/key.pem",
                             std::filesystem::copy_options::overwrite_existing);
  expect_refused_at_start({kApps + "/gust_mapping", "--domain", "104", "--security", dir}, "foreign_key.log",
                          "DDS-Security keystore file " + dir + "/mapping/key.pem: is not the key of " + dir +
                              "/mapping/cert.pem");
  expect_refused_at_start({kTopic, "--domain", "104", "--security", dir, "--identity", "pilot", "list"},
                          "unknown_identity.log", "DDS-Security identity 'pilot': no folder " + dir + "/pilot");
  expect_refused_at_start({kTopic, "--domain", "104", "--security", dir + "/none", "list"}, "no_keystore.log",
                          "DDS-Security keystore " + dir + "/none: is not a directory");
  expect_refused_at_start({kTopic, "--domain", "104", "--identity", "nmpc", "list"}, "identity_alone.log",
                          "--identity nmpc needs --security DIR (or GUST_SECURITY_DIR)");
}

TEST(SecurityScript, WritesOnePermissionsFilePerIdentityWithLeastPrivilege) {
  const std::string keys = make_keystore("security_script_keystore", "--days 30");
  for (const char* id : {"mapping", "force_estimator", "frontend", "corridor", "nmpc", "px4", "ros2_bridge", "sim",
                         "mission", "record", "replay", "viz"})
    for (const char* f : {"cert.pem", "key.pem", "permissions.xml", "permissions.p7s"})
      EXPECT_TRUE(std::filesystem::is_regular_file(keys + "/" + id + "/" + f)) << id << "/" << f;
  const auto publishes = [&](const std::string& id) {
    const std::string x = read(keys + "/" + id + "/permissions.xml");
    return x.substr(0, x.find("<subscribe>"));
  };
  EXPECT_NE(publishes("nmpc").find("<topic>*/trajectory_setpoint</topic>"), std::string::npos);
  EXPECT_NE(publishes("nmpc").find("<topic>rt/*/trajectory_setpoint</topic>"), std::string::npos) << "--wire ros2";
  for (const char* id : {"mapping", "force_estimator", "frontend", "corridor", "px4", "ros2_bridge", "sim", "mission",
                         "record", "viz"})
    EXPECT_EQ(publishes(id).find("trajectory_setpoint"), std::string::npos) << id;
  // Only gust_px4 commands PX4 (rt/fmu/in/*: trajectory_setpoint, vehicle_command ...).
  EXPECT_NE(publishes("px4").find("<topic>rt/fmu/in/*</topic>"), std::string::npos);
  for (const char* id : {"mapping", "force_estimator", "frontend", "corridor", "nmpc", "ros2_bridge", "mission",
                         "record", "viz"})
    EXPECT_EQ(publishes(id).find("fmu/in"), std::string::npos) << id;
  EXPECT_NE(publishes("mission").find("<topic>*/goal</topic>"), std::string::npos);
  EXPECT_NE(publishes("ros2_bridge").find("<topic>*/goal</topic>"), std::string::npos) << "rviz2's goal tool";
  for (const char* id : {"mapping", "force_estimator", "frontend", "corridor", "nmpc", "px4", "sim", "record", "viz"})
    EXPECT_EQ(publishes(id).find("goal"), std::string::npos) << id;
  EXPECT_EQ(publishes("record").find("<publish>"), std::string::npos) << "the recorder only subscribes";
  EXPECT_NE(read(keys + "/governance.xml").find("<allow_unauthenticated_participants>false"), std::string::npos);
  // Re-running keeps the CA and reissues the identities.
  const std::string ca = read(keys + "/ca.pem");
  const std::string cert = read(keys + "/nmpc/cert.pem");
  ASSERT_EQ(std::system(("'" GUST_SOURCE_DIR "/scripts/security' '" + keys + "' > /dev/null").c_str()), 0);
  EXPECT_EQ(read(keys + "/ca.pem"), ca);
  EXPECT_NE(read(keys + "/nmpc/cert.pem"), cert);
  EXPECT_NE(std::system(("'" GUST_SOURCE_DIR "/scripts/security' '" + keys + "' --identities pilot 2> /dev/null").c_str()),
            0);
  // --help prints the usage and writes nothing; an option where the folder goes is refused.
  const std::string script = GUST_SOURCE_DIR "/scripts/security";
  ChildProcess help({script, "--help"}, "security_script_help.log");
  EXPECT_EQ(help.wait(10.0), 0);
  EXPECT_NE(help.output().find("scripts/security DIR [--days N]"), std::string::npos) << help.output();
  EXPECT_FALSE(std::filesystem::exists("--help"));
  ChildProcess option_first({script, "--days", "3"}, "security_script_option_first.log");
  EXPECT_EQ(option_first.wait(10.0), 2);
  EXPECT_NE(option_first.output().find("the first argument is the keystore folder, got '--days'"), std::string::npos)
      << option_first.output();
}

}  // namespace
