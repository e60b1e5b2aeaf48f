#include "gust/frontend/occupancy_checker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

// Labels. A label cell (edge res / sub) is kBlocked when some occupied voxel cube lies
// within r of every point of the cell, kFree when no occupied cube lies within r of any
// point of it, kBoundary otherwise (decided per query, exactly). Per axis, the distance
// from a point of the cell to a cube ranges between the gaps of the cell's nearest and
// farthest points, independently per axis, so with D_near(c) = min_o sum_axes gap_near^2
// and D_far(c) = min_o sum_axes gap_far^2 (cells^2, exact integers):
//   kBlocked iff D_far < (r / cell)^2,  kFree iff D_near > (r / cell)^2.
// Both are separable min-plus transforms: along x from the nearest occupied voxel on each
// side (the gaps grow monotonically away from the cell), then along y and z over the
// voxels within reach, vectorised over whole x rows. Ties (distance exactly r) go to the
// exact query: float rounding decides them there.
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

  // Occupancy per the view's policy. With unknown free (the default) only Occupied voxels
  // count, and the view lists them; otherwise ask voxel by voxel.
  const auto add = [&](const Eigen::Vector3d& c) {
    std::array<int64_t, 3> k;
    for (int a = 0; a < 3; ++a)
      k[static_cast<size_t>(a)] = static_cast<int64_t>(std::floor((c[a] - origin_[a]) * inv_resolution_));
    if (k[0] < 0 || k[1] < 0 || k[2] < 0 || k[0] >= nx || k[1] >= ny || k[2] >= nz) return;
    bits_[static_cast<size_t>((k[1] + ny * k[2]) * words_per_row_ + (k[0] >> 6))] |= uint64_t{1} << (k[0] & 63);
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
  build_near_tables();
  build_labels();
}

void InflatedViewChecker::build_near_tables() {
  const int64_t nx = dims_[0], rows = dims_[1] * dims_[2];
  near_left_.assign(static_cast<size_t>(nx * rows), kNoNear);
  near_right_.assign(near_left_.size(), kNoNear);
  for (int64_t r = 0; r < rows; ++r) {
    const uint64_t* row = &bits_[static_cast<size_t>(r * words_per_row_)];
    bool any = false;
    for (int64_t w = 0; w < words_per_row_; ++w) any = any || row[w] != 0;
    if (!any) continue;
    uint8_t* left = &near_left_[static_cast<size_t>(r * nx)];
    uint8_t* right = &near_right_[static_cast<size_t>(r * nx)];
    int64_t last = -1;
    for (int64_t x = 0; x < nx; ++x) {
      if ((row[x >> 6] >> (x & 63)) & 1u) last = x;
      if (last >= 0 && x - last < kNoNear) left[x] = static_cast<uint8_t>(x - last);
    }
    last = -1;
    for (int64_t x = nx - 1; x >= 0; --x) {
      if ((row[x >> 6] >> (x & 63)) & 1u) last = x;
      if (last >= 0 && last - x < kNoNear) right[x] = static_cast<uint8_t>(last - x);
    }
  }
}

