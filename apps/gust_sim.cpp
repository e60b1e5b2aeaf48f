// gust_sim: the simulated world, vehicle, autopilot and sensors.
//   gust_sim --scenario config/scenarios/wind_corridor.yaml            DDS, real time
//   gust_sim --scenario config/scenarios/hover.yaml --lockstep --json  in-process, as fast
//                                                                      as possible
// With --lockstep no DDS participant is created: the simulator runs alone on simulated
// time (no setpoints arrive, so the autopilot holds the start pose), which measures the
// simulator's speed and checks a scenario. The last stdout line with --json is one JSON
// object: the run summary plus realtime_factor.
// --duration S replaces the scenario's time limit. Over DDS the run always ends with
// SIM_FINISHED on sim_events (at its end, or with end_reason "interrupted" on SIGINT /
// SIGTERM), and the process waits up to 2 s for every matched reader to acknowledge it
// before it tears its participant down.
#include <chrono>
#include <cstdio>
#include <iostream>

#include "gust/core/app.hpp"
#include "gust/core/lockstep_bus.hpp"
#include "gust/sim/sim_component.hpp"

namespace {

std::string with_realtime_factor(const std::string& summary_json, double factor) {
  // summary_json is one object; append the figure before the closing brace.
  std::string s = summary_json;
  const size_t close = s.rfind('}');
  char buf[64];
  std::snprintf(buf, sizeof(buf), ",\"realtime_factor\":%.2f}", factor);
  return s.substr(0, close) + buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_sim: simulated quadrotor, autopilot, sensors and world", "gust_sim"};
  gust::AppOptions opt;
  std::string scenario_path;
  int64_t seed = -1;
  bool lockstep = false;
  bool json = false;
  double duration_s = 0.0;
  gust::add_common_options(cli, &opt);
  cli.add_option("--scenario", scenario_path, "scenario file (config/scenarios/*.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  cli.add_option("--seed", seed, "override the scenario seed (forest layout, noise)");
  cli.add_flag("--lockstep", lockstep, "run in-process on simulated time as fast as possible (no DDS)");
  cli.add_option("--duration", duration_s, "stop after S simulated seconds (0 = the scenario's time limit)")
      ->check(CLI::NonNegativeNumber);
  cli.add_flag("--json", json, "print the run summary as one JSON line at the end");
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  return gust::run_main("gust_sim", opt, [&]() -> int {
    auto root = gust::load_config(opt.config);
    const auto config = gust::sim::SimComponentConfig::load(root);
    root.finish();
    auto scenario = gust::sim::load_scenario_file(
        scenario_path, seed >= 0 ? std::optional<uint64_t>(static_cast<uint64_t>(seed)) : std::nullopt);
    if (duration_s > 0) scenario.time_limit_s = duration_s;  // the run ends there, as at the time limit
    const double limit_s = scenario.time_limit_s;
    const auto& stop = gust::install_stop_signals();
    std::string summary;

    if (lockstep) {
      gust::LockstepBus bus(opt.vehicle);
      gust::sim::SimComponent sim(bus, scenario, config, [&](const gust::sim::Summary&) { bus.stop(); });
      const auto t0 = std::chrono::steady_clock::now();
      const gust::TimeNs end = gust::from_sec(limit_s) + gust::kNsPerSec;  // margin: the sim ends at its limit
      // Chunks of 1 s simulated, so Ctrl-C and the progress line stay responsive.
      while (!stop && !sim.finished() && bus.now() < end) {
        bus.run_until(std::min(end, bus.now() + gust::kNsPerSec));
        if (bus.stopped()) break;
      }
      if (stop) sim.end_run("interrupted");
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double sim_s = gust::to_sec(sim.simulator().time());
      summary = with_realtime_factor(sim.simulator().summary().to_json(), sim_s / std::max(wall, 1e-9));
      spdlog::info("lockstep: {:.1f} s simulated in {:.2f} s wall", sim_s, wall);
    } else {
      gust::DdsBus bus(gust::make_dds_options(opt, "gust_sim"));
      // The sim ends the run itself (goals, collision, landing, time limit), so SIM_FINISHED
      // is always published before the bus stops.
      gust::sim::SimComponent sim(bus, scenario, config, [&](const gust::sim::Summary&) { bus.stop(); });
      spdlog::info("sim: scenario '{}' ({}), real time, {} s limit, domain {}, topics under {}/", scenario.name,
                   scenario_path, limit_s, opt.domain, opt.vehicle);
      bus.spin(&stop);
      if (!sim.finished()) sim.end_run("interrupted");  // SIGINT / SIGTERM
      // SIM_FINISHED must reach every process that listens before the participant goes.
      const int readers = sim.event_readers();
      if (sim.wait_for_events_acknowledged(2 * gust::kNsPerSec))
        spdlog::info("sim: SIM_FINISHED acknowledged by {} sim_events reader(s)", readers);
      else
        spdlog::warn("sim: SIM_FINISHED not acknowledged by all {} sim_events reader(s) within 2 s", readers);
      summary = sim.simulator().summary().to_json();
    }
    spdlog::info("summary: {}", summary);
    if (json) std::cout << summary << std::endl;
    return 0;
  });
}
