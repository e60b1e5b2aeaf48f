#include "gust/frontend/occupancy_checker.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gust/mapping/occupancy_view.hpp"
#include "gust/mapping/octree_binary.hpp"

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
// so c is kBlocked when some occupied o has res |o| < r, kFree when no occupied o has
// res |max(|o| - 1, 0)| <= r, and kBoundary otherwise (decided per query, exactly).
InflatedViewChecker::InflatedViewChecker(const mapping::OccupancyView& view, double radius)
    : view_(&view),
      radius_(radius),
      resolution_(view.resolution()),
      origin_(view.min_bound()),
      max_corner_(view.max_bound()),
      faces_block_(view.policy().outside_window == mapping::UnknownPolicy::kOccupied),
      inv_resolution_(1.0 / view.resolution()) {
  if (!(radius >= 0) || !std::isfinite(radius))
    throw std::invalid_argument("InflatedViewChecker: radius must be finite and >= 0");
  const Eigen::Vector3d extent = max_corner_ - origin_;
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<size_t>(a);
    dims_[i] = std::max<int64_t>(0, std::llround(extent[a] / resolution_));
    key_lo_[i] = static_cast<int32_t>(std::llround(origin_[a] / resolution_)) + mapping::kKeyCenter;
  }
  const int64_t nx = dims_[0], ny = dims_[1], nz = dims_[2];
  words_per_row_ = (nx + 63) / 64;
  bits_.assign(static_cast<size_t>(words_per_row_ * ny * nz), 0);
  labels_.assign(static_cast<size_t>(nx * ny * nz), kFree);

  // Occupancy per the view's policy. With unknown free (the default) only Occupied voxels
  // count, and the view lists them; otherwise ask voxel by voxel.
  std::vector<std::array<int64_t, 3>> occupied;
  const auto add = [&](const Eigen::Vector3d& c) {
    std::array<int64_t, 3> k;
    for (int a = 0; a < 3; ++a)
      k[static_cast<size_t>(a)] = static_cast<int64_t>(std::floor((c[a] - origin_[a]) * inv_resolution_));
    if (k[0] < 0 || k[1] < 0 || k[2] < 0 || k[0] >= nx || k[1] >= ny || k[2] >= nz) return;
    bits_[static_cast<size_t>((k[1] + ny * k[2]) * words_per_row_ + (k[0] >> 6))] |= uint64_t{1} << (k[0] & 63);
    occupied.push_back(k);
  };
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * resolution_);
  if (view.policy().unknown_in_window == mapping::UnknownPolicy::kFree) {
    for (const Eigen::Vector3d& c : view.occupied_centers_in_box(origin_, max_corner_)) add(c);
  } else {
    for (int64_t z = 0; z < nz; ++z)
      for (int64_t y = 0; y < ny; ++y)
        for (int64_t x = 0; x < nx; ++x) {
          const Eigen::Vector3d c = origin_ + resolution_ * Eigen::Vector3d(x, y, z) + half;
          if (view.is_occupied(c)) add(c);
        }
  }

  // Stencils in voxel units.
  const double rv = radius / resolution_;
  const int reach = static_cast<int>(std::ceil(rv)) + 1;  // the near2 test below trims it
  struct Offset {
    int x, y, z;
    uint8_t label;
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
        const bool blocks = static_cast<double>(x * x + y * y + z * z) < rv * rv - 1e-9;
        stencil.push_back({x, y, z, blocks ? uint8_t{kBlocked} : uint8_t{kBoundary}});
      }
  for (const auto& k : occupied)
    for (const Offset& o : stencil) {
      const int64_t qx = k[0] + o.x, qy = k[1] + o.y, qz = k[2] + o.z;
      if (qx < 0 || qy < 0 || qz < 0 || qx >= nx || qy >= ny || qz >= nz) continue;
      uint8_t& l = labels_[static_cast<size_t>(qx + nx * (qy + ny * qz))];
      l = std::max(l, o.label);
    }
  boundary_count_ = static_cast<size_t>(std::count(labels_.begin(), labels_.end(), kBoundary));
}

namespace {
// The view's slab distance (occupancy_view.cpp), same arithmetic: ties resolve alike.
inline double slab(double c, int32_t key, double res) {
  const double lo = (key - mapping::kKeyCenter) * res;
  return std::max({0.0, lo - c, c - (lo + res)});
}
}  // namespace

bool InflatedViewChecker::exact_occupied(const Eigen::Vector3d& p, double radius) const {
  if (!(radius > 0)) return view_->is_occupied(p);
  if ((p.array().abs() >= mapping::kKeyCenter * resolution_).any()) return faces_block_;
  if (faces_block_)
    for (int a = 0; a < 3; ++a)
      if (p[a] - origin_[a] <= radius || max_corner_[a] - p[a] <= radius) return true;
  std::array<int32_t, 3> lo, hi;
  for (int a = 0; a < 3; ++a) {
    const auto i = static_cast<size_t>(a);
    lo[i] = std::max(mapping::coord_to_key(p[a] - radius, inv_resolution_), key_lo_[i]);
    hi[i] = std::min(mapping::coord_to_key(p[a] + radius, inv_resolution_),
                     key_lo_[i] + static_cast<int32_t>(dims_[i]) - 1);
    if (hi[i] < lo[i]) return false;
  }
  const double r2 = radius * radius;
  const int64_t x0 = lo[0] - key_lo_[0], x1 = hi[0] - key_lo_[0];
  const int64_t w0 = x0 >> 6, w1 = x1 >> 6;
  for (int32_t z = lo[2]; z <= hi[2]; ++z) {
    const double dz = slab(p.z(), z, resolution_);
    const double dz2 = dz * dz;
    if (dz2 > r2) continue;
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      const double dy = slab(p.y(), y, resolution_);
      const double dzy2 = dz2 + dy * dy;
      if (dzy2 > r2) continue;
      const uint64_t* row =
          &bits_[static_cast<size_t>(((y - key_lo_[1]) + dims_[1] * (z - key_lo_[2])) * words_per_row_)];
      for (int64_t w = w0; w <= w1; ++w) {
        uint64_t word = row[w];
        if (w == w0) word &= ~uint64_t{0} << (x0 & 63);
        if (w == w1 && (x1 & 63) != 63) word &= (uint64_t{1} << ((x1 & 63) + 1)) - 1;
        while (word) {
          const int64_t x = w * 64 + __builtin_ctzll(word);
          word &= word - 1;
          const double dx = slab(p.x(), static_cast<int32_t>(x) + key_lo_[0], resolution_);
          if (dzy2 + dx * dx <= r2) return true;
        }
      }
    }
  }
  return false;
}

bool InflatedViewChecker::is_free(const Eigen::Vector3d& p, double radius) const {
  if (!p.allFinite()) return false;
  if (radius != radius_) return !exact_occupied(p, radius);
  std::array<int64_t, 3> k;
  for (int a = 0; a < 3; ++a) {
    const double f = std::floor((p[a] - origin_[a]) * inv_resolution_);
    // Outside, or in the outermost voxel layer: the window faces decide, exactly.
    if (!(f >= 1) || !(f < static_cast<double>(dims_[static_cast<size_t>(a)] - 1)))
      return !exact_occupied(p, radius);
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
  return !exact_occupied(p, radius);
}

bool InflatedViewChecker::known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  if (view_->policy().outside_window != mapping::UnknownPolicy::kOccupied) return false;
  *min = view_->min_bound();
  *max = view_->max_bound();
  return true;
}

}  // namespace gust::frontend
