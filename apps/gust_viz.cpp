// gust_viz: the live 3D viewer. Serves the web page (web/, built into <build>/web/dist) and
// streams the scene to it over a WebSocket on the same port.
//   DDS:      gust_viz --domain 0 [--scenario config/scenarios/wind_corridor.yaml]
//             subscribes to the stack's topics (the scenario only adds its wind zones).
//   Lockstep: gust_viz --lockstep-scenario config/scenarios/wind_corridor.yaml --realtime-factor 1
//             runs one closed-loop trial in this process (the whole stack on a LockstepBus,
//             as gust_bench does) at the given pace and streams it; --linger keeps serving
//             the final scene afterwards.
// Open the printed address (http://127.0.0.1:8080/ by default) in a browser.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <sstream>
#include <thread>

#include "gust/core/app.hpp"
#include "gust/core/log.hpp"
#include "gust/viz/server.hpp"
#include "gust/viz/viz_component.hpp"
#ifdef GUST_VIZ_LOCKSTEP
#include "gust/closed_loop/trial.hpp"
#endif
#ifdef GUST_VIZ_SCENARIO
#include "gust/sim/scenario.hpp"
#endif

#ifndef GUST_VIZ_DEFAULT_WEB_DIR
#define GUST_VIZ_DEFAULT_WEB_DIR ""
#endif

