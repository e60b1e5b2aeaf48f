// gust_bench: the closed loop, benchmarked. Runs a grid of scenario x method x force x
// seed trials, each the whole stack in one process on simulated time (lockstep,
// deterministic), spread over --jobs threads; prints a table and, as the last stdout
// line, a JSON array with one row per (method, force). A scenario with goals is the
// planning mission (Table II); one with only a `reference:` the tracking mission (Table
// I: max_path_error_m is the worst distance to the reference while it moves; over the
// reference's motion window only, the paper's measure, window_control_cost, and
// window_ideal_cost, what flying the reference exactly in the met force would use,
// rms_path_error_m and window_s, averaged over the successful trials).
//   gust_bench --scenario config/scenarios/wind_corridor.yaml
//       --methods proposed,unaware,unaware+observer --forces '0,2,0;2,1,0' --seeds 20 --jobs 2
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include "gust/closed_loop/trial.hpp"
#include "gust/core/app.hpp"
#include "gust/core/log.hpp"
#ifdef GUST_HAVE_VIZ
#include "gust/sim/scenario.hpp"
#include "gust/viz/report.hpp"
#include "gust/viz/scenario_report.hpp"
#endif

namespace {

using gust::closed_loop::Method;

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep))
    if (!item.empty()) out.push_back(item);
  return out;
}

