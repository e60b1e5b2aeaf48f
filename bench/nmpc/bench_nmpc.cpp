// gust_bench_nmpc: the NMPC in closed loop on its own model (RK4, 10 sub-steps per
// stage) with an unmodelled force, N = 20, 16 halfspaces per stage, seeded random
// references (curved paths at 0.5-1.8 m/s, yaw along the velocity) and corridors
// (random polytopes of 16 halfspaces around each reference sample, 0.5-2 m away).
// Every cycle runs the RTI step (safe ellipsoids + one QP) and, on a second solver
// instance, a fully converged SQP on the same problem.
//
//   gust_bench_nmpc [--scenarios S] [--cycles C] [--seed X] [--dump DIR] [--dump-max M]
//                   [--verbose]   (per-cycle iterations and times on stderr)
//                   [--qp-initial-mu X] [--qp-initial-slack X] [--qp-soft-fraction X]
//                   (QpOptions of the interior point's starting point, for tuning)
//                   [--recorded-grid]  (the recorded QPs solved again for a grid of those
//                   three, one stderr line per point)
//
// --dump DIR writes the first M (default 50) RTI QPs to DIR/qp_<scenario>_<cycle>.txt
// in the format of gust/nmpc/ocp_qp_io.hpp, each with its solution (the QP that was
// solved: NmpcSolver::last_qp).
//
// Recorded closed-loop QPs (issue 21; --no-recorded skips them, --recorded-dump DIR also
// writes them as text): whole-stack lockstep trials (gust::closed_loop::run_trial,
// shipped configs) of Table II (wind_corridor at (0, 2, 0) and (0, 3, 0)) and Table III
// (gap_crosswind, turbulent_forest, payload_step), seed 1 each: replans, corridor
// switches, force steps and saturation included. Every 4th QP the NMPC solved is kept and
// solved again here, alone, by the same OcpQpSolver at the NMPC's tolerance:
// recorded_qp_ms_median / recorded_qp_iterations_median / recorded_converged_fraction;
// recorded_rti_ms_p99 is the 99th percentile of the NMPC's whole solve_rti call (reachable
// set, linearisation, QP, KKT check) over every cycle of those flights, measured in the
// flight as thread CPU time (NmpcSummary::cpu_ms; the stack shares the machine).
// Last stdout line: one JSON object (times in ms). rti_call_cpu_ms / sqp_converged_cpu_ms:
// thread CPU time of the whole solve_rti / solve_converged call (robust to preemption).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <random>
#include <ctime>
#include <string>
#include <vector>

#ifdef GUST_HAVE_CLOSED_LOOP
#include "gust/closed_loop/trial.hpp"
#endif
#include "gust/nmpc/nmpc_solver.hpp"
#include "gust/nmpc/ocp_qp_io.hpp"

using namespace gust::nmpc;

namespace {

struct Path {
  Eigen::Vector3d origin, dir, side;
  double speed, amplitude, omega;
  Eigen::Vector3d position(double t) const {
    return origin + dir * speed * t + side * amplitude * std::sin(omega * t) +
           Eigen::Vector3d(0, 0, 0.3 * std::sin(0.5 * omega * t));
  }
  Eigen::Vector3d velocity(double t) const {
    return dir * speed + side * amplitude * omega * std::cos(omega * t) +
           Eigen::Vector3d(0, 0, 0.15 * omega * std::cos(0.5 * omega * t));
  }
};

// Thread CPU time, ms: unlike the solver's wall-clock timings it excludes the time the
// thread is preempted (the bench machine is often shared).
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const size_t i = std::min(v.size() - 1, static_cast<size_t>(q * (v.size() - 1) + 0.5));
  return v[i];
}

struct RecordedQps {
  std::vector<std::unique_ptr<NmpcQp>> qps;
  std::vector<double> rti_ms;  // every cycle's solve_rti CPU time, from the flights
  int flights = 0, failed_flights = 0;
};

// The recorded QPs solved again alone, each once.
struct QpStats {
  std::vector<double> ms, iterations;
  int converged = 0;
  double converged_fraction() const {
    return ms.empty() ? 0.0 : static_cast<double>(converged) / static_cast<double>(ms.size());
  }
};

