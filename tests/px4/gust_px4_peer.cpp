// gust_px4_peer: the PX4-like peer (px4_peer.hpp) as a process, for the flight tests:
// it takes gust_sim's place in a launch file (config/launch/px4_peer.yaml), speaking
// PX4's uXRCE-DDS topics to gust_px4, and ends like gust_sim: SIM_FINISHED on sim_events,
// the run summary as the last stdout line with --json, exit 0.
//   gust_px4_peer --scenario config/scenarios/wind_corridor.yaml --domain 110 --json
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/core/log.hpp"
#include "gust/sim/scenario.hpp"
#include "px4_peer.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_px4_peer: a PX4-like flight controller on uXRCE-DDS topics flying gust_sim's vehicle",
               "gust_px4_peer"};
  gust::AppOptions opt;
  std::string scenario_path;
  bool json = false;
  bool no_esc = false;
  bool refuse_hold = false;
  double duration_s = 0.0;
  double stop_heartbeat_check_s = 0.0;
  gust::add_common_options(cli, &opt, false);
  cli.add_option("--scenario", scenario_path, "scenario file (config/scenarios/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cli.add_option("--duration", duration_s, "stop after S simulated seconds (0 = the scenario's limit)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--offboard-loss-timeout", stop_heartbeat_check_s, "PX4's COM_OF_LOSS_T in s (default 1)")
      ->check(CLI::PositiveNumber);
  cli.add_flag("--no-esc-status", no_esc, "do not stream esc_status (a PX4 without ESC telemetry)");
  cli.add_flag("--refuse-hold", refuse_hold, "deny DO_SET_MODE Hold (to test the heartbeat-loss backstop)");
  cli.add_flag("--json", json, "print the run summary as one JSON line at the end");
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  // With DDS-Security the peer is the simulated vehicle: scripts/security's `sim` identity
  // may publish and subscribe PX4's topics.
  if (opt.identity.empty() && !opt.security.empty()) opt.identity = "sim";
  return gust::run_main("gust_px4_peer", opt, [&]() -> int {
    auto scenario = gust::sim::load_scenario_file(scenario_path, std::nullopt);
    if (duration_s > 0) scenario.time_limit_s = duration_s;
    gust::px4::testing::Px4PeerOptions options;
    options.esc_status = !no_esc;
    options.accept_hold = !refuse_hold;
    if (stop_heartbeat_check_s > 0) options.offboard_loss_timeout_s = stop_heartbeat_check_s;
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_px4_peer"));
    gust::px4::testing::Px4Peer peer(bus, scenario, options, [&](const gust::sim::Summary&) { bus.stop(); });
    spdlog::info("px4 peer: scenario '{}', PX4 topics rt/fmu/..., Gust topics under {}/, domain {}", scenario.name,
                 opt.vehicle, opt.domain);
    bus.spin(&stop);
    if (!peer.finished()) peer.end_run("interrupted");
    peer.wait_for_events_acknowledged(2 * gust::kNsPerSec);
    const auto& c = peer.counters();
    spdlog::info("px4 peer: {} heartbeats, {} setpoints flown ({} ignored outside offboard), offboard {} accepted / "
                 "{} refused, {} holds commanded, {} offboard losses",
                 c.heartbeats, c.setpoints_flown, c.setpoints_ignored, c.mode_accepted, c.mode_rejected,
                 c.hold_accepted, c.offboard_losses);
    const std::string summary = peer.simulator().summary().to_json();
    spdlog::info("summary: {}", summary);
    if (json) std::cout << summary << std::endl;
    return 0;
  });
}