namespace {

// Gap (in label cells) along one axis between a cell and the cube of the voxel d voxels
// from the cell's voxel, for the cell's nearest (near) or farthest point; q = the cell's
// index within its voxel. Cube [lo, lo + sub] against cell [0, 1], in cells.
int64_t axis_gap(int64_t sub, int64_t q, int64_t d, bool near) {
  const int64_t lo = sub * d - q;
  return near ? std::max<int64_t>({0, lo - 1, -(lo + sub)}) : std::max<int64_t>({0, lo, 1 - (lo + sub)});
}

constexpr uint8_t InflatedViewCheckerNoNear = 255;

template <class T>
struct LabelTransform {
  // In: the packed occupancy rows. Out: 2-bit labels, *boundary the kBoundary count.
  static void run(const std::vector<uint8_t>& near_left, const std::vector<uint8_t>& near_right,
                  const std::array<int64_t, 3>& dims, int64_t sub, int64_t reach, int64_t cap,
                  int64_t block_below, std::vector<uint8_t>* labels, size_t* boundary,
                  GuideGrid* guide) {
    const int64_t nx = dims[0], ny = dims[1], nz = dims[2];
    const int64_t W = sub * nx, H = sub * ny, D = sub * nz;
    const int64_t sub_shift = sub == 2 ? 1 : 0;  // sub is 1 or 2
    const T tcap = static_cast<T>(cap);
    const auto sq_cap = [&](int64_t g) { return static_cast<T>(std::min(cap, g * g)); };
    // gap^2 tables per cell-in-voxel q and voxel offset d in [-reach, reach].
    const int64_t taps = 2 * reach + 1;
    std::vector<T> g_near(static_cast<size_t>(sub * taps)), g_far(static_cast<size_t>(sub * taps));
    for (int64_t q = 0; q < sub; ++q)
      for (int64_t d = -reach; d <= reach; ++d) {
        g_near[static_cast<size_t>(q * taps + d + reach)] = sq_cap(axis_gap(sub, q, d, true));
        g_far[static_cast<size_t>(q * taps + d + reach)] = sq_cap(axis_gap(sub, q, d, false));
      }

    // Along x: rows (y, z) of W cells.
    std::vector<T> a_near(static_cast<size_t>(W * ny * nz), tcap), a_far(a_near.size(), tcap);
    std::vector<uint8_t> a_used(static_cast<size_t>(ny * nz), 0);
    for (int64_t r = 0; r < ny * nz; ++r) {
      const uint8_t* left = &near_left[static_cast<size_t>(r * nx)];
      const uint8_t* right = &near_right[static_cast<size_t>(r * nx)];
      bool any = false;
      for (int64_t x = 0; x < nx && !any; ++x) any = left[x] != InflatedViewCheckerNoNear;
      if (!any) continue;
      a_used[static_cast<size_t>(r)] = 1;
      T* out_n = &a_near[static_cast<size_t>(r * W)];
      T* out_f = &a_far[static_cast<size_t>(r * W)];
      for (int64_t j = 0; j < W; ++j) {
        const int64_t x = j >> sub_shift, q = j & (sub - 1);
        T n = tcap, f = tcap;
        for (const int64_t d : {-static_cast<int64_t>(left[x]), static_cast<int64_t>(right[x])}) {
          if (d < -reach || d > reach) continue;
          n = std::min(n, g_near[static_cast<size_t>(q * taps + d + reach)]);
          f = std::min(f, g_far[static_cast<size_t>(q * taps + d + reach)]);
        }
        out_n[j] = n;
        out_f[j] = f;
      }
    }

    // Along y: rows (jy, z).
    std::vector<T> b_near(static_cast<size_t>(W * H * nz), tcap), b_far(b_near.size(), tcap);
    std::vector<uint8_t> b_used(static_cast<size_t>(H * nz), 0);
    for (int64_t z = 0; z < nz; ++z)
      for (int64_t jy = 0; jy < H; ++jy) {
        const int64_t y = jy >> sub_shift, q = jy & (sub - 1);
        T* out_n = &b_near[static_cast<size_t>((z * H + jy) * W)];
        T* out_f = &b_far[static_cast<size_t>((z * H + jy) * W)];
        for (int64_t d = -reach; d <= reach; ++d) {
          const int64_t oy = y + d;
          if (oy < 0 || oy >= ny || !a_used[static_cast<size_t>(oy + ny * z)]) continue;
          const T gn = g_near[static_cast<size_t>(q * taps + d + reach)];
          const T gf = g_far[static_cast<size_t>(q * taps + d + reach)];
          if (gn >= tcap) continue;
          b_used[static_cast<size_t>(z * H + jy)] = 1;
          const T* in_n = &a_near[static_cast<size_t>((oy + ny * z) * W)];
          const T* in_f = &a_far[static_cast<size_t>((oy + ny * z) * W)];
          for (int64_t j = 0; j < W; ++j) out_n[j] = std::min<T>(out_n[j], static_cast<T>(in_n[j] + gn));
          if (gf < tcap)
            for (int64_t j = 0; j < W; ++j) out_f[j] = std::min<T>(out_f[j], static_cast<T>(in_f[j] + gf));
        }
      }

    // Along z, then label rows (jy, jz).
    labels->assign(static_cast<size_t>((W * H * D + 3) / 4), 0);
    std::vector<T> c_near(static_cast<size_t>(W)), c_far(static_cast<size_t>(W));
    std::vector<uint8_t> l(static_cast<size_t>(W));
    size_t count = 0;
    const int64_t cf_shift = sub_shift + 1;  // label cells per guide cell edge: 2 sub
    const int64_t gx = guide->dims[0], gy = guide->dims[1];
    for (int64_t jz = 0; jz < D; ++jz)
      for (int64_t jy = 0; jy < H; ++jy) {
        const int64_t z = jz >> sub_shift, q = jz & (sub - 1);
        bool used = false;
        for (int64_t d = -reach; d <= reach; ++d) {
          const int64_t oz = z + d;
          if (oz < 0 || oz >= nz || !b_used[static_cast<size_t>(oz * H + jy)]) continue;
          const T gn = g_near[static_cast<size_t>(q * taps + d + reach)];
          const T gf = g_far[static_cast<size_t>(q * taps + d + reach)];
          if (gn >= tcap) continue;
          if (!used) {
            std::fill(c_near.begin(), c_near.end(), tcap);
            std::fill(c_far.begin(), c_far.end(), tcap);
            used = true;
          }
          const T* in_n = &b_near[static_cast<size_t>((oz * H + jy) * W)];
          const T* in_f = &b_far[static_cast<size_t>((oz * H + jy) * W)];
          for (int64_t j = 0; j < W; ++j) c_near[static_cast<size_t>(j)] = std::min<T>(c_near[static_cast<size_t>(j)], static_cast<T>(in_n[j] + gn));
          if (gf < tcap)
            for (int64_t j = 0; j < W; ++j) c_far[static_cast<size_t>(j)] = std::min<T>(c_far[static_cast<size_t>(j)], static_cast<T>(in_f[j] + gf));
        }
        uint8_t* guide_row =
            &guide->passable[static_cast<size_t>(gx * ((jy >> cf_shift) + gy * (jz >> cf_shift)))];
        if (!used) {  // nothing within reach: all kFree (0)
          std::fill(guide_row, guide_row + gx, uint8_t{1});
          continue;
        }
        const T tblock = static_cast<T>(block_below);
        for (int64_t j = 0; j < W; ++j)
          l[static_cast<size_t>(j)] = static_cast<uint8_t>((c_near[static_cast<size_t>(j)] < tcap) +
                                                           (c_far[static_cast<size_t>(j)] < tblock));
        const size_t base = static_cast<size_t>((jz * H + jy) * W);
        for (int64_t c = 0; c < gx; ++c) {
          uint8_t free_cell = 0;
          for (int64_t j = c << cf_shift; j < std::min(W, (c + 1) << cf_shift); ++j)
            free_cell |= l[static_cast<size_t>(j)] == 0;
          guide_row[c] = static_cast<uint8_t>(guide_row[c] | free_cell);
        }
        for (int64_t j = 0; j < W; ++j) count += l[static_cast<size_t>(j)] == kBoundaryLabel;
        if (base % 4 == 0 && W % 4 == 0) {  // whole bytes
          uint8_t* out = &(*labels)[base >> 2];
          for (int64_t b = 0; b < W / 4; ++b) {
            const uint8_t* q = &l[static_cast<size_t>(4 * b)];
            out[b] = static_cast<uint8_t>(q[0] | (q[1] << 2) | (q[2] << 4) | (q[3] << 6));
          }
        } else {
          for (int64_t j = 0; j < W; ++j) {
            const uint8_t v = l[static_cast<size_t>(j)];
            const size_t i = base + static_cast<size_t>(j);
            (*labels)[i >> 2] = static_cast<uint8_t>((*labels)[i >> 2] | (v << (2 * (i & 3))));
          }
        }
      }
    *boundary = count;
  }
  static constexpr uint8_t kBoundaryLabel = 1;
};

}  // namespace