#ifdef GUST_HAVE_CLOSED_LOOP
// The closed-loop flights whose QPs are recorded (file comment).
void record_flights(const std::string& dump_dir, RecordedQps* out) {
  struct Flight {
    const char* scenario;
    std::optional<Eigen::Vector3d> force;
  };
  const Flight flights[] = {{"wind_corridor", Eigen::Vector3d(0, 2, 0)},
                            {"wind_corridor", Eigen::Vector3d(0, 3, 0)},
                            {"gap_crosswind", std::nullopt},
                            {"turbulent_forest", std::nullopt},
                            {"payload_step", std::nullopt}};
  const std::string root = GUST_SOURCE_DIR;
  int n = 0;
  for (const Flight& f : flights) {
    gust::closed_loop::TrialSpec spec;
    spec.scenario_file = root + "/config/scenarios/" + f.scenario + ".yaml";
    spec.config_dir = root + "/config";
    spec.zone_force = f.force;
    spec.seed = 1;
    spec.trace_period_s = 0;
    int cycle = 0;
    spec.on_nmpc_qp = [&](const NmpcQp& qp, const NmpcQpSolution& sol, const NmpcSummary& s) {
      out->rti_ms.push_back(s.cpu_ms);
      if (cycle++ % 4 != 0 || s.termination == NmpcTermination::kInvalidInput) return;
      out->qps.push_back(std::make_unique<NmpcQp>(qp));
      if (!dump_dir.empty()) {
        std::ofstream file(dump_dir + "/recorded_" + std::to_string(n++) + ".txt");
        write_ocp_qp(file, qp, &sol);
      }
    };
    std::fprintf(stderr, "recording the NMPC's QPs: %s%s\n", f.scenario,
                 f.force ? (" at (" + std::to_string(f.force->y()) + " m/s^2 along y)").c_str() : "");
    const gust::closed_loop::TrialResult r = gust::closed_loop::run_trial(spec);
    ++out->flights;
    if (!r.success) ++out->failed_flights;
  }
}
#else
void record_flights(const std::string&, RecordedQps*) {
  std::fprintf(stderr, "recorded QPs: not built (needs every component for gust_closed_loop)\n");
}
#endif

