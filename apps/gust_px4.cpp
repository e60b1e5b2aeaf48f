// gust_px4: the flight-controller interface. Speaks PX4's uXRCE-DDS topics (through the
// Micro XRCE-DDS Agent, on the same DDS domain) and Gust's: PX4 odometry / IMU / ESC
// telemetry in as pose_measurement / imu / rotor_speeds, the NMPC's trajectory_setpoint
// out to PX4 with the offboard heartbeat and handshake (gust/px4/px4_component.hpp).
#include "gust/core/app.hpp"
#include "gust/px4/px4_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_px4: PX4 flight-controller interface over uXRCE-DDS (offboard control, sensors in)",
               "gust_px4"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_px4", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::px4::Px4ComponentConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_px4"));
    gust::px4::Px4Component px4(bus, config);
    spdlog::info("px4: PX4 topics {} ... {}, engage {}, heartbeat {} Hz, NMPC timeout {} s; Gust topics under {}/",
                 px4.topics().vehicle_odometry, px4.topics().trajectory_setpoint,
                 config.offboard.engage == gust::px4::Engage::kAuto ? "auto" : "manual",
                 config.offboard.heartbeat_rate_hz, config.offboard.setpoint_timeout_s, opt.vehicle);
    bus.spin(&stop);
    const auto& c = px4.counters();
    spdlog::info("px4: stopped in {}: odometry {} in ({} dropped, {} poses out), imu {} ({} dropped), esc {} ({} "
                 "dropped), setpoints {} in, {} out ({} dropped), {} heartbeats, {} commands",
                 gust::px4::to_string(px4.state_machine().state()), c.odometry_in, c.odometry_rejected, c.poses_out,
                 c.imu_in, c.imu_rejected, c.esc_in, c.esc_rejected, c.setpoints_in, c.setpoints_out,
                 c.setpoints_rejected, c.heartbeats_out, c.commands_out);
    return 0;
  });
}
