// The results report: one self-contained HTML page (inline SVG and CSS, no script, no
// network) with the results table and the figures of a closed-loop benchmark:
//   1. success rate vs force, one line per method;
//   2. top views (x-y) of the trajectories through the wind zone, coloured by the
//      commanded lateral acceleration a_y (after Fig. 6 of the seed paper), one panel per
//      trace (rows: force, columns: method);
//   3. estimated vs true external force over time, one panel per trace.
// Plain structs of its own (no dependency on the closed loop): gust_bench converts its
// rows and TrialResult::trace into these.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "gust/viz/scene.hpp"

namespace gust::viz {

// One row of the results table: a (method, force) cell over its trials.
struct ReportRow {
  std::string scenario;
  std::string method;                   // "proposed", "unaware", "unaware+observer"
  std::optional<Eigen::Vector3d> force; // m/s^2, the zone force; nullopt: the scenario's own
  int trials = 0;
  double success_rate = 0.0;            // [0, 1]
  double traj_time_s = 0.0;             // mean over successful trials (NaN: none)
  double control_cost = 0.0;            // mean over successful trials, m^2/s^3 (NaN: none)
  double min_clearance_m = 0.0;         // over all trials
  double replans_mean = 0.0;
  double nmpc_ms_median = 0.0;
};

struct ReportSample {
  double t_s = 0.0;                      // sim time
  Eigen::Vector3d position{0, 0, 0};     // m, world, true
  Eigen::Vector3d velocity{0, 0, 0};     // m/s
  Eigen::Vector3d a_cmd{0, 0, 0};        // m/s^2, world, commanded acceleration
  Eigen::Vector3d force_true{0, 0, 0};   // m/s^2, mass-normalised
  Eigen::Vector3d force_est{0, 0, 0};    // m/s^2
  double clearance_m = 0.0;
};

// One trial's trace (typically the first seed of each cell).
struct ReportTrace {
  std::string method;
  std::optional<Eigen::Vector3d> force;
  uint64_t seed = 0;
  bool success = false;
  std::string end_reason;
  std::vector<ReportSample> samples;
};

// Obstacles for the top views: boxes (yawed about z) and vertical cylinders.
struct ReportBox {
  Eigen::Vector3d center{0, 0, 0};
  Eigen::Vector3d half_extents{0, 0, 0};
  double yaw = 0.0;  // rad
};
struct ReportCylinder {
  Eigen::Vector2d center{0, 0};
  double radius = 0.0;
};
struct ReportWorld {
  std::string scenario;  // name
  Eigen::Vector3d bounds_min{0, 0, 0};
  Eigen::Vector3d bounds_max{0, 0, 0};
  std::vector<ReportBox> boxes;
  std::vector<ReportCylinder> cylinders;
  std::vector<WindZone> zones;
  Eigen::Vector3d start{0, 0, 0};
  std::vector<Eigen::Vector3d> goals;
};

struct ReportOptions {
  std::string title = "Gust closed-loop results";
  int max_trajectory_panels = 24;
  int max_force_panels = 12;
  // Shown under the title (command line, commit, date: whatever the caller knows).
  std::string subtitle;
};

// Copies any range of samples with the fields of ReportSample (t_s, position, velocity,
// a_cmd, force_true, force_est, clearance_m), e.g. closed_loop::TrialResult::trace, without
// this library depending on the producer.
template <class Samples>
std::vector<ReportSample> to_report_samples(const Samples& samples) {
  std::vector<ReportSample> out;
  for (const auto& s : samples)
    out.push_back(ReportSample{s.t_s, s.position, s.velocity, s.a_cmd, s.force_true, s.force_est, s.clearance_m});
  return out;
}

// The HTML text.
std::string render_report(const std::vector<ReportRow>& rows, const std::vector<ReportTrace>& traces,
                          const ReportWorld& world, const ReportOptions& options = {});

// Creates `dir` (and parents) and writes dir/index.html; returns that path. Throws
// std::runtime_error naming the path when the folder or file cannot be written.
std::string write_report(const std::string& dir, const std::vector<ReportRow>& rows,
                         const std::vector<ReportTrace>& traces, const ReportWorld& world,
                         const ReportOptions& options = {});

}  // namespace gust::viz
