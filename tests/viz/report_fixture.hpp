// Synthetic report data shared by the report test and gust_viz_report_sample (the page
// the browser test opens): wind_corridor-like world, two methods, two forces.
#pragma once

#include <cmath>

#include "gust/viz/report.hpp"

namespace gust::viz {

struct ReportData {
  std::vector<ReportRow> rows;
  std::vector<ReportTrace> traces;
  ReportWorld world;
};

inline ReportData sample_report_data() {
  ReportData d;
  d.world.scenario = "wind_corridor";
  d.world.bounds_min = {-3, -6, -1};
  d.world.bounds_max = {22, 6, 4};
  d.world.boxes = {{{8.5, 1.1, 1.75}, {3.0, 0.1, 1.75}, 0.0}, {{8.5, -1.1, 1.75}, {3.0, 0.1, 1.75}, 0.0}};
  d.world.cylinders = {{{2.5, 1.6}, 0.3}, {{2.8, -1.9}, 0.35}};
  d.world.zones = {WindZone{"wind", {5, -6, -1}, {12, 6, 4}, {0, 1, 0}}};
  d.world.start = {0, 0, 1.2};
  d.world.goals = {{18, 0, 1.2}};
  const char* methods[] = {"proposed", "unaware+observer"};
  const Eigen::Vector3d forces[] = {{0, 1, 0}, {0, 2, 0}};
  for (int m = 0; m < 2; ++m)
    for (int f = 0; f < 2; ++f) {
      ReportRow r;
      r.scenario = "wind_corridor";
      r.method = methods[m];
      r.force = forces[f];
      r.trials = 4;
      r.success_rate = m == 0 ? 1.0 : 0.75 - 0.25 * f;
      r.traj_time_s = 14.0 + f;
      r.control_cost = 20.0 + 5 * m;
      r.min_clearance_m = 0.3 - 0.1 * m;
      r.replans_mean = 1.5;
      r.nmpc_ms_median = 4.2;
      d.rows.push_back(r);
      ReportTrace t;
      t.method = methods[m];
      t.force = forces[f];
      t.seed = 1;
      t.success = r.success_rate == 1.0;
      t.end_reason = t.success ? "all goals reached" : "collision";
      for (int i = 0; i <= 150; ++i) {
        ReportSample s;
        s.t_s = 0.1 * i;
        const double x = 18.0 * i / 150.0;
        const bool in_zone = x > 5 && x < 12;
        const double push = in_zone ? (m == 0 ? 0.1 : 0.4 * (f + 1)) * std::sin((x - 5) / 7 * M_PI) : 0.0;
        s.position = {x, push, 1.2};
        s.velocity = {1.2, 0, 0};
        s.a_cmd = {0, in_zone ? -forces[f].y() * (m == 0 ? 1.0 : 0.6) : 0.0, 0};
        s.force_true = in_zone ? forces[f] : Eigen::Vector3d::Zero();
        s.force_est = in_zone && x > 5.6 ? Eigen::Vector3d(forces[f] * 0.95) : Eigen::Vector3d::Zero();
        s.clearance_m = 0.8 - std::abs(push);
        t.samples.push_back(s);
      }
      d.traces.push_back(t);
    }
  return d;
}

}  // namespace gust::viz
