// gust_mapping: OctoMap occupancy from depth_points, published as occupancy_map.
#include "gust/core/app.hpp"
#include "gust/mapping/mapping_component.hpp"

int main(int argc, char** argv) {
  CLI::App cli{"gust_mapping: OctoMap occupancy map from depth point clouds", "gust_mapping"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  std::string state_file;
  cli.add_option("--state-file", state_file,
                 "keep the map across restarts in FILE (overrides the config's state_file)");
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;
  return gust::run_main("gust_mapping", opt, [&] {
    auto root = gust::load_config(opt.config);
    auto config = gust::mapping::MappingComponentConfig::load(root);
    root.finish();
    if (!state_file.empty()) config.state_file = state_file;
    const auto& stop = gust::install_stop_signals();
    gust::DdsBus bus(gust::make_dds_options(opt, "gust_mapping"));
    gust::mapping::MappingComponent mapping(bus, config);
    spdlog::info("mapping: {} m voxels, window +-({}, {}, {}) m, publishing {}", config.map.resolution,
                 config.map.window_half_extent.x(), config.map.window_half_extent.y(),
                 config.map.window_half_extent.z(), bus.resolve("occupancy_map"));
    if (!config.state_file.empty())
      spdlog::info("mapping: state in {} every {} s ({}restored)", config.state_file, config.state_period_s,
                   mapping.restored_state() ? "" : "not ");
    bus.spin(&stop);
    spdlog::info("mapping: stopped after {} maps, {} clouds accepted, {} dropped", mapping.published_maps(),
                 mapping.builder().counters().accepted, mapping.builder().counters().dropped_total());
    return 0;
  });
}
