#include "gust/frontend/search_result.hpp"

#include <algorithm>
#include <cmath>

namespace gust::frontend {

namespace {

PathState eval(const PathSegment& s, double t) {
  const auto& c = s.coeffs;
  PathState out;
  out.p = c.col(0) + t * (c.col(1) + t * (c.col(2) + t * c.col(3)));
  out.v = c.col(1) + t * (2.0 * c.col(2) + 3.0 * t * c.col(3));
  out.a = 2.0 * c.col(2) + 6.0 * t * c.col(3);
  return out;
}

}  // namespace

void SearchResult::clear() {
  segments.clear();
  start_time = 0;
  nominal_force.setZero();
  goal.setZero();
  reaches_goal = false;
  partial = false;
  start_yaw = 0.0;
}

double SearchResult::duration() const {
  if (segments.empty()) return 0.0;
  return segments.back().t_start + segments.back().duration;
}

size_t SearchResult::segment_at(double t) const {
  // Last segment whose start is <= t.
  const auto it = std::upper_bound(segments.begin(), segments.end(), t,
                                   [](double x, const PathSegment& s) { return x < s.t_start; });
  return it == segments.begin() ? 0 : static_cast<size_t>(it - segments.begin()) - 1;
}

PathState SearchResult::sample(double t) const {
  if (segments.empty()) return {};
  if (t <= 0) return eval(segments.front(), 0.0);
  const double end = duration();
  if (t >= end) {
    PathState s = eval(segments.back(), segments.back().duration);
    s.p += s.v * (t - end);
    s.a.setZero();
    return s;
  }
  const PathSegment& seg = segments[segment_at(t)];
  return eval(seg, std::min(t - seg.t_start, seg.duration));
}

Eigen::Vector3d SearchResult::input_acceleration(double t) const {
  return sample(t).a - nominal_force;
}

SampledPath SearchResult::sample_uniform(double dt) const {
  SampledPath path;
  path.start_time = start_time;
  path.dt = dt;
  path.nominal_force = nominal_force;
  path.reaches_goal = reaches_goal;
  std::vector<PathPoint>& out = path.points;
  if (!(dt > 0) || !std::isfinite(dt) || segments.empty()) return path;
  const double end = duration();
  const auto n = static_cast<size_t>(std::ceil(end / dt - 1e-9));
  out.reserve(n + 1);
  double yaw = start_yaw;
  const double min_speed2 = yaw_min_speed * yaw_min_speed;
  for (size_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * dt;  // k dt, not a running sum: no drift
    const PathState s = sample(t);
    if (s.v.head<2>().squaredNorm() > min_speed2 && s.v.head<2>().squaredNorm() > 0)
      yaw = std::atan2(s.v.y(), s.v.x());
    out.push_back({t, start_time + from_sec(t), s.p, s.v, s.a, yaw});
  }
  return path;
}

}  // namespace gust::frontend