void InflatedViewChecker::build_labels() {
  const int64_t voxels = dims_[0] * dims_[1] * dims_[2];
  sub_ = 8 * voxels <= kMaxLabelCells ? 2 : 1;
  inv_cell_ = sub_ * inv_resolution_;
  for (size_t a = 0; a < 3; ++a) cell_dims_[a] = sub_ * dims_[a];
  cell_count_ = static_cast<size_t>(cell_dims_[0] * cell_dims_[1] * cell_dims_[2]);
  labels_.clear();
  boundary_count_ = 0;
  if (voxels == 0) return;
  const double rc2 = (radius_ * inv_cell_) * (radius_ * inv_cell_);  // (r / cell)^2
  const int64_t cap = static_cast<int64_t>(std::floor(rc2 + 1e-9)) + 1;     // kFree iff D_near >= cap
  const int64_t block_below = static_cast<int64_t>(std::ceil(rc2 - 1e-9));  // kBlocked iff D_far < it
  const int64_t reach = static_cast<int64_t>(std::ceil(radius_ * inv_resolution_)) + 1;
  static_assert(kNoNear == InflatedViewCheckerNoNear);
  guide_.min = origin_;
  guide_.cell = 2.0 * resolution_;
  guide_.radius = radius_;
  for (size_t a = 0; a < 3; ++a) guide_.dims[a] = static_cast<int>((dims_[a] + 1) / 2);
  guide_.passable.assign(static_cast<size_t>(guide_.dims[0]) * static_cast<size_t>(guide_.dims[1]) *
                             static_cast<size_t>(guide_.dims[2]),
                         0);
  if (reach >= kNoNear)  // a radius of hundreds of voxels: no labels, every query exact
    labels_.clear();
  else if (2 * cap < 255)
    LabelTransform<uint8_t>::run(near_left_, near_right_, dims_, sub_, reach, cap, block_below, &labels_,
                                 &boundary_count_, &guide_);
  else if (2 * cap < 65535)
    LabelTransform<uint16_t>::run(near_left_, near_right_, dims_, sub_, reach, cap, block_below, &labels_,
                                  &boundary_count_, &guide_);
  else  // a radius of hundreds of voxels: no labels, every query exact
    labels_.clear();
  const auto& gd = guide_.dims;
  if (labels_.empty() || gd[0] < 3 || gd[1] < 3 || gd[2] < 3) {
    if (labels_.empty()) boundary_count_ = cell_count_;
    guide_.passable.clear();
    return;
  }
  // The outermost layer off (GuideGrid's contract): within a cell of the window's faces.
  for (int z = 0; z < gd[2]; ++z)
    for (int y = 0; y < gd[1]; ++y)
      for (int x = 0; x < gd[0]; ++x)
        if (x == 0 || y == 0 || z == 0 || x == gd[0] - 1 || y == gd[1] - 1 || z == gd[2] - 1)
          guide_.passable[static_cast<size_t>(x + gd[0] * (y + gd[1] * z))] = 0;
}

