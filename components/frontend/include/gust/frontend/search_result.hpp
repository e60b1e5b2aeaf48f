// The front end's output: a time-parameterised piecewise-polynomial path (world frame,
// z up, SI units). Segments are cubics in local time; the search's primitives are
// constant-acceleration segments (c3 = 0) and the final analytic shot is a full cubic.
// Accelerations are TOTAL (input + nominal force), excluding gravity, as in the
// `reference_path` message; the input the vehicle must produce is a - nominal_force.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gust/core/time.hpp"

namespace gust::frontend {

struct PathState {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m/s^2, total (input + nominal force)
};

struct PathPoint {
  double t = 0.0;    // s since SearchResult::start_time
  TimeNs stamp = 0;  // ns, start_time + t
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  double yaw = 0.0;  // rad, along the horizontal velocity (held when slower than yaw_min_speed)
};

// What `reference_path` carries: uniform samples plus the force the search assumed.
struct SampledPath {
  TimeNs start_time = 0;  // ns, stamp of points[0]
  double dt = 0.0;        // s, spacing of the samples
  Eigen::Vector3d nominal_force = Eigen::Vector3d::Zero();  // m/s^2, world, mass-normalised
  bool reaches_goal = false;  // false: partial path toward a goal beyond the horizon
  std::vector<PathPoint> points;
};

struct PathSegment {
  double t_start = 0.0;   // s since start_time
  double duration = 0.0;  // s
  // p(s) = c0 + c1 s + c2 s^2 + c3 s^3, s in [0, duration]; column k multiplies s^k.
  Eigen::Matrix<double, 3, 4> coeffs = Eigen::Matrix<double, 3, 4>::Zero();
  bool shot = false;  // the analytic connection to the goal (the last segment)
};

class SearchResult {
 public:
  // Cleared and refilled by KinodynamicAstar::search.
  std::vector<PathSegment> segments;  // contiguous in time, first at t = 0
  TimeNs start_time = 0;              // ns, bus time of the path's first point (input)
  Eigen::Vector3d nominal_force = Eigen::Vector3d::Zero();  // m/s^2, b the search assumed
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // m, the goal used (may be a substitute)
  bool reaches_goal = false;  // ends at `goal` with the goal velocity
  bool partial = false;       // ends at the horizon, toward a far goal
  double start_yaw = 0.0;     // rad, yaw held until the path is fast enough to define one
  double yaw_min_speed = 0.2;  // m/s (from SearchOptions)

  void clear();
  bool empty() const { return segments.empty(); }
  double duration() const;  // s

  // State at t (s since start_time). t < 0 gives the start; t > duration() extrapolates
  // the end state at constant velocity with zero acceleration (for goal-reaching paths,
  // whose end velocity is the goal velocity, 0 by default: hovering at the goal).
  PathState sample(double t) const;
  // The input acceleration the vehicle must produce at t: sample(t).a - nominal_force.
  Eigen::Vector3d input_acceleration(double t) const;

  // Samples at t_k = k dt, k = 0 .. ceil(duration / dt) (within 1e-9 s): constant dt,
  // strictly increasing, the path end included (the last sample lies at most dt past the
  // end, extrapolated as in sample()), one sample per time, so none is duplicated where
  // segments join (the released code emitted both ends of every segment). No points when
  // dt <= 0 or the path is empty.
  SampledPath sample_uniform(double dt) const;

 private:
  size_t segment_at(double t) const;
};

}  // namespace gust::frontend
