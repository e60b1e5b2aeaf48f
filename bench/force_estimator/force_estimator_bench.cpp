// Force estimator on the simulator: figure-8 at 1 m/s with yaw changes, world-frame force
// steps (2, 0, 0) m/s^2 at t = 10 s held 8 s, then (0, 0, -1) from t = 20 s, and a null
// run without force. Deterministic seeds. Last stdout line: one JSON object.
#include <algorithm>
#include <cstdio>
#include <string>

#include "gust/force_estimator/sim_run.hpp"

using namespace gust::force_estimator;

namespace {
std::string vec(const Eigen::Vector3d& v) {
  char b[128];
  std::snprintf(b, sizeof b, "[%.4f,%.4f,%.4f]", v.x(), v.y(), v.z());
  return b;
}
}  // namespace

int main(int argc, char** argv) {
  // Options: -v (per keyframe lines), key=value overrides of the estimator config for
  // tuning: random_walk, huber.
  bool verbose = false;
  SimRunOptions o;
  EstimatorConfig cfg = matched_config(o);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-v") verbose = true;
    else if (a.rfind("random_walk=", 0) == 0) cfg.force_random_walk = std::stod(a.substr(12));
    else if (a.rfind("huber=", 0) == 0) cfg.force_huber = std::stod(a.substr(6));
    else {
      std::fprintf(stderr, "unknown argument '%s'\n", a.c_str());
      return 2;
    }
  }
  o.seed = 7;
  o.duration_s = 30.0;
  o.steps = {{10.0, {2.0, 0.0, 0.0}}, {18.0, {0.0, 0.0, 0.0}}, {20.0, {0.0, 0.0, -1.0}}};
  const SimRunResult run = run_on_sim(o, &cfg);
  const ForceMetrics m = evaluate(run, o.steps);

  SimRunOptions null_o = o;
  null_o.seed = 8;
  null_o.steps.clear();
  const SimRunResult null_run = run_on_sim(null_o, &cfg);
  const ForceMetrics n = evaluate(null_run, null_o.steps);

  if (verbose) {
    for (const auto& k : run.keyframes) {
      const auto& e = k.estimate;
      std::printf("t=%.2f %s valid=%d F=%s true=%s sig=%s ba=%s ms=%.2f\n", gust::to_sec(e.stamp),
                  to_string(e.status), e.valid, vec(e.force).c_str(), vec(k.true_force).c_str(),
                  vec(e.force_sigma).c_str(), vec(e.accel_bias).c_str(), e.solve_ms);
    }
  }
  {
    double pre = 0, sol = 0, mar = 0, cov = 0, tot = 0;
    int it = 0;
    for (const auto& s : run.summaries) {
      pre += s.preintegration_ms;
      sol += s.solve_ms;
      mar += s.marginalization_ms;
      cov += s.covariance_ms;
      tot += s.total_ms;
      it += s.iterations_used;
    }
    const double n_s = static_cast<double>(std::max<size_t>(run.summaries.size(), 1));
    std::printf("mean ms: preint %.3f solve %.3f marg %.3f cov %.3f total %.3f iterations %.2f\n",
                pre / n_s, sol / n_s, mar / n_s, cov / n_s, tot / n_s, it / n_s);
  }
  std::printf("steps: settle_ms");
  for (double s : m.settle_ms) std::printf(" %.0f", s);
  std::printf("\nmain run: rmse %s nees %.2f within3sigma %.3f odom_rmse %.4f resets %lld drops %lld\n",
              vec(m.rmse_per_axis).c_str(), m.nees_mean, m.within_3sigma,
              run.odometry_position_rmse_m, static_cast<long long>(run.resets),
              static_cast<long long>(run.drops.total()));
  std::printf("null run: rmse %s bias_err_max %.4f\n", vec(n.rmse_per_axis).c_str(), n.bias_error_max);

  const double null_rmse = n.rmse_per_axis.maxCoeff();
  const double bias_err = std::max(m.bias_error_max, n.bias_error_max);
  std::printf(
      "{\"step_settle_ms\":%.0f,\"rmse_per_axis\":%s,\"null_rmse\":%.4f,\"bias_err_max\":%.4f,"
      "\"pos_rmse_m\":%.4f,\"solve_ms_median\":%.3f,\"solve_ms_max\":%.3f}\n",
      m.settle_ms_max, vec(m.rmse_per_axis).c_str(), null_rmse, bias_err, m.position_rmse_m,
      m.solve_ms_median, m.solve_ms_max);
  return 0;
}
