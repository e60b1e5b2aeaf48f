#include "gust/mapping/synthetic_depth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gust::mapping::synthetic {

double ray_cast(const std::vector<Box>& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Box& b : scene) {
    // Slab test.
    double t0 = 0.0, t1 = best;
    bool hit = true;
    for (int a = 0; a < 3 && hit; ++a) {
      if (std::abs(d[a]) < 1e-12) {
        hit = o[a] >= b.min[a] && o[a] <= b.max[a];
        continue;
      }
      double ta = (b.min[a] - o[a]) / d[a], tb = (b.max[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      hit = t0 <= t1;
    }
    if (hit && t0 < best) best = t0;
  }
  return best;
}

std::vector<Eigen::Vector3f> render(const std::vector<Box>& scene, const DepthCamera& cam,
                                    const Eigen::Isometry3d& sensor_pose, std::mt19937* rng) {
  std::vector<Eigen::Vector3f> pts;
  pts.reserve(static_cast<size_t>(cam.width) * static_cast<size_t>(cam.height));
  const double f = 0.5 * cam.width / std::tan(0.5 * cam.hfov);
  const double cx = 0.5 * (cam.width - 1), cy = 0.5 * (cam.height - 1);
  const Eigen::Matrix3d r = sensor_pose.linear();
  const Eigen::Vector3d o = sensor_pose.translation();
  std::normal_distribution<double> noise(0.0, std::max(cam.range_noise, 1e-12));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < cam.height; ++v)
    for (int u = 0; u < cam.width; ++u) {
      const Eigen::Vector3d ds = Eigen::Vector3d(f, cx - u, cy - v).normalized();
      double t = ray_cast(scene, o, r * ds);
      if (!(t <= cam.max_depth)) {
        pts.emplace_back(nan, nan, nan);
        continue;
      }
      if (cam.range_noise > 0 && rng) t += noise(*rng);
      pts.push_back((ds * t).cast<float>());
    }
  return pts;
}

}  // namespace gust::mapping::synthetic
