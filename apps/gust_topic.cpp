// gust_topic: look at and poke the topics of a running Gust system.
//   gust_topic list                       topics and types seen on the domain, in either
//                                         wire naming (gust, ros2: see --wire), with Gust's name
//   gust_topic echo imu [--count N]       samples as YAML documents
//   gust_topic hz imu                     receive rate
//   gust_topic pub goal '{x: 10, y: 0, z: 1.2}' [--rate HZ --count N] [--keep] [--strength S]
// Relative topic names take the vehicle namespace (--vehicle, default uav1); echo, hz and
// pub use the naming of --wire (GUST_WIRE): `--wire ros2 echo imu` reads "rt/uav1/imu".
// Under a Fast DDS discovery server (ROS_DISCOVERY_SERVER) it is a super client of it, so
// `list` sees every writer and reader of the domain, as with multicast discovery.
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/core/config.hpp"
#include "gust/core/log.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/msgs/px4_messages.hpp"

namespace {

using gust::DdsBus;
using gust::MessageType;
using gust::TimeNs;

struct Args {
  gust::AppOptions app;
  std::string topic;
  std::string yaml;
  int count = 0;         // 0 = unlimited
  double timeout_s = 0;  // 0 = wait forever
  double duration_s = 2.0;
  double rate_hz = 0;    // pub: 0 = once
  double window_s = 2.0;
  int max_items = 16;
  double wait_s = 3.0;
  bool keep = false;     // pub: stay up after publishing (latched samples reach late joiners)
  int strength = 0;      // pub: ownership strength on an exclusive topic (trajectory_setpoint)
};

// The type of a topic: the catalog for the system's own topics, else discovery.
const MessageType* resolve_type(DdsBus& bus, const std::string& topic, double wait_s) {
  std::string relative = topic;
  const std::string prefix = bus.vehicle() + "/";
  if (!relative.empty() && relative.front() == '/') relative = relative.substr(1);
  if (relative.rfind(prefix, 0) == 0) relative = relative.substr(prefix.size());
  if (const auto* info = gust::msgs::find_topic(relative)) return info->type;
  const std::string full = bus.resolve(topic);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s);
  while (std::chrono::steady_clock::now() < deadline) {
    bus.spin_once(100 * gust::kNsPerMs);
    for (const auto& d : bus.discovered_topics()) {
      // PX4's uXRCE-DDS topics (/rt/fmu/out/vehicle_odometry ...): the px4_msgs types of
      // idl/px4.idl, matched by their DDS type name.
      if (d.name == full)
        if (const MessageType* px4 = gust::msgs::find_px4_message_type(d.type)) return px4;
      const auto gust_name = gust::gust_name_from_wire(d.name, d.type);
      if (!gust_name || gust_name->topic != full || gust_name->naming != bus.options().wire) continue;
      if (const MessageType* t = gust::msgs::find_message_type(gust_name->type)) return t;
      throw std::runtime_error("topic '" + full + "' carries type " + d.type + ", which this build does not know");
    }
  }
  throw std::runtime_error("unknown topic '" + full + "': not a Gust system topic and not seen on domain " +
                           std::to_string(bus.options().domain_id) + " within " + std::to_string(wait_s) + " s");
}

// Stops when stop() is asked for, or at the deadline (0 = none).
void spin_until(DdsBus& bus, const std::atomic<bool>& stop, double timeout_s, const std::function<bool()>& done) {
  const auto start = std::chrono::steady_clock::now();
  while (!stop && !done()) {
    if (timeout_s > 0 && std::chrono::steady_clock::now() - start > std::chrono::duration<double>(timeout_s)) {
      throw std::runtime_error("timed out after " + std::to_string(timeout_s) + " s");
    }
    bus.spin_once(50 * gust::kNsPerMs);
  }
}

