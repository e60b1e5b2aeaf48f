// The report's world (top views) from a sim scenario: obstacles, bounds, wind zones, start
// and goals. Header-only, for callers that already link gust_sim_lib (gust_bench, gust_viz);
// the report library itself does not depend on the sim.
#pragma once

#include "gust/sim/scenario.hpp"
#include "gust/viz/report.hpp"

namespace gust::viz {

inline ReportWorld report_world(const sim::Scenario& s) {
  ReportWorld w;
  w.scenario = s.name;
  w.bounds_min = s.world.bounds_min;
  w.bounds_max = s.world.bounds_max;
  for (const auto& b : s.world.boxes) w.boxes.push_back(ReportBox{b.center, b.half_extents, b.yaw});
  for (const auto& c : s.world.cylinders) w.cylinders.push_back(ReportCylinder{c.center, c.radius});
  for (const auto& z : s.forces.zones) w.zones.push_back(WindZone{z.name, z.min, z.max, z.force});
  w.start = s.start_position;
  w.goals = s.goals;
  return w;
}

}  // namespace gust::viz