namespace {

struct Interrupted {};  // thrown from a bus timer to end a lockstep trial on SIGINT/SIGTERM

std::optional<Eigen::Vector3d> parse_vec3(const std::string& text) {
  std::stringstream ss(text);
  Eigen::Vector3d v;
  std::string part;
  for (int i = 0; i < 3; ++i) {
    if (!std::getline(ss, part, ',')) return std::nullopt;
    try {
      size_t used = 0;
      v[i] = std::stod(part, &used);
      if (used != part.size() || !std::isfinite(v[i])) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  if (std::getline(ss, part, ',')) return std::nullopt;
  return v;
}

#ifdef GUST_VIZ_SCENARIO
// The scenario's wind zones (with an optional force override of one zone) and its name.
void show_scenario(gust::viz::Scene* scene, const std::string& file, const std::optional<Eigen::Vector3d>& zone_force,
                   const std::string& zone_name, const std::string& mode) {
  auto scenario = gust::sim::load_scenario_file(file);
  if (zone_force) {
    auto* z = gust::sim::find_zone(&scenario, zone_name);
    if (!z) throw gust::ConfigError("--zone: scenario '" + file + "' has no force zone '" + zone_name + "'");
    z->force = *zone_force;
  }
  std::vector<gust::viz::WindZone> zones;
  for (const auto& z : scenario.forces.zones) zones.push_back({z.name, z.min, z.max, z.force});
  scene->set_wind_zones(std::move(zones));
  scene->set_title(scenario.name + " (" + mode + ")");
}
#endif

#ifdef GUST_VIZ_LOCKSTEP
// Sets the live-viewing hooks of a TrialSpec (on_bus, realtime_factor; no trace). A
// template so that a closed loop without those members still compiles (lockstep mode then
// reports that it is unavailable).
template <class Spec>
bool set_live_hooks(Spec* spec, double realtime_factor, std::function<void(gust::Bus&)> on_bus) {
  if constexpr (requires { spec->on_bus; spec->realtime_factor; spec->trace_period_s; }) {
    spec->on_bus = std::move(on_bus);
    spec->realtime_factor = realtime_factor;
    spec->trace_period_s = 0.0;
    return true;
  } else {
    return false;
  }
}
#endif

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_viz: live 3D viewer (web page + WebSocket) of the stack's topics or of a lockstep trial",
               "gust_viz"};
  gust::AppOptions opt;
  gust::add_common_options(cli, &opt);
  gust::viz::ServerOptions server_options;
  server_options.web_dir = GUST_VIZ_DEFAULT_WEB_DIR;
  cli.add_option("--port", server_options.port, "HTTP + WebSocket port (0: any free port)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  cli.add_option("--bind", server_options.bind_address, "address to listen on (0.0.0.0: every interface)")
      ->capture_default_str();
  cli.add_option("--web-dir", server_options.web_dir, "the built page (web/ built into <build>/web/dist)")
      ->capture_default_str();
  std::string scenario_file, lockstep_scenario, method = "proposed", zone_force_text, zone = "wind",
                             config_dir = "config";
  double realtime_factor = 1.0, linger_s = 0.0;
  uint64_t seed = 1;
  cli.add_option("--scenario", scenario_file, "DDS mode: scenario file whose wind zones are drawn")
      ->check(CLI::ExistingFile);
  cli.add_option("--lockstep-scenario", lockstep_scenario,
                 "run this scenario's closed-loop trial in-process and stream it (instead of DDS)")
      ->check(CLI::ExistingFile);
  cli.add_option("--realtime-factor", realtime_factor, "lockstep: sim time per wall time (0: as fast as possible)")
      ->check(CLI::Range(0.0, 100.0))
      ->capture_default_str();
  cli.add_option("--linger", linger_s, "lockstep: keep serving this many seconds after the trial ends")
      ->check(CLI::Range(0.0, 1e6))
      ->capture_default_str();
  cli.add_option("--method", method, "lockstep: proposed, unaware, unaware+observer")->capture_default_str();
  cli.add_option("--zone-force", zone_force_text, "lockstep: override the force of --zone, 'x,y,z' m/s^2");
  cli.add_option("--zone", zone, "lockstep: force zone --zone-force sets")->capture_default_str();
  cli.add_option("--seed", seed, "lockstep: scenario seed")->capture_default_str();
  cli.add_option("--config-dir", config_dir, "lockstep: folder with the component YAML files")->capture_default_str();
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  return gust::run_main("gust_viz", opt, [&]() -> int {
    auto root = gust::load_config(opt.config);
    const auto scene_options = gust::viz::SceneOptions::load(root);
    root.finish();
    std::optional<Eigen::Vector3d> zone_force;
    if (!zone_force_text.empty()) {
      zone_force = parse_vec3(zone_force_text);
      if (!zone_force) throw gust::ConfigError("--zone-force: '" + zone_force_text + "' is not 'x,y,z' in m/s^2");
    }
    if (server_options.web_dir == GUST_VIZ_DEFAULT_WEB_DIR && !std::filesystem::is_directory(server_options.web_dir)) {
      spdlog::warn("gust_viz: the page was not built ({} missing; the build needs npm): serving a notice",
                   server_options.web_dir);
      server_options.web_dir.clear();
    }
    const auto& stop = gust::install_stop_signals();
    gust::viz::VizServer server(server_options);
    const auto sink = [&server](const gust::viz::SceneUpdate& u) { server.publish(u.channel, u.json); };
    const std::string host = server_options.bind_address == "0.0.0.0" ? "127.0.0.1" : server_options.bind_address;
    spdlog::info("gust_viz: serving http://{}:{}/ ({})", host, server.port(),
                 server.has_page() ? "page from " + server_options.web_dir
                                   : "no built page: " + (server_options.web_dir.empty() ? std::string("--web-dir not set")
                                                                                         : server_options.web_dir));
    // One line on stdout for scripts (scripts/demo, tests) to pick up.
    std::printf("gust_viz: http://%s:%d/\n", host.c_str(), server.port());
    std::fflush(stdout);

    if (!lockstep_scenario.empty()) {
#ifdef GUST_VIZ_LOCKSTEP
      const auto m = gust::closed_loop::parse_method(method);
      if (!m) throw gust::ConfigError("--method: unknown method '" + method + "' (proposed, unaware, unaware+observer)");
      gust::closed_loop::TrialSpec spec;
      spec.scenario_file = lockstep_scenario;
      spec.method = *m;
      spec.zone_force = zone_force;
      spec.zone_name = zone;
      spec.seed = seed;
      spec.config_dir = config_dir;
      std::unique_ptr<gust::viz::VizComponent> viz;
      const bool live = set_live_hooks(&spec, realtime_factor, [&](gust::Bus& bus) {
        viz = std::make_unique<gust::viz::VizComponent>(bus, scene_options, sink);
        show_scenario(&viz->scene(), lockstep_scenario, zone_force, zone,
                      std::string("lockstep, ") + gust::closed_loop::to_string(*m));
        bus.timer(gust::from_sec(0.05), [&stop] {
          if (stop) throw Interrupted{};
        });
      });
      if (!live) throw gust::ConfigError("--lockstep-scenario: this closed loop has no TrialSpec::on_bus hook");
      spdlog::info("gust_viz: lockstep trial of {} ({}), real-time factor {}", lockstep_scenario, method,
                   realtime_factor);
      try {
        const auto r = gust::closed_loop::run_trial(spec);
        spdlog::info("gust_viz: trial {} ({}), {:.1f} s sim in {:.1f} s wall", r.success ? "succeeded" : "FAILED",
                     r.end_reason, r.sim_time_s, r.wall_s);
      } catch (const Interrupted&) {
        spdlog::info("gust_viz: trial interrupted");
      }
      if (viz) {
        // The final state of every channel, whatever the rate limits held back.
        for (const auto& u : viz->scene().encode_all()) sink(u);
        const auto n = viz->scene().counts();
        spdlog::info("gust_viz: scene: {} voxels, {} trail points, {} path points, {} polytopes, {} ellipsoids; "
                     "{} updates sent",
                     n.voxels, n.trail_points, n.path_points, n.polytopes, n.ellipsoids, viz->counters().updates_sent);
      }
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(linger_s);
      while (!stop && std::chrono::steady_clock::now() < until)
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      return 0;
#else
      throw gust::ConfigError("--lockstep-scenario: this gust_viz was built without the closed loop (gust_closed_loop)");
#endif
    }

    gust::DdsBus bus(gust::make_dds_options(opt, "gust_viz"));
    gust::viz::VizComponent viz(bus, scene_options, sink);
    if (!scenario_file.empty()) {
#ifdef GUST_VIZ_SCENARIO
      show_scenario(&viz.scene(), scenario_file, zone_force, zone, "DDS domain " + std::to_string(opt.domain));
#else
      throw gust::ConfigError("--scenario: this gust_viz was built without the sim library");
#endif
    } else {
      viz.scene().set_title("DDS domain " + std::to_string(opt.domain) + ", vehicle " + opt.vehicle);
    }
    spdlog::info("gust_viz: DDS domain {}, vehicle '{}'", opt.domain, opt.vehicle);
    bus.spin(&stop);
    const auto& c = viz.counters();
    spdlog::info("gust_viz: stopped after {} messages, {} maps ({} decoded, {} dropped), {} updates, {} clients served",
                 c.messages_received, c.maps_received, c.maps_decoded, c.maps_dropped, c.updates_sent,
                 server.counters().connections_opened);
    return 0;
  });
}
