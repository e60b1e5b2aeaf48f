// gust_mapping: OctoMap occupancy from depth_points, published as occupancy_map.
#include "gust/core/app.hpp"
#include "gust/mapping/mapping_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_mapping: OctoMap occupancy map from depth point clouds", "gust_mapping"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_mapping", opt, [&] {
    auto root = gust::load_config(opt.config);
    const auto config = gust::mapping::MappingComponentConfig::load(root);
    root.finish();
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_mapping"));
    gust::mapping::MappingComponent mapping(bus, config);
    spdlog::info("mapping: {} m voxels, window +-({}, {}, {}) m, publishing {}", config.map.resolution,
                 config.map.window_half_extent.x(), config.map.window_half_extent.y(),
                 config.map.window_half_extent.z(), bus.resolve("occupancy_map"));
    bus.spin(&stop);
    spdlog::info("mapping: stopped after {} maps, {} clouds accepted, {} dropped", mapping.published_maps(),
                 mapping.builder().counters().accepted, mapping.builder().counters().dropped_total());
    return 0;
  });
}
