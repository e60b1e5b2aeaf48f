// DdsBus: the Bus on Fast DDS 2.9, for real processes.
//
// One DomainParticipant per bus, created from an XML profile when one is given
// (`profile_file`, else the file named by FASTRTPS_DEFAULT_PROFILES_FILE; Fast DDS
// only reads XML when profiles are loaded explicitly, which this class does). Profile
// names used when present: participant "gust_participant", writer "gust_writer",
// reader "gust_reader" (transports, segment sizes, reliability timings); the QoS class
// of each topic then sets reliability, durability and history on top, and a type with
// exclusive ownership (Bus: Ownership) sets EXCLUSIVE_OWNERSHIP on its topic, readers
// and writers, OWNERSHIP_STRENGTH (TopicSpec::ownership_strength) on writers and its
// ownership_deadline as DEADLINE on readers and writers.
// Topic names are put under the vehicle namespace ("uav1/imu"); `wire` chooses how topics
// and types are named on the wire (gust/core/wire_naming.hpp): kGust "uav1/imu" of type
// "gust::msg::Imu", kRos2 "rt/uav1/imu" of type "gust_msgs::msg::dds_::Imu_" (ROS 2's
// naming; the type support is registered under that name, the CDR layout is the same).
// Topics of standard ROS 2 types ("sensor_msgs::msg::dds_::Imu_") are "rt/..." in both.
// Listener threads only move samples into a queue; spin() is the executor: it runs
// every handler and timer, in order, on the calling thread. now() is the wall clock
// (system_clock, ns since the Unix epoch), so stamps are comparable across hosts.
//
// DDS-Security (docs/security.md): with `security_dir` set, the participant uses Fast
// DDS's builtin plugins, PKI-DH authentication, Access-Permissions access control and
// AES-GCM-GMAC cryptography, with the keystore scripts/security writes (the files:
// gust/core/dds_security.hpp). The keystore is checked first (check_keystore), and a
// participant Fast DDS still refuses is reported with Fast DDS's errors: both throw
// SecurityError (a ConfigError: the apps exit 2) naming the file and the problem.
// Writers and readers the permissions do not allow fail to be created (runtime_error
// naming the topic and the identity).
//
// Discovery server (docs/deployment.md): with ROS_DISCOVERY_SERVER set, Fast DDS makes
// the participant a client of those servers, which learns only the endpoints matching
// its own. `discover_all_endpoints` (gust_topic: list, healthchecks) makes it a super
// client of the same servers instead, which learns every endpoint of the domain; a
// malformed ROS_DISCOVERY_SERVER then throws naming the value.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gust/core/bus.hpp"
#include "gust/core/dds_security.hpp"
#include "gust/core/wire_naming.hpp"

namespace gust {

struct DdsBusOptions {
  int domain_id = 0;                 // DDS domain, [0, 232]
  std::string vehicle = "uav1";      // topic namespace
  std::string profile_file;          // XML profiles file; "" -> FASTRTPS_DEFAULT_PROFILES_FILE
  std::string participant_name = "gust";
  std::string security_dir;          // DDS-Security keystore; "" -> security off
  std::string security_identity;     // the identity folder in security_dir (required with it)
  bool discover_all_endpoints = false;  // under a discovery server: a super client (tools)
  WireNaming wire = WireNaming::kGust;  // topic and type names on the wire
};


struct DiscoveredTopic {
  std::string name;
  std::string type;
  int writers = 0;
  int readers = 0;
};

class DdsBus final : public Bus {
 public:
  // Throws std::runtime_error naming the problem (bad profile file, domain id,
  // participant creation failed).
  explicit DdsBus(const DdsBusOptions& options);
  ~DdsBus() override;

  void timer(TimeNs period, std::function<void()> handler) override;
  TimeNs now() const override;
  std::unique_ptr<ErasedPublisher> advertise_untyped(const TopicSpec& spec) override;
  void subscribe_untyped(const TopicSpec& spec, ErasedHandler handler) override;

  // Executor: runs handlers and timers until stop() is called or *external_stop
  // becomes true (checked at least every 50 ms; a signal handler may set it).
  void spin(const std::atomic<bool>* external_stop = nullptr);
  // Runs what is ready, waiting at most max_wait for something; returns items run.
  int spin_once(TimeNs max_wait);
  void stop();

  // Topics seen on the domain through discovery (remote and local endpoints), with their
  // names as on the wire (gust_name_from_wire gives Gust's names of either naming).
  std::vector<DiscoveredTopic> discovered_topics() const;
  const DdsBusOptions& options() const { return options_; }
  // The wire name of a resolved topic carrying `type` (wire_topic_name with options().wire).
  std::string wire_topic(const std::string& resolved_topic, const MessageType& type) const;

  struct Impl;

 private:
  std::string denied_by_permissions(const std::string& action) const;

  DdsBusOptions options_;
  std::unique_ptr<Impl> impl_;
};

// Wall-clock now in ns, as DdsBus::now().
TimeNs wall_clock_ns();

}  // namespace gust
