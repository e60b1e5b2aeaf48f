// Simulator speed in pure library stepping (no bus): simulated seconds per wall second
// for hover (the figure of the issue) and for forest_wind with and without depth
// rendering. Advances in 2.5 ms chunks (the IMU period) and drains the outputs, as a
// component would. Prints one JSON line; never fails on time.
//
//   gust_bench_sim_physics [--duration S] [--scenarios DIR]
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>

#include "gust/sim/simulator.hpp"

namespace {

struct Run {
  double realtime_factor = 0;
  size_t clouds = 0, points = 0;
  std::string summary;
};

Run run(const gust::sim::Scenario& s, double duration_s) {
  gust::sim::Simulator sim(s);
  Run r;
  const auto t0 = std::chrono::steady_clock::now();
  const gust::TimeNs end = gust::from_sec(duration_s);
  for (gust::TimeNs t = 0; t < end;) {
    t += 2'500'000;
    sim.advance_to(t);
    const gust::sim::SimOutputs out = sim.take_outputs();
    r.clouds += out.depth.size();
    for (const auto& c : out.depth) r.points += c.points.size();
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.realtime_factor = duration_s / wall;
  r.summary = sim.summary().to_json();
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  double duration = 20.0;
  std::string dir = std::string(GUST_SOURCE_DIR) + "/config/scenarios";
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--duration")) duration = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--scenarios")) dir = argv[i + 1];
  }
  try {
    const auto hover = gust::sim::load_scenario_file(dir + "/hover.yaml");
    auto forest = gust::sim::load_scenario_file(dir + "/forest_wind.yaml");
    const Run h = run(hover, duration);
    const Run f = run(forest, duration);
    forest.sensors.depth.enabled = false;
    const Run fn = run(forest, duration);
    std::printf(
        "{\"bench\":\"sim_physics\",\"duration_s\":%.1f,\"realtime_factor\":%.1f,"
        "\"hover_realtime_factor\":%.1f,\"forest_wind_realtime_factor\":%.1f,"
        "\"forest_wind_no_depth_realtime_factor\":%.1f,\"forest_wind_clouds\":%zu,"
        "\"forest_wind_mean_points\":%.0f,\"hover_summary\":%s}\n",
        duration, h.realtime_factor, h.realtime_factor, f.realtime_factor, fn.realtime_factor,
        f.clouds, f.clouds ? static_cast<double>(f.points) / f.clouds : 0.0, h.summary.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "gust_bench_sim_physics: %s\n", e.what());
    return 1;
  }
  return 0;
}