namespace {
// The view's slab distance (occupancy_view.cpp), same arithmetic: ties resolve alike.
inline double slab(double c, int32_t key, double res) {
  const double lo = (key - mapping::kKeyCenter) * res;
  return std::max({0.0, lo - c, c - (lo + res)});
}
// Lowest set bit of the row in [from, to], or -1.
inline int64_t first_set(const uint64_t* row, int64_t from, int64_t to) {
  if (from > to) return -1;
  int64_t w = from >> 6;
  uint64_t word = row[w] & (~uint64_t{0} << (from & 63));
  const int64_t w_end = to >> 6;
  while (!word) {
    if (++w > w_end) return -1;
    word = row[w];
  }
  const int64_t x = w * 64 + __builtin_ctzll(word);
  return x <= to ? x : -1;
}
// Highest set bit of the row in [from, to], or -1.
inline int64_t last_set(const uint64_t* row, int64_t from, int64_t to) {
  if (from > to) return -1;
  int64_t w = to >> 6;
  uint64_t word = row[w] & ((to & 63) == 63 ? ~uint64_t{0} : (uint64_t{2} << (to & 63)) - 1);
  const int64_t w_begin = from >> 6;
  while (!word) {
    if (--w < w_begin) return -1;
    word = row[w];
  }
  const int64_t x = w * 64 + 63 - __builtin_clzll(word);
  return x >= from ? x : -1;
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
  // The slab distance along x grows away from p's own key on either side (the same float
  // arithmetic, monotone), so per row only the nearest occupied voxel on each side can
  // decide: the same answer as testing every voxel of the row.
  const int64_t xp = std::clamp<int64_t>(
      static_cast<int64_t>(mapping::coord_to_key(p.x(), inv_resolution_)) - key_lo_[0], x0 - 1, x1 + 1);
  const int64_t rs = std::max(xp, x0), ls = std::min(xp - 1, x1);
  const int64_t nx = dims_[0];
  // Squared slab distances along y, once per query (the common small radius).
  constexpr int kCached = 64;
  std::array<double, kCached> dy2_cache;
  const bool cached = hi[1] - lo[1] < kCached;
  if (cached)
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      const double dy = slab(p.y(), y, resolution_);
      dy2_cache[static_cast<size_t>(y - lo[1])] = dy * dy;
    }
  for (int32_t z = lo[2]; z <= hi[2]; ++z) {
    const double dz = slab(p.z(), z, resolution_);
    const double dz2 = dz * dz;
    if (dz2 > r2) continue;
    const int64_t plane = dims_[1] * (z - key_lo_[2]) - key_lo_[1];
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      double dy2;
      if (cached) {
        dy2 = dy2_cache[static_cast<size_t>(y - lo[1])];
      } else {
        const double dy = slab(p.y(), y, resolution_);
        dy2 = dy * dy;
      }
      const double dzy2 = dz2 + dy2;
      if (dzy2 > r2) continue;
      const int64_t row_index = plane + y;
      const uint8_t* left = &near_left_[static_cast<size_t>(row_index * nx)];
      const uint8_t* right = &near_right_[static_cast<size_t>(row_index * nx)];
      int64_t xr = -1, xl = -1;
      if (rs <= x1) {
        if (right[rs] != kNoNear) {
          xr = rs + right[rs] <= x1 ? rs + right[rs] : -1;
        } else {  // farther than the table says
          xr = first_set(&bits_[static_cast<size_t>(row_index * words_per_row_)], rs + kNoNear, x1);
        }
      }
      if (ls >= x0) {
        if (left[ls] != kNoNear) {
          xl = ls - left[ls] >= x0 ? ls - left[ls] : -1;
        } else {
          xl = last_set(&bits_[static_cast<size_t>(row_index * words_per_row_)], x0, ls - kNoNear);
        }
      }
      if (xr >= 0) {
        const double dx = slab(p.x(), static_cast<int32_t>(xr) + key_lo_[0], resolution_);
        if (dzy2 + dx * dx <= r2) return true;
      }
      if (xl >= 0) {
        const double dx = slab(p.x(), static_cast<int32_t>(xl) + key_lo_[0], resolution_);
        if (dzy2 + dx * dx <= r2) return true;
      }
    }
  }
  return false;
}