int cmd_list(DdsBus& bus, const Args& a, const std::atomic<bool>& stop) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.duration_s);
  while (!stop && std::chrono::steady_clock::now() < end) bus.spin_once(100 * gust::kNsPerMs);
  const auto topics = bus.discovered_topics();
  if (topics.empty()) {
    std::cout << "no topics seen on domain " << a.app.domain << " in " << a.duration_s << " s\n";
    return 0;
  }
  // Both namings: the wire name and type, then which naming it is and, for a Gust topic
  // under ROS 2's names, the Gust name it stands for.
  for (const auto& t : topics) {
    const auto gust_name = gust::gust_name_from_wire(t.name, t.type);
    std::string naming = "wire=other";
    if (gust_name) {
      naming = std::string("wire=") + gust::to_string(gust_name->naming);
      if (gust_name->naming == gust::WireNaming::kRos2 && gust::msgs::find_message_type(gust_name->type))
        naming += " gust=" + gust_name->topic + " " + gust_name->type;
    }
    std::printf("%-32s %-28s writers=%d readers=%d %s\n", t.name.c_str(), t.type.c_str(), t.writers, t.readers,
                naming.c_str());
  }
  return 0;
}

int cmd_echo(DdsBus& bus, const Args& a, const std::atomic<bool>& stop) {
  const MessageType* type = resolve_type(bus, a.topic, a.wait_s);
  int received = 0;
  bus.subscribe_untyped(gust::TopicSpec{bus.resolve(a.topic), type, type->default_qos}, [&](const void* m) {
    if (a.count > 0 && received >= a.count) return;
    std::cout << "---\n" << type->to_yaml(m, a.max_items) << std::flush;
    ++received;
  });
  spin_until(bus, stop, a.timeout_s, [&] { return a.count > 0 && received >= a.count; });
  return 0;
}

int cmd_hz(DdsBus& bus, const Args& a, const std::atomic<bool>& stop) {
  const MessageType* type = resolve_type(bus, a.topic, a.wait_s);
  std::deque<TimeNs> stamps;
  int reports = 0;
  const std::string name = bus.resolve(a.topic);
  bus.subscribe_untyped(gust::TopicSpec{name, type, type->default_qos}, [&](const void*) {
    stamps.push_back(gust::wall_clock_ns());
  });
  bus.timer(gust::kNsPerSec, [&] {
    const TimeNs now = gust::wall_clock_ns();
    while (!stamps.empty() && now - stamps.front() > gust::from_sec(a.window_s)) stamps.pop_front();
    if (stamps.size() < 2) {
      std::printf("%s: no messages in the last %.1f s\n", name.c_str(), a.window_s);
    } else {
      const double span = gust::to_sec(stamps.back() - stamps.front());
      std::printf("%s: %.2f Hz (n=%zu, window %.1f s)\n", name.c_str(), (stamps.size() - 1) / span,
                  stamps.size(), a.window_s);
    }
    std::fflush(stdout);
    ++reports;
  });
  spin_until(bus, stop, a.timeout_s, [&] { return a.count > 0 && reports >= a.count; });
  return 0;
}