QpStats solve_recorded(const QpOptions& options, const std::vector<std::unique_ptr<NmpcQp>>& qps) {
  NmpcQpSolver solver(options);
  auto sol = std::make_unique<NmpcQpSolution>();
  QpStats out;
  for (const auto& qp : qps) {
    const double c0 = thread_cpu_ms();
    const QpSummary s = solver.solve(*qp, sol.get());
    out.ms.push_back(thread_cpu_ms() - c0);
    out.iterations.push_back(s.iterations);
    if (s.termination == QpTermination::kConverged) ++out.converged;
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int scenarios = 10, cycles = 100, dump_max = 50;
  unsigned seed = 1;
  std::string dump_dir, recorded_dump;
  bool verbose = false, recorded = true, recorded_grid = false;
  double qp_initial_mu = -1, qp_initial_slack = -1, qp_soft_fraction = -1;  // < 0: default
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "missing value for %s\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenarios") scenarios = std::stoi(next());
    else if (a == "--cycles") cycles = std::stoi(next());
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(next()));
    else if (a == "--dump") dump_dir = next();
    else if (a == "--dump-max") dump_max = std::stoi(next());
    else if (a == "--verbose") verbose = true;
    else if (a == "--no-recorded") recorded = false;
    else if (a == "--recorded-dump") recorded_dump = next();
    else if (a == "--recorded-grid") recorded_grid = true;
    else if (a == "--qp-initial-mu") qp_initial_mu = std::stod(next());
    else if (a == "--qp-initial-slack") qp_initial_slack = std::stod(next());
    else if (a == "--qp-soft-fraction") qp_soft_fraction = std::stod(next());
    else {
      std::fprintf(stderr, "usage: gust_bench_nmpc [--scenarios S] [--cycles C] [--seed X] "
                           "[--dump DIR] [--dump-max M] [--verbose] [--qp-initial-mu X]\n"
                           "       [--qp-initial-slack X] [--qp-soft-fraction X] [--no-recorded]\n"
                           "       [--recorded-dump DIR] [--recorded-grid]\n");
      return 2;
    }
  }
  if (!dump_dir.empty()) std::filesystem::create_directories(dump_dir);
  if (!recorded_dump.empty()) std::filesystem::create_directories(recorded_dump);

  NmpcConfig config;
  if (qp_initial_mu > 0) config.qp.initial_mu = qp_initial_mu;
  if (qp_initial_slack > 0) config.qp.initial_slack = qp_initial_slack;
  if (qp_soft_fraction > 0) config.qp.soft_multiplier_fraction = qp_soft_fraction;
  const ModelParams& model = config.model;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> rti_ms, cycle_ms, frs_ms, qp_ms, conv_ms, qp_it, viol, sqp_it, conv_qp_it;
  std::vector<double> call_cpu_ms, conv_cpu_ms;
  int dumped = 0, rti_unusable = 0, converged = 0, conv_calls = 0, short_steps = 0, merit_failures = 0;
  double worst_violation = 0;

  for (int sc = 0; sc < scenarios; ++sc) {
    Path path;
    const double heading = 2 * M_PI * u01(rng);
    path.origin = Eigen::Vector3d(0, 0, 1.5);
    path.dir = Eigen::Vector3d(std::cos(heading), std::sin(heading), 0);
    path.side = Eigen::Vector3d(-std::sin(heading), std::cos(heading), 0);
    path.speed = 0.5 + 1.3 * u01(rng);
    path.amplitude = 0.5 + 1.0 * u01(rng);
    path.omega = 0.3 + 0.5 * u01(rng);
    const Eigen::Vector3d nominal(2 * u01(rng) - 1, 2 * u01(rng) - 1, 0.5 * (2 * u01(rng) - 1));
    const Eigen::Vector3d unmodelled = 0.4 * Eigen::Vector3d(2 * u01(rng) - 1, 2 * u01(rng) - 1,
                                                              2 * u01(rng) - 1);
    // Corridor polytopes: a fresh random polytope every 10 reference samples.
    std::vector<StagePolytope> polys;
    auto polytope_at = [&](int sample) -> const StagePolytope& {
      const int id = sample / 10;
      while (static_cast<int>(polys.size()) <= id) {
        StagePolytope poly;
        poly.count = 16;
        const Eigen::Vector3d c = path.position((polys.size() * 10 + 5) * model.ts);
        for (int h = 0; h < 16; ++h) {
          Eigen::Vector3d n(gauss(rng), gauss(rng), gauss(rng));
          n.normalize();
          poly.halfspaces[h].normal = n;
          poly.halfspaces[h].offset = n.dot(c) + 0.9 + 1.5 * u01(rng);
        }
        polys.push_back(poly);
      }
      return polys[id];
    };
    NmpcSolver rti(config);
    NmpcSolver full(config);
    State x = State::Zero();
    x.segment<3>(kPos) = path.position(0);
    x[kYaw] = heading;
    Input applied = Input::Zero();
    for (int cyc = 0; cyc < cycles; ++cyc) {
      NmpcProblem p;
      p.x0 = x;
      p.last_input = applied;
      p.nominal_force = nominal;
      for (int k = 0; k <= kN; ++k) {
        const double t = (cyc + k) * model.ts;
        p.reference[k].position = path.position(t);
        p.reference[k].velocity = path.velocity(t);
        const Eigen::Vector3d v = path.velocity(t);
        p.reference[k].yaw = std::atan2(v.y(), v.x());
        p.corridor[k] = polytope_at(cyc + k);
      }
      NmpcPrediction pred;
      const double c0 = thread_cpu_ms();
      const NmpcSummary s = rti.solve_rti(p, &pred);
      call_cpu_ms.push_back(thread_cpu_ms() - c0);
      rti_ms.push_back(s.rti_ms);
      cycle_ms.push_back(s.frs_ms + s.rti_ms);
      frs_ms.push_back(s.frs_ms);
      qp_ms.push_back(s.qp_ms);
      qp_it.push_back(s.qp_iterations);
      viol.push_back(s.max_violation);
      worst_violation = std::max(worst_violation, s.max_violation);
      if (!s.usable) ++rti_unusable;
      if (!dump_dir.empty() && dumped < dump_max) {
        std::ofstream f(dump_dir + "/qp_" + std::to_string(sc) + "_" + std::to_string(cyc) +
                        ".txt");
        write_ocp_qp(f, rti.last_qp(), &rti.last_qp_solution());
        ++dumped;
      }
      NmpcPrediction pc;
      const double c1 = thread_cpu_ms();
      const NmpcSummary sc_full = full.solve_converged(p, &pc);
      conv_cpu_ms.push_back(thread_cpu_ms() - c1);
      conv_ms.push_back(sc_full.total_ms);
      sqp_it.push_back(sc_full.sqp_iterations);
      conv_qp_it.push_back(sc_full.qp_iterations);
      ++conv_calls;
      if (sc_full.termination == NmpcTermination::kConverged) ++converged;
      short_steps += sc_full.short_steps;
      merit_failures += sc_full.merit_failures;
      if (verbose)
        std::fprintf(stderr,
                     "sc %d cyc %d rti qp_it %d %.3f ms | conv %s sqp_it %d qp_it %d kkt %.2e "
                     "%.3f ms\n",
                     sc, cyc, s.qp_iterations, s.rti_ms, to_string(sc_full.termination),
                     sc_full.sqp_iterations, sc_full.qp_iterations, sc_full.kkt_residual,
                     sc_full.total_ms);
      // Apply u_0 for one stage on the model with the true force.
      applied = pred.u[0];
      ModelParams fine = model;
      fine.ts = model.ts / 10;
      for (int i = 0; i < 10; ++i) x = rk4_step(fine, x, applied, nominal + unmodelled);
    }
  }
  RecordedQps rec;
  QpStats rec_stats;
  if (recorded) {
    record_flights(recorded_dump, &rec);
    rec_stats = solve_recorded(config.qp, rec.qps);
  }
  if (recorded && recorded_grid) {
    // The interior point's starting point on the recorded QPs (QpOptions initial_mu,
    // initial_slack, soft_multiplier_fraction), one stderr line per point: iterations are
    // exact, the times are the machine's.
    for (const double mu : {0.01, 0.1, 1.0, 10.0})
      for (const double slack : {0.01, 0.1, 1.0})
        for (const double fraction : {0.01, 0.1, 0.5}) {
          QpOptions o = config.qp;
          o.initial_mu = mu;
          o.initial_slack = slack;
          o.soft_multiplier_fraction = fraction;
          const QpStats g = solve_recorded(o, rec.qps);
          std::fprintf(stderr,
                       "grid initial_mu %.2f initial_slack %.2f soft_fraction %.2f: iterations median %.1f p90 %.1f, "
                       "%.4f ms median, converged %.4f\n",
                       mu, slack, fraction, percentile(g.iterations, 0.5), percentile(g.iterations, 0.9),
                       percentile(g.ms, 0.5), g.converged_fraction());
        }
  }
  std::string recorded_json;
  if (recorded) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  ", \"recorded_qp_ms_median\": %.4f, \"recorded_qp_iterations_median\": %.1f, "
                  "\"recorded_rti_ms_p99\": %.4f, \"recorded_converged_fraction\": %.4f, \"recorded_qps\": %zu, "
                  "\"recorded_flights\": %d, \"recorded_failed_flights\": %d",
                  percentile(rec_stats.ms, 0.5), percentile(rec_stats.iterations, 0.5), percentile(rec.rti_ms, 0.99),
                  rec_stats.converged_fraction(),
                  rec.qps.size(), rec.flights, rec.failed_flights);
    recorded_json = buf;
  }
  std::printf(
      "{\"rti_ms_median\": %.4f, \"rti_ms_p99\": %.4f, \"cycle_ms_median\": %.4f, "
      "\"cycle_ms_p99\": %.4f, \"frs_ms_median\": %.4f, \"qp_ms_median\": %.4f, "
      "\"qp_iterations_median\": %.1f, \"sqp_converged_ms_median\": %.4f, "
      "\"sqp_converged_iterations_median\": %.1f, \"sqp_converged_qp_iterations_median\": %.1f, "
      "\"sqp_converged_fraction\": %.3f, \"sqp_short_steps\": %d, \"sqp_merit_failures\": %d, "
      "\"rti_call_cpu_ms_median\": %.4f, "
      "\"sqp_converged_cpu_ms_median\": %.4f, \"max_violation_m\": %.4f, \"rti_unusable\": %d, "
      "\"samples\": %zu, \"halfspaces_per_stage\": 16, \"horizon\": %d%s}\n",
      percentile(rti_ms, 0.5), percentile(rti_ms, 0.99), percentile(cycle_ms, 0.5),
      percentile(cycle_ms, 0.99), percentile(frs_ms, 0.5), percentile(qp_ms, 0.5),
      percentile(qp_it, 0.5), percentile(conv_ms, 0.5), percentile(sqp_it, 0.5),
      percentile(conv_qp_it, 0.5),
      conv_calls ? static_cast<double>(converged) / conv_calls : 0.0, short_steps, merit_failures,
      percentile(call_cpu_ms, 0.5), percentile(conv_cpu_ms, 0.5), worst_violation,
      rti_unusable, rti_ms.size(), kN, recorded_json.c_str());
  return 0;
}
