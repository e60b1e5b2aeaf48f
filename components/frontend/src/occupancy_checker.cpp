#include "gust/frontend/occupancy_checker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gust/mapping/occupancy_view.hpp"

namespace gust::frontend {

bool OccupancyViewChecker::is_free(const Eigen::Vector3d& p, double radius) const {
  if (!p.allFinite()) return false;
  return !view_->is_occupied_inflated(p, radius);
}

bool OccupancyViewChecker::known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  if (view_->policy().outside_window != mapping::UnknownPolicy::kOccupied) return false;
  *min = view_->min_bound();
  *max = view_->max_bound();
  return true;
}

// Labels, for a voxel c and an occupied voxel at integer offset o from it (res = edge):
// over all points p in c, the distance from p to o's cube ranges within
//   [res |max(|o| - 1, 0)|, res |o|]     (per axis; |.| the Euclidean norm),
// so c is kBlocked when some occupied o has res |o| <= r, kFree when no occupied o has
// res |max(|o| - 1, 0)| <= r, and kBoundary otherwise (decided per query, exactly).
InflatedViewChecker::InflatedViewChecker(const mapping::OccupancyView& view, double radius)
    : view_(&view),
      radius_(radius),
      resolution_(view.resolution()),
      origin_(view.min_bound()),
      max_corner_(view.max_bound()),
      faces_block_(view.policy().outside_window == mapping::UnknownPolicy::kOccupied) {
  if (!(radius >= 0) || !std::isfinite(radius))
    throw std::invalid_argument("InflatedViewChecker: radius must be finite and >= 0");
  const Eigen::Vector3d extent = view.max_bound() - origin_;
  for (int a = 0; a < 3; ++a)
    dims_[static_cast<size_t>(a)] =
        std::max<int64_t>(0, std::llround(extent[a] / resolution_));
  const int64_t nx = dims_[0], ny = dims_[1], nz = dims_[2];
  labels_.assign(static_cast<size_t>(nx * ny * nz), kFree);

  // Stencils in voxel units.
  const double rv = radius / resolution_;
  const int reach = static_cast<int>(std::ceil(rv)) + 1;  // the near2 test below trims it
  struct Offset {
    int x, y, z;
    bool blocks;  // |o| <= rv
  };
  std::vector<Offset> stencil;
  for (int z = -reach; z <= reach; ++z)
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x) {
        const auto shrink = [](int v) { return std::max(std::abs(v) - 1, 0); };
        const double near2 = static_cast<double>(shrink(x) * shrink(x) + shrink(y) * shrink(y) +
                                                 shrink(z) * shrink(z));
        if (near2 > rv * rv + 1e-9) continue;
        // Ties (distance exactly r) go to the exact query: float rounding decides them there.
        stencil.push_back({x, y, z, static_cast<double>(x * x + y * y + z * z) < rv * rv - 1e-9});
      }

  const auto index = [&](int64_t x, int64_t y, int64_t z) {
    return static_cast<size_t>(x + nx * (y + ny * z));
  };
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * resolution_);
  for (int64_t z = 0; z < nz; ++z)
    for (int64_t y = 0; y < ny; ++y)
      for (int64_t x = 0; x < nx; ++x) {
        const Eigen::Vector3d c = origin_ + resolution_ * Eigen::Vector3d(x, y, z) + half;
        if (!view.is_occupied(c)) continue;
        for (const Offset& o : stencil) {
          const int64_t qx = x + o.x, qy = y + o.y, qz = z + o.z;
          if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
          uint8_t& l = labels_[index(qx, qy, qz)];
          l = std::max<uint8_t>(l, o.blocks ? kBlocked : kBoundary);
        }
      }
  boundary_count_ = static_cast<size_t>(std::count(labels_.begin(), labels_.end(), kBoundary));
}

bool InflatedViewChecker::is_free(const Eigen::Vector3d& p, double radius) const {
  if (!p.allFinite()) return false;
  if (radius != radius_) return !view_->is_occupied_inflated(p, radius);
  std::array<int64_t, 3> k;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - origin_[a]) / resolution_);
    // Outside, or in the outermost voxel layer: the window faces decide, ask the view.
    if (!(f >= 1) || !(f < static_cast<double>(dims_[static_cast<size_t>(a)] - 1)))
      return !view_->is_occupied_inflated(p, radius);
    k[static_cast<size_t>(a)] = static_cast<int64_t>(f);
  }
  const uint8_t l = labels_[static_cast<size_t>(k[0] + dims_[0] * (k[1] + dims_[1] * k[2]))];
  if (l == kFree) {
    // Outside-window space occupied (the default policy): a sphere reaching past a face is
    // blocked, whatever the labels say.
    if (faces_block_)
      for (int a = 0; a < 3; ++a)
        if (p[a] - origin_[a] <= radius || max_corner_[a] - p[a] <= radius) return false;
    return true;
  }
  if (l == kBlocked) return false;
  return !view_->is_occupied_inflated(p, radius);
}

bool InflatedViewChecker::known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  if (view_->policy().outside_window != mapping::UnknownPolicy::kOccupied) return false;
  *min = view_->min_bound();
  *max = view_->max_bound();
  return true;
}

}  // namespace gust::frontend
