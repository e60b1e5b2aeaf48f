#include "gust/corridor/synthetic_forest.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <unordered_set>

namespace gust::corridor {

namespace {

double lane_distance(const std::vector<Eigen::Vector3d>& lane, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < lane.size(); ++i) {
    const Eigen::Vector3d ab = lane[i + 1] - lane[i];
    const double l2 = ab.squaredNorm();
    const double t = l2 > 0 ? std::clamp((p - lane[i]).dot(ab) / l2, 0.0, 1.0) : 0.0;
    best = std::min(best, (lane[i] + t * ab - p).norm());
  }
  if (lane.size() == 1) best = (lane[0] - p).norm();
  return best;
}

}  // namespace

Forest make_forest(const ForestOptions& o) {
  Forest f;
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double res = o.resolution;
  std::unordered_set<int64_t> seen;
  const auto key = [](const Eigen::Vector3i& k) {
    return (static_cast<int64_t>(k.x()) + (1 << 20)) | ((static_cast<int64_t>(k.y()) + (1 << 20)) << 21) |
           ((static_cast<int64_t>(k.z()) + (1 << 20)) << 42);
  };
  const auto voxel = [res](const Eigen::Vector3d& p) {
    return Eigen::Vector3i((p / res).array().floor().cast<int>());
  };
  const auto centre = [res](const Eigen::Vector3i& k) { return (k.cast<double>().array() + 0.5).matrix() * res; };
  std::vector<Eigen::Vector3d> tree;
  for (int attempt = 0; f.points.size() < o.target_points && attempt < o.max_trees; ++attempt) {
    const Eigen::Vector2d c(u01(rng) * o.size.x(), u01(rng) * o.size.y());
    const double rt = o.trunk_radius_min + u01(rng) * (o.trunk_radius_max - o.trunk_radius_min);
    const bool crown = u01(rng) < o.crown_probability;
    const double rc = o.crown_radius_min + u01(rng) * (o.crown_radius_max - o.crown_radius_min);
    const double hc = o.crown_height_min + u01(rng) * (o.crown_height_max - o.crown_height_min);
    tree.clear();
    // Trunk shell: voxel centres within res/2 of the cylinder surface.
    const Eigen::Vector3i k0 = voxel(Eigen::Vector3d(c.x() - rt - res, c.y() - rt - res, 0.0));
    const Eigen::Vector3i k1 = voxel(Eigen::Vector3d(c.x() + rt + res, c.y() + rt + res, o.height));
    for (int ix = k0.x(); ix <= k1.x(); ++ix)
      for (int iy = k0.y(); iy <= k1.y(); ++iy) {
        const Eigen::Vector3d q = centre({ix, iy, 0});
        if (std::abs(std::hypot(q.x() - c.x(), q.y() - c.y()) - rt) > 0.5 * res) continue;
        for (int iz = k0.z(); iz < k1.z(); ++iz) tree.push_back(centre({ix, iy, iz}));
      }
    if (crown) {
      const Eigen::Vector3d cc(c.x(), c.y(), hc);
      const Eigen::Vector3i c0 = voxel(cc - Eigen::Vector3d::Constant(rc + res));
      const Eigen::Vector3i c1 = voxel(cc + Eigen::Vector3d::Constant(rc + res));
      for (int ix = c0.x(); ix <= c1.x(); ++ix)
        for (int iy = c0.y(); iy <= c1.y(); ++iy)
          for (int iz = std::max(0, c0.z()); iz <= c1.z(); ++iz) {
            const Eigen::Vector3d q = centre({ix, iy, iz});
            if (std::abs((q - cc).norm() - rc) <= 0.5 * res) tree.push_back(q);
          }
    }
    if (!o.lane.empty()) {
      bool blocked = false;
      for (const Eigen::Vector3d& p : tree)
        if (lane_distance(o.lane, p) < o.lane_clearance) {
          blocked = true;
          break;
        }
      if (blocked) continue;
    }
    ++f.trees;
    for (const Eigen::Vector3d& p : tree)
      if (seen.insert(key(voxel(p))).second) f.points.push_back(p);
  }
  return f;
}

}  // namespace gust::corridor