int cmd_pub(DdsBus& bus, const Args& a, const std::atomic<bool>& stop) {
  const MessageType* type = resolve_type(bus, a.topic, a.wait_s);
  gust::ErasedMessage msg = gust::make_erased(*type);
  std::string error;
  if (!type->from_yaml(a.yaml, msg.get(), &error))
    throw gust::ConfigError("message for " + std::string(type->name) + ": " + error);
  // Stamp with now unless the user gave a header.
  const bool has_header = type->from_yaml("{header: {}}", gust::make_erased(*type).get(), &error);
  YAML::Node user = YAML::Load(a.yaml);
  auto stamp = [&] {
    if (has_header && !(user.IsMap() && user["header"]))
      type->from_yaml("{header: {stamp_ns: " + std::to_string(bus.now()) + "}}", msg.get(), &error);
  };
  auto pub = bus.advertise_untyped(gust::TopicSpec{bus.resolve(a.topic), type, type->default_qos, a.strength});
  // Give discovery a chance so a one-shot sample reaches the subscribers already up.
  const auto wait_end = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.wait_s);
  while (!stop && pub->matched() == 0 && std::chrono::steady_clock::now() < wait_end)
    bus.spin_once(20 * gust::kNsPerMs);
  if (pub->matched() == 0) spdlog::warn("no subscriber on {} yet; publishing anyway", bus.resolve(a.topic));
  int sent = 0;
  auto send = [&] {
    stamp();
    pub->publish(msg.get());
    ++sent;
  };
  send();
  if (a.rate_hz > 0) {
    bus.timer(gust::from_hz(a.rate_hz), [&] {
      if (a.count == 0 || sent < a.count) send();
    });
    spin_until(bus, stop, a.timeout_s, [&] { return a.count > 0 && sent >= a.count; });
  }
  if (a.keep) {
    std::cout << "published " << sent << " sample(s) on " << bus.resolve(a.topic) << "; keeping it until stopped"
              << std::endl;
    spin_until(bus, stop, 0, [] { return false; });
  }
  // Linger so reliable samples are acknowledged before the writer goes away.
  const auto linger = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (!stop && std::chrono::steady_clock::now() < linger) bus.spin_once(20 * gust::kNsPerMs);
  std::cout << "published " << sent << " sample(s) on " << bus.resolve(a.topic) << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_topic: list, echo, measure and publish the topics of a Gust system", "gust_topic"};
  cli.require_subcommand(1);
  Args a;
  gust::add_common_options(cli, &a.app, /*with_config=*/false);

  auto* list = cli.add_subcommand("list", "topics and types seen on the domain");
  list->add_option("--duration", a.duration_s, "seconds of discovery before printing")->capture_default_str();

  auto* echo = cli.add_subcommand("echo", "print samples as YAML documents");
  echo->add_option("topic", a.topic, "topic, e.g. imu (namespaced), /uav2/imu or PX4's /rt/fmu/out/vehicle_odometry")->required();
  echo->add_option("--count", a.count, "exit after N samples (0 = run until Ctrl-C)");
  echo->add_option("--timeout", a.timeout_s, "fail after S seconds without finishing (0 = none)");
  echo->add_option("--max-items", a.max_items, "elide sequences longer than this (-1 = print all)")
      ->capture_default_str();

  auto* hz = cli.add_subcommand("hz", "print the receive rate once a second");
  hz->add_option("topic", a.topic, "topic")->required();
  hz->add_option("--window", a.window_s, "averaging window in seconds")->capture_default_str();
  hz->add_option("--count", a.count, "exit after N reports (0 = run until Ctrl-C)");
  hz->add_option("--timeout", a.timeout_s, "fail after S seconds (0 = none)");

  auto* pub = cli.add_subcommand("pub", "publish a sample given as YAML (absent fields are zero)");
  pub->add_option("topic", a.topic, "topic")->required();
  pub->add_option("yaml", a.yaml, "the sample, e.g. '{x: 10, y: 0, z: 1.2}'")->required();
  pub->add_option("--rate", a.rate_hz, "repeat at this rate in Hz (0 = once)");
  pub->add_option("--count", a.count, "with --rate: stop after N samples (0 = until Ctrl-C)");
  pub->add_option("--timeout", a.timeout_s, "fail after S seconds (0 = none)");
  pub->add_option("--strength", a.strength,
                  "ownership strength on an exclusive topic (trajectory_setpoint; the NMPC writes at 100)")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  pub->add_flag("--keep", a.keep,
                "stay up after publishing until Ctrl-C, so a latched sample (goal) also reaches subscribers that "
                "join later, e.g. a restarted process");

  for (auto* c : {echo, hz, pub})
    c->add_option("--wait", a.wait_s, "seconds to wait for discovery / a subscriber")->capture_default_str();

  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_topic", a.app, [&] {
    const auto& stop = gust::install_stop_signals();
    gust::DdsBusOptions options = gust::make_dds_options(a.app, "gust_topic");
    // A tool: it sees every writer and reader of the domain, also under a discovery server.
    options.discover_all_endpoints = true;
    DdsBus bus(options);
    if (list->parsed()) return cmd_list(bus, a, stop);
    if (echo->parsed()) return cmd_echo(bus, a, stop);
    if (hz->parsed()) return cmd_hz(bus, a, stop);
    return cmd_pub(bus, a, stop);
  });
}
