// gust_corridor: convex obstacle-free polytopes covering reference_path, from occupancy_map,
// published as corridor.
#include "gust/core/app.hpp"
#include "gust/corridor/corridor_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_corridor: safe flight corridor (convex polytopes) around the reference path", "gust_corridor"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_corridor", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::corridor::CorridorComponentConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_corridor"));
    gust::corridor::CorridorComponent corridor(bus, config);
    const auto& p = config.corridor.polytope;
    spdlog::info("corridor: inflation {} m, local box +-({}, {}, {}) m, <= {} halfspaces, seed {} m, publishing {}",
                 p.inflation_radius, p.box_half_extent.x(), p.box_half_extent.y(), p.box_half_extent.z(),
                 p.max_halfspaces, config.corridor.seed_length, bus.resolve("corridor"));
    bus.spin(&stop);
    const auto& c = corridor.counters();
    spdlog::info("corridor: stopped after {} corridors ({} builds, {} failed), {} paths ({} dropped), {} maps ({} dropped)",
                 c.corridors_published, c.builds, c.builds_failed, c.paths_received, c.paths_dropped,
                 c.maps_received, c.maps_dropped);
    return 0;
  });
}
