// gust_frontend: kinodynamic A* with the nominal force + the replanning state machine;
// goal, odometry, external_force, occupancy_map, nmpc_* in, reference_path and
// planner_status out.
#include "gust/core/app.hpp"
#include "gust/frontend/frontend_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_frontend: force-aware kinodynamic path search and event-triggered replanning",
               "gust_frontend"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_frontend", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::frontend::FrontendComponentConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_frontend"));
    gust::frontend::FrontendComponent frontend(bus, config);
    const auto& s = config.frontend.search;
    spdlog::info("frontend: {} Hz ticks, max_vel {} m/s, max_acc {} m/s^2, horizon {} m, budget {} ms{}, "
                 "publishing {}",
                 config.tick_rate_hz, s.max_vel, s.max_acc, s.horizon, s.time_budget_ms,
                 config.require_map ? "" : ", planning without a map until one arrives",
                 bus.resolve("reference_path"));
    bus.spin(&stop);
    const auto& c = frontend.counters();
    spdlog::info("frontend: stopped in {} after {} searches ({} failed), {} paths, {} maps ({} rejected), "
                 "{} goals rejected",
                 gust::frontend::to_string(frontend.state()), c.searches, c.failed_searches, c.paths, c.maps,
                 c.rejected_maps, c.rejected_goals);
    return 0;
  });
}