std::optional<Eigen::Vector3d> parse_force(const std::string& text) {
  const auto parts = split(text, ',');
  if (parts.size() != 3) return std::nullopt;
  Eigen::Vector3d f;
  for (int i = 0; i < 3; ++i) {
    try {
      size_t used = 0;
      f[i] = std::stod(parts[static_cast<size_t>(i)], &used);
      if (used != parts[static_cast<size_t>(i)].size() || !std::isfinite(f[i])) return std::nullopt;
    } catch (const std::exception&) {
      return std::nullopt;
    }
  }
  return f;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

struct Cell {
  Method method;
  std::optional<Eigen::Vector3d> force;
  std::vector<gust::closed_loop::TrialResult> trials;
  std::optional<gust::closed_loop::FaultSpec> fault;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"gust_bench: closed-loop trials of the whole stack (lockstep), as a table and JSON", "gust_bench"};
  cli.set_version_flag("--version", std::string("gust_bench ") + gust::version_string());
  std::string scenario, methods = "proposed", forces, config_dir = "config", log_level = "warn";
  int seeds = 1, jobs = 2;
  uint64_t first_seed = 1;
  cli.add_option("--scenario", scenario, "scenario file (config/scenarios/*.yaml)")->required()->check(CLI::ExistingFile);
  cli.add_option("--methods", methods, "comma list of proposed, unaware, unaware+observer")->capture_default_str();
  cli.add_option("--forces", forces, "';'-separated zone forces 'x,y,z' (m/s^2); empty: the scenario's own");
  std::string zone = "wind";
  cli.add_option("--zone", zone, "name of the force zone --forces sets")->capture_default_str();
  cli.add_option("--seeds", seeds, "trials per cell (seeds first_seed..)")->check(CLI::PositiveNumber)->capture_default_str();
  cli.add_option("--first-seed", first_seed, "first seed")->capture_default_str();
  cli.add_option("--jobs", jobs, "parallel trials")->check(CLI::Range(1, 64))->capture_default_str();
  cli.add_option("--config-dir", config_dir, "folder with the component YAML files")->capture_default_str();
  cli.add_option("--log-level", log_level, "component log level")->capture_default_str();
  std::string trace_file, report_dir;
#ifdef GUST_HAVE_VIZ
  cli.add_option("--report", report_dir,
                 "write DIR/index.html: the table, success vs force, top views coloured by a_y and "
                 "estimated vs true force (first seed of every cell)");
#endif
  std::string faults_file;
  cli.add_option("--faults", faults_file,
                 "fault plan (YAML, closed_loop/fault_plan.hpp): one row per fault and method, each fault a hostile "
                 "or broken peer during the flight")
      ->check(CLI::ExistingFile);
  cli.add_option("--trace", trace_file,
                 "write every trial's trace (10 Hz: true p, v, a_cmd, true and estimated force, clearance) as CSV");
  if (const auto code = gust::parse_command_line(cli, argc, argv)) return *code;

  gust::AppOptions opt;
  opt.log_level = log_level;
  return gust::run_main("gust_bench", opt, [&]() -> int {
    std::vector<Cell> cells;
    std::vector<std::optional<Eigen::Vector3d>> force_list;
    if (forces.empty()) {
      force_list.push_back(std::nullopt);
    } else {
      for (const auto& f : split(forces, ';')) {
        const auto v = parse_force(f);
        if (!v) throw gust::ConfigError("--forces: '" + f + "' is not 'x,y,z' in m/s^2");
        force_list.push_back(v);
      }
    }
    for (const auto& m : split(methods, ',')) {
      const auto method = gust::closed_loop::parse_method(m);
      if (!method) throw gust::ConfigError("--methods: unknown method '" + m + "' (proposed, unaware, unaware+observer)");
      for (const auto& f : force_list) cells.push_back(Cell{*method, f, {}, std::nullopt});
    }
    if (!faults_file.empty()) {
      const auto plan = gust::closed_loop::load_fault_plan(faults_file);
      std::vector<Cell> with_faults;
      for (const auto& c : cells)
        for (const auto& f : plan) with_faults.push_back(Cell{c.method, c.force, {}, f});
      cells = std::move(with_faults);
    }
    struct Job {
      size_t cell;
      uint64_t seed;
    };
    std::vector<Job> queue;
    for (size_t c = 0; c < cells.size(); ++c)
      for (int s = 0; s < seeds; ++s) queue.push_back({c, first_seed + static_cast<uint64_t>(s)});
    for (auto& c : cells) c.trials.resize(static_cast<size_t>(seeds));

    std::atomic<size_t> next{0}, done{0};
    std::mutex mutex;
    std::string error;
    const auto worker = [&] {
      for (size_t i = next++; i < queue.size(); i = next++) {
        const Job& j = queue[i];
        gust::closed_loop::TrialSpec spec;
        spec.scenario_file = scenario;
        spec.method = cells[j.cell].method;
        spec.zone_force = cells[j.cell].force;
        spec.zone_name = zone;
        spec.seed = j.seed;
        spec.config_dir = config_dir;
        spec.fault = cells[j.cell].fault;
        try {
          auto r = gust::closed_loop::run_trial(spec);
          std::lock_guard<std::mutex> lock(mutex);
          std::fprintf(stderr, "[%zu/%zu] %s force %s seed %llu: %s (%s), %.1f s flight, %.1f s wall\n", ++done,
                       queue.size(), to_string(spec.method),
                       spec.zone_force ? (num(spec.zone_force->x(), 1) + "," + num(spec.zone_force->y(), 1) + "," +
                                          num(spec.zone_force->z(), 1)).c_str()
                                       : "scenario",
                       static_cast<unsigned long long>(j.seed), r.success ? "success" : "FAIL", r.end_reason.c_str(),
                       r.sim_time_s, r.wall_s);
          cells[j.cell].trials[j.seed - first_seed] = std::move(r);
        } catch (const std::exception& e) {
          std::lock_guard<std::mutex> lock(mutex);
          if (error.empty()) error = e.what();
          next = queue.size();
        }
      }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < std::min<int>(jobs, static_cast<int>(queue.size())); ++t) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
    if (!error.empty()) throw gust::ConfigError(error);
    if (!trace_file.empty()) {
      std::ofstream out(trace_file);
      if (!out) throw gust::ConfigError("--trace: cannot write " + trace_file);
      out << "method,fx,fy,fz,seed,t,x,y,z,vx,vy,vz,ax_cmd,ay_cmd,az_cmd,fx_true,fy_true,fz_true,fx_est,fy_est,"
             "fz_est,clearance,yaw,ref_x,ref_y,ref_z\n";
      for (const auto& c : cells)
        for (size_t k = 0; k < c.trials.size(); ++k)
          for (const auto& q : c.trials[k].trace) {
            const Eigen::Vector3d f = c.force.value_or(Eigen::Vector3d::Constant(std::nan("")));
            out << to_string(c.method) << ',' << f.x() << ',' << f.y() << ',' << f.z() << ',' << first_seed + k << ','
                << q.t_s;
            for (const Eigen::Vector3d* v : {&q.position, &q.velocity, &q.a_cmd, &q.force_true, &q.force_est})
              out << ',' << v->x() << ',' << v->y() << ',' << v->z();
            out << ',' << q.clearance_m << ',' << q.yaw_rad << ',' << q.reference.x() << ',' << q.reference.y() << ','
                << q.reference.z() << '\n';
          }
      std::fprintf(stderr, "trace: %s\n", trace_file.c_str());
    }

    std::printf("%-18s %-14s %-18s %6s %8s %10s %10s %10s %10s %8s %9s\n", "method", "force", "fault", "trials",
                "success", "time s", "cost", "clear m", "path err m", "replans", "nmpc ms");
    std::string json = "[";
#ifdef GUST_HAVE_VIZ
    std::vector<gust::viz::ReportRow> report_rows;
#endif
    for (const auto& c : cells) {
      int ok = 0;
      double time_sum = 0, cost_sum = 0, replans = 0;
      int collisions = 0, replans_max = 0, brakes = 0, unconstrained = 0, fallbacks = 0, nmpc_failures = 0, refused = 0;
      int reduced_tube = 0, violated = 0;
      // Tracking mission: the paper's window (successful trials, as time and cost).
      double window_cost = 0, window_ideal = 0, window_s = 0, rms_sq = 0;
      int windows = 0;
      double clear = std::numeric_limits<double>::infinity(), path_error = 0;
      std::vector<double> ms;
      for (const auto& t : c.trials) {
        if (t.success) {
          ++ok;
          time_sum += t.traj_time_s;
          cost_sum += t.control_cost;
          if (std::isfinite(t.window_control_cost)) {
            ++windows;
            window_cost += t.window_control_cost;
            window_ideal += t.window_ideal_cost;
            window_s += t.window_s;
            rms_sq += t.rms_path_error_m * t.rms_path_error_m;
          }
        }
        clear = std::min(clear, t.min_clearance_m);
        path_error = std::max(path_error, t.max_path_error_m);
        replans += t.replans;
        replans_max = std::max(replans_max, t.replans);
        collisions += t.collision ? 1 : 0;
        brakes += t.brake_events;
        unconstrained += t.unconstrained_cycles;
        fallbacks += t.corridor_fallbacks;
        nmpc_failures += t.nmpc_failures;
        refused += t.refused_forces;
        reduced_tube += t.reduced_tube_cycles;
        violated += t.corridor_violation_cycles;
        ms.insert(ms.end(), t.nmpc_ms.begin(), t.nmpc_ms.end());
      }
      const double n = static_cast<double>(c.trials.size());
      const double rate = ok / n;
      // Time and cost over the successful trials (as the paper reports them).
      const double tt = ok ? time_sum / ok : std::nan(""), cost = ok ? cost_sum / ok : std::nan("");
      const std::string force = c.force ? num(c.force->x(), 2) + "," + num(c.force->y(), 2) + "," + num(c.force->z(), 2)
                                        : "scenario";
      std::printf("%-18s %-14s %-18s %6zu %8.2f %10s %10s %10s %10s %8.2f %9s\n", to_string(c.method), force.c_str(),
                  c.fault ? c.fault->name.c_str() : "-", c.trials.size(), rate, num(tt, 2).c_str(), num(cost, 2).c_str(), num(clear, 3).c_str(),
                  num(path_error, 3).c_str(), replans / n, num(median(ms), 3).c_str());
#ifdef GUST_HAVE_VIZ
      report_rows.push_back(gust::viz::ReportRow{scenario, to_string(c.method), c.force, static_cast<int>(c.trials.size()),
                                                 rate, tt, cost, clear, replans / n, median(ms)});
#endif
      if (json.size() > 1) json += ",";
      json += "{\"scenario\":\"" + scenario + "\",\"method\":\"" + to_string(c.method) + "\",\"force\":" +
              (c.force ? "[" + force + "]" : "null") +
              ",\"fault\":" + (c.fault ? "\"" + c.fault->name + "\"" : std::string("null")) + ",\"trials\":" + std::to_string(c.trials.size()) +
              ",\"success_rate\":" + num(rate, 3) + ",\"traj_time_s\":" + num(tt, 3) + ",\"control_cost\":" +
              num(cost, 3) + ",\"min_clearance_m\":" + num(clear, 3) + ",\"max_path_error_m\":" + num(path_error, 3) + ",\"replans_mean\":" + num(replans / n, 2) +
              ",\"collisions\":" + std::to_string(collisions) + ",\"replans_max\":" + std::to_string(replans_max) + ",\"brake_events\":" + std::to_string(brakes) +
              ",\"corridor_fallback_cycles\":" + std::to_string(fallbacks) +
              ",\"unconstrained_cycles\":" + std::to_string(unconstrained) +
              ",\"nmpc_failed_cycles\":" + std::to_string(nmpc_failures) +
              ",\"refused_forces\":" + std::to_string(refused) +
              ",\"reduced_tube_cycles\":" + std::to_string(reduced_tube) +
              ",\"corridor_violation_cycles\":" + std::to_string(violated) +
              ",\"nmpc_ms_median\":" + num(median(ms), 3);
      if (windows > 0)
        json += ",\"window_s\":" + num(window_s / windows, 3) + ",\"window_control_cost\":" + num(window_cost / windows, 3) +
                ",\"window_ideal_cost\":" + num(window_ideal / windows, 3) +
                ",\"rms_path_error_m\":" + num(std::sqrt(rms_sq / windows), 3);
      json += "}";
    }
#ifdef GUST_HAVE_VIZ
    if (!report_dir.empty()) {
      // Top views show the first seed's obstacles (seeds may move the scenario's trees).
      const gust::sim::Scenario world = gust::sim::load_scenario_file(scenario, first_seed);
      std::vector<gust::viz::ReportTrace> traces;
      for (size_t i = 0; i < cells.size(); ++i) {
        const auto& t = cells[i].trials.front();
        traces.push_back(gust::viz::ReportTrace{to_string(cells[i].method), cells[i].force, first_seed, t.success,
                                                t.end_reason, gust::viz::to_report_samples(t.trace)});
      }
      gust::viz::ReportOptions options;
      options.subtitle = "gust_bench --scenario " + scenario + " --methods " + methods +
                         (forces.empty() ? "" : " --forces '" + forces + "'") + " --seeds " + std::to_string(seeds) +
                         " · " + gust::version_string();
      const std::string path = gust::viz::write_report(report_dir, report_rows, traces, gust::viz::report_world(world),
                                                       options);
      std::fprintf(stderr, "report: %s\n", path.c_str());
    }
#endif
    std::cout << json << "]" << std::endl;
    return 0;
  });
}
