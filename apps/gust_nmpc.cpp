// gust_nmpc: the force-resilient NMPC (SQP-RTI with FRS-tightened corridor constraints);
// odometry, external_force, reference_path, corridor in, trajectory_setpoint (100 Hz),
// nmpc_prediction and nmpc_status (20 Hz) out.
#include "gust/core/app.hpp"
#include "gust/nmpc/nmpc_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_nmpc: force-resilient NMPC tracking the reference inside the corridor", "gust_nmpc"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_nmpc", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::nmpc::NmpcComponentConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_nmpc"));
    gust::nmpc::NmpcComponent nmpc(bus, config);
    spdlog::info("nmpc: N = {}, ts = {} s, {} Hz control, {} Hz setpoints, w_m {} m/s^2, publishing {}",
                 gust::nmpc::kN, config.nmpc.model.ts, config.control_rate_hz, config.setpoint_rate_hz,
                 config.nmpc.frs.disturbance_bound, bus.resolve("trajectory_setpoint"));
    bus.spin(&stop);
    const auto& c = nmpc.counters();
    spdlog::info("nmpc: stopped after {} solves ({} failed, {} cycles skipped), {} setpoints, {} replan requests, "
                 "rejected {} odometry, {} forces, {} paths, {} corridors",
                 c.solves, c.failed_solves, c.skipped_cycles, c.setpoints, c.replan_requests, c.rejected_odometry,
                 c.rejected_forces, c.rejected_paths, c.rejected_corridors);
    return 0;
  });
}