QuickCheck InflatedViewChecker::quick_check(const Eigen::Vector3d& p, double radius) const {
  if (radius != radius_ || labels_.empty()) return QuickCheck::kUnsure;
  std::array<int64_t, 3> k;
  for (int a = 0; a < 3; ++a) {
    const double f = (p[a] - origin_[a]) * inv_cell_;
    // Outside, or in the outermost voxel layer: the window faces decide (NaN too). Inside
    // f >= 1, so truncation is floor.
    if (!(f >= sub_) || !(f < static_cast<double>(cell_dims_[static_cast<size_t>(a)] - sub_)))
      return QuickCheck::kUnsure;
    k[static_cast<size_t>(a)] = static_cast<int64_t>(f);
  }
  const uint8_t l = label(k[0], k[1], k[2]);
  if (l == kFree) {
    // Outside-window space occupied (the default policy): a sphere reaching past a face is
    // blocked, whatever the labels say.
    if (faces_block_)
      for (int a = 0; a < 3; ++a)
        if (p[a] - origin_[a] <= radius || max_corner_[a] - p[a] <= radius) return QuickCheck::kBlocked;
    return QuickCheck::kFree;
  }
  return l == kBlocked ? QuickCheck::kBlocked : QuickCheck::kUnsure;
}

bool InflatedViewChecker::is_free(const Eigen::Vector3d& p, double radius) const {
  const QuickCheck q = quick_check(p, radius);
  if (q != QuickCheck::kUnsure) return q == QuickCheck::kFree;
  return p.allFinite() && !exact_occupied(p, radius);
}

bool InflatedViewChecker::known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  if (view_->policy().outside_window != mapping::UnknownPolicy::kOccupied) return false;
  *min = view_->min_bound();
  *max = view_->max_bound();
  return true;
}

}  // namespace gust::frontend
