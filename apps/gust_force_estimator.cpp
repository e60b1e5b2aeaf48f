// gust_force_estimator: external force (world frame, mass-normalised) and IMU-rate
// odometry from imu, rotor_speeds and pose_measurement.
//   gust_force_estimator --config config/force_estimator.yaml --vehicle uav1
#include "gust/core/app.hpp"
#include "gust/force_estimator/force_estimator_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_force_estimator: sliding-window estimate of the external force and IMU-rate odometry",
               "gust_force_estimator"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_force_estimator", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::force_estimator::ForceEstimatorComponentConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_force_estimator"));
    gust::force_estimator::ForceEstimatorComponent fe(bus, config);
    const auto& e = config.estimator;
    spdlog::info("force_estimator: mass {} kg, k_f {}, window {} keyframes, publishing {} and {}", e.mass_kg,
                 e.thrust_coefficient, e.window_size, bus.resolve("external_force"), bus.resolve("odometry"));
    bus.spin(&stop);
    const auto& d = fe.estimator().drops();
    spdlog::info(
        "force_estimator: stopped after {} forces ({} valid), {} odometry, {} resets, {} time-capped solves, "
        "{} inputs dropped (imu {}, rotor_speeds {}, pose {})",
        fe.published_forces(), fe.valid_forces(), fe.published_odometry(), fe.estimator().resets(),
        fe.time_capped_solves(), fe.dropped_total(), d.imu_nonfinite + d.imu_out_of_order + d.imu_duplicate,
        fe.input_rejects().rotor_speeds_wrong_size + d.rotor_invalid + d.rotor_out_of_order + d.rotor_duplicate,
        d.pose_invalid + d.pose_out_of_order + d.pose_duplicate + d.pose_late + d.pose_too_close);
    return 0;
  });
}
