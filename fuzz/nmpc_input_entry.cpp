// reference_path and corridor messages entering the NMPC: a real NmpcComponent (default
// config) on a LockstepBus, held at the path's first sample by odometry, receives the
// decoded path and corridor (in either order) and runs three control cycles (0.1 s), so the
// message -> algorithm conversion, its checks (finite, increasing stamps,
// msgs::check_corridor, the corridor holding the path) and the solves on what was adopted
// all see the bytes. The contract: bad messages are refused and counted, nothing throws
// out of a handler, nothing crashes.
#include <cmath>
#include <cstring>

#include "fuzz/entries.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/msgs/cdr.hpp"
#include "gust/msgs/messages.hpp"
#include "gust/nmpc/nmpc_component.hpp"

namespace gust::fuzz {

std::string run_nmpc_input(std::span<const uint8_t> bytes) {
  if (bytes.size() < 4) return "shorter than the 4-byte length prefix";
  uint32_t prefix;
  std::memcpy(&prefix, bytes.data(), 4);
  const bool corridor_first = (prefix & 0x80000000u) != 0;
  const size_t path_len = std::min<size_t>(prefix & 0x7fffffffu, bytes.size() - 4);
  msg::ReferencePath path;
  msg::Corridor corridor;
  std::string problem = msgs::decode_problem(message_type<msg::ReferencePath>(), bytes.subspan(4, path_len), &path);
  if (!problem.empty()) return "reference_path: " + problem;
  problem = msgs::decode_problem(message_type<msg::Corridor>(), bytes.subspan(4 + path_len), &corridor);
  if (!problem.empty()) return "corridor: " + problem;

  // The bus clock starts at the path's first stamp (a recorded path's stamps are bus time).
  TimeNs start = 0;
  if (!path.samples().empty() && path.samples()[0].t_ns() > 0 && path.samples()[0].t_ns() < (TimeNs{1} << 62))
    start = path.samples()[0].t_ns();
  LockstepBus bus("uav1", start);
  nmpc::NmpcComponent nmpc(bus, nmpc::NmpcComponentConfig{});
  auto odom_pub = bus.advertise<msg::Odometry>("odometry");
  auto path_pub = bus.advertise<msg::ReferencePath>("reference_path");
  auto corridor_pub = bus.advertise<msg::Corridor>("corridor");
  msg::Odometry odom;
  if (!path.samples().empty()) odom.position(path.samples()[0].position());
  odom.orientation().w(1.0);
  odom.status(msg::ESTIMATE_OK);
  auto publish_odometry = [&] {
    odom.header(msgs::make_header(bus.now(), odom.header().seq() + 1, "world"));
    odom_pub.publish(odom);
  };
  publish_odometry();
  bus.timer(50 * kNsPerMs, publish_odometry);
  if (corridor_first) corridor_pub.publish(corridor);
  path_pub.publish(path);
  if (!corridor_first) corridor_pub.publish(corridor);
  bus.run_for(100 * kNsPerMs);
  const auto& c = nmpc.counters();
  std::string outcome;
  if (c.rejected_paths) outcome += "path rejected; ";
  if (c.rejected_corridors) outcome += "corridor rejected; ";
  if (c.failed_solves) outcome += std::to_string(c.failed_solves) + " failed solves; ";
  return outcome;
}

int fuzz_nmpc_input(const uint8_t* data, size_t size) {
  (void)run_nmpc_input({data, size});
  return 0;
}

}  // namespace gust::fuzz
