#include "gust/mapping/occupancy_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "gust/core/config.hpp"
#include "gust/core/validate.hpp"

namespace gust::mapping {

namespace {

constexpr size_t kMaxHeaderBytes = 4096;
constexpr int64_t kMaxCells = int64_t{1} << 26;  // 64 Mi voxels (a 12x12x6 m window: 0.86 Mi)
// A voxel infer_hidden_occupied has marked (not a ray source itself, not unknown).
constexpr uint8_t kInferredMark = 3;

UnknownPolicy policy_from(const std::string& s) {
  return s == "occupied" ? UnknownPolicy::kOccupied : UnknownPolicy::kFree;
}

// Parses the text header; on success sets *data_begin to the first data byte.
bool parse_header(std::span<const uint8_t> bytes, double resolution, size_t* node_count,
                  size_t* data_begin, std::string* err) {
  const size_t limit = std::min(bytes.size(), kMaxHeaderBytes);
  const std::string text(reinterpret_cast<const char*>(bytes.data()), limit);
  static const std::string kMagic = "# Octomap OcTree binary file";
  if (text.compare(0, kMagic.size(), kMagic) != 0) {
    *err = "not an OctoMap binary stream (first line must start with '" + kMagic + "')";
    return false;
  }
  size_t pos = 0;
  std::string id;
  bool have_size = false, have_res = false;
  double res = 0.0;
  while (true) {
    const size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) {
      *err = "header has no 'data' line within the first " + std::to_string(kMaxHeaderBytes) +
             " bytes";
      return false;
    }
    const std::string line = text.substr(pos, eol - pos);
    pos = eol + 1;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    ls.imbue(std::locale::classic());
    std::string token;
    ls >> token;
    if (token == "data") break;
    if (token == "id") {
      ls >> id;
    } else if (token == "size") {
      long long n = -1;
      ls >> n;
      if (!ls || n < 0) {
        *err = "header line '" + line + "': size must be a non-negative integer";
        return false;
      }
      *node_count = static_cast<size_t>(n);
      have_size = true;
    } else if (token == "res") {
      ls >> res;
      if (!ls || !std::isfinite(res) || res <= 0) {
        *err = "header line '" + line + "': res must be a positive number";
        return false;
      }
      have_res = true;
    }  // other keywords: skipped, as octomap::readBinary does
  }
  if (id != "OcTree") {
    *err = "tree type '" + id + "' is not 'OcTree'";
    return false;
  }
  if (!have_size || !have_res) {
    *err = std::string("header lacks the '") + (have_size ? "res" : "size") + "' line";
    return false;
  }
  // The header prints 6 significant digits.
  if (std::abs(res - resolution) > 1e-5 * resolution) {
    std::ostringstream m;
    m << "stream resolution " << res << " m differs from the given " << resolution << " m";
    *err = m.str();
    return false;
  }
  *data_begin = pos;
  return true;
}

}  // namespace

OccupancyPolicy OccupancyPolicy::load(const ConfigNode& node) { return load(node, OccupancyPolicy{}); }

OccupancyPolicy OccupancyPolicy::load(const ConfigNode& node, const OccupancyPolicy& defaults) {
  OccupancyPolicy p = defaults;
  const auto rule = one_of({"free", "occupied"});
  const auto name = [](UnknownPolicy u) { return u == UnknownPolicy::kOccupied ? "occupied" : "free"; };
  p.unknown_in_window = policy_from(node.get<std::string>("unknown_in_window", name(p.unknown_in_window), rule));
  p.outside_window = policy_from(node.get<std::string>("outside_window", name(p.outside_window), rule));
  p.hidden_depth = node.get<double>("hidden_depth", p.hidden_depth);
  if (!(std::isfinite(p.hidden_depth) && p.hidden_depth >= 0.0 &&
        p.hidden_depth <= 2.0))
    node.fail("hidden_depth", validate::num(p.hidden_depth) + ": must be in [0, 2] m");
  return p;
}

const char* to_string(VoxelState s) {
  switch (s) {
    case VoxelState::kFree: return "free";
    case VoxelState::kOccupied: return "occupied";
    case VoxelState::kUnknown: break;
  }
  return "unknown";
}

// Decodes the node stream into the grid: pre-order, 2 bytes per inner node.
class StreamDecoder {
 public:
  StreamDecoder(std::span<const uint8_t> data, const KeyBox& box,
                const std::array<int64_t, 3>& dims, std::vector<uint8_t>* cells)
      : data_(data), box_(box), dims_(dims), cells_(cells) {}

  bool run(std::string* err) {
    if (!node(0, {0, 0, 0}, err)) return false;
    return true;
  }
  size_t pos() const { return pos_; }
  size_t nodes() const { return nodes_; }

 private:
  bool node(int depth, const Key3& base, std::string* err) {
    if (pos_ + 2 > data_.size()) {
      *err = "data truncated at byte " + std::to_string(pos_) + " (node at depth " +
             std::to_string(depth) + ")";
      return false;
    }
    const uint8_t b0 = data_[pos_], b1 = data_[pos_ + 1];
    pos_ += 2;
    if (depth == 0) ++nodes_;  // the root
    const int32_t child_size = int32_t{1} << (kTreeDepth - depth - 1);
    for (unsigned i = 0; i < 8; ++i) {
      const uint8_t code = static_cast<uint8_t>(((i < 4 ? b0 : b1) >> (2 * (i % 4))) & 3u);
      if (code == kCodeUnknown) continue;
      ++nodes_;
      const Key3 cb = child_base(base, child_size, i);
      if (code == kCodeInner) {
        if (depth + 1 >= kTreeDepth) {
          *err = "inner node below the leaf depth " + std::to_string(kTreeDepth) + " at byte " +
                 std::to_string(pos_ - 2);
          return false;
        }
        if (!node(depth + 1, cb, err)) return false;
      } else {
        fill(cb, child_size, code == kCodeOccupied ? VoxelState::kOccupied : VoxelState::kFree);
      }
    }
    return true;
  }

  void fill(const Key3& base, int32_t size, VoxelState s) {
    Key3 lo, hi;
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::max(base[a], box_.lo[a]);
      hi[a] = std::min(base[a] + size - 1, box_.hi[a]);
      if (hi[a] < lo[a]) return;
    }
    const auto v = static_cast<uint8_t>(s);
    for (int32_t z = lo[2]; z <= hi[2]; ++z)
      for (int32_t y = lo[1]; y <= hi[1]; ++y) {
        const int64_t row = dims_[0] * ((y - box_.lo[1]) + dims_[1] * (z - box_.lo[2]));
        std::fill(cells_->begin() + row + (lo[0] - box_.lo[0]),
                  cells_->begin() + row + (hi[0] - box_.lo[0]) + 1, v);
      }
  }

  std::span<const uint8_t> data_;
  const KeyBox& box_;
  const std::array<int64_t, 3>& dims_;
  std::vector<uint8_t>* cells_;
  size_t pos_ = 0;
  size_t nodes_ = 0;
};

std::optional<OccupancyView> OccupancyView::parse(std::span<const uint8_t> bytes, double resolution,
                                                  const Eigen::Vector3d& min_bound,
                                                  const Eigen::Vector3d& max_bound,
                                                  const OccupancyPolicy& policy,
                                                  std::string* error) {
  std::string local;
  std::string* err = error ? error : &local;
  err->clear();
  if (!std::isfinite(resolution) || resolution <= 0) {
    *err = "resolution must be a positive finite number";
    return std::nullopt;
  }
  if (!min_bound.allFinite() || !max_bound.allFinite() || !(max_bound.array() > min_bound.array()).all()) {
    *err = "window bounds must be finite with max > min on every axis";
    return std::nullopt;
  }
  const double half_range = kKeyCenter * resolution;
  if ((min_bound.array().abs() > half_range).any() || (max_bound.array().abs() > half_range).any()) {
    *err = "window bounds exceed the octree's range";
    return std::nullopt;
  }
  OccupancyView v;
  v.resolution_ = resolution;
  v.inv_resolution_ = 1.0 / resolution;
  v.policy_ = policy;
  v.box_ = key_box_from_bounds(min_bound, max_bound, resolution);
  const double tol = 0.01 * resolution;
  if (v.box_.empty() || ((v.box_.min_corner(resolution) - min_bound).array().abs() > tol).any() ||
      ((v.box_.max_corner(resolution) - max_bound).array().abs() > tol).any()) {
    *err = "window bounds are not aligned to the voxel grid of resolution " +
           std::to_string(resolution);
    return std::nullopt;
  }
  int64_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    v.dims_[a] = v.box_.hi[a] - v.box_.lo[a] + 1;
    cells *= v.dims_[a];
  }
  if (cells > kMaxCells) {
    *err = "window of " + std::to_string(cells) + " voxels exceeds the limit of " +
           std::to_string(kMaxCells);
    return std::nullopt;
  }
  size_t node_count = 0, data_begin = 0;
  if (!parse_header(bytes, resolution, &node_count, &data_begin, err)) return std::nullopt;
  v.cells_.assign(static_cast<size_t>(cells), static_cast<uint8_t>(VoxelState::kUnknown));
  const std::span<const uint8_t> data = bytes.subspan(data_begin);
  if (node_count == 0) {
    if (!data.empty()) {
      *err = "header says 0 nodes but " + std::to_string(data.size()) + " data bytes follow";
      return std::nullopt;
    }
    return v;
  }
  StreamDecoder dec(data, v.box_, v.dims_, &v.cells_);
  if (!dec.run(err)) return std::nullopt;
  if (dec.nodes() != node_count) {
    *err = "node count mismatch: header says " + std::to_string(node_count) + ", data holds " +
           std::to_string(dec.nodes());
    return std::nullopt;
  }
  if (dec.pos() != data.size()) {
    *err = std::to_string(data.size() - dec.pos()) + " trailing bytes after the tree data";
    return std::nullopt;
  }
  v.inferred_count_ = v.infer_hidden_occupied(0.5 * (v.min_bound() + v.max_bound()));
  for (uint8_t c : v.cells_) {
    v.occupied_count_ += c == static_cast<uint8_t>(VoxelState::kOccupied);
    v.free_count_ += c == static_cast<uint8_t>(VoxelState::kFree);
  }
  return v;
}

std::optional<OccupancyView> OccupancyView::parse(const MapSnapshot& s, const OccupancyPolicy& policy,
                                                  std::string* error) {
  return parse(s.octomap_binary, s.resolution, s.min_bound, s.max_bound, policy, error);
}

size_t OccupancyView::infer_hidden_occupied(const Eigen::Vector3d& viewpoint) {
  const double depth = policy_.hidden_depth;
  if (!(depth > 0.0) || !viewpoint.allFinite()) return 0;
  // Half-voxel steps: a ray crosses no voxel without sampling it (bar corner grazes).
  const int steps = static_cast<int>(std::ceil(2.0 * depth * inv_resolution_ - 1e-9));
  constexpr auto kUnknown = static_cast<uint8_t>(VoxelState::kUnknown);
  constexpr auto kFree = static_cast<uint8_t>(VoxelState::kFree);
  constexpr auto kOccupied = static_cast<uint8_t>(VoxelState::kOccupied);
  const int64_t nx = dims_[0], ny = dims_[1], nz = dims_[2];
  // The viewpoint in voxel units of the window (voxel (x, y, z) spans [x, x + 1) ...).
  const Eigen::Vector3d eye = (viewpoint - box_.min_corner(resolution_)) * inv_resolution_;
  std::vector<int64_t> sources;
  for (size_t i = 0; i < cells_.size(); ++i)
    if (cells_[i] == kOccupied) sources.push_back(static_cast<int64_t>(i));
  std::vector<int64_t> inferred;
  for (const int64_t i : sources) {
    const int64_t x = i % nx, y = (i / nx) % ny, z = i / (nx * ny);
    const double cx = static_cast<double>(x) + 0.5, cy = static_cast<double>(y) + 0.5,
                 cz = static_cast<double>(z) + 0.5;
    double dx = cx - eye.x(), dy = cy - eye.y(), dz = cz - eye.z();
    const double n = std::sqrt(dx * dx + dy * dy + dz * dz);
    if (!(n > 1e-9)) continue;
    const double s = 0.5 / n;  // half a voxel per step
    dx *= s;
    dy *= s;
    dz *= s;
    for (int k = 1; k <= steps; ++k) {
      const double qx = cx + k * dx, qy = cy + k * dy, qz = cz + k * dz;
      // Inside the window iff 0 <= q < n per axis (checked before truncating).
      if (!(qx >= 0.0 && qy >= 0.0 && qz >= 0.0 && qx < static_cast<double>(nx) &&
            qy < static_cast<double>(ny) && qz < static_cast<double>(nz)))
        break;
      const int64_t j = static_cast<int64_t>(qx) + nx * (static_cast<int64_t>(qy) + ny * static_cast<int64_t>(qz));
      uint8_t& cell = cells_[static_cast<size_t>(j)];
      if (cell == kFree) break;  // seen through: the obstacle ends before
      if (cell == kUnknown) {
        // Marked occupied only after every ray ran, so inferred voxels never cast rays.
        cell = kInferredMark;
        inferred.push_back(j);
      }
    }
  }
  for (const int64_t j : inferred) cells_[static_cast<size_t>(j)] = kOccupied;
  return inferred.size();
}

int64_t OccupancyView::index_of(const Key3& k) const {
  if (!box_.contains(k)) return -1;
  return (k[0] - box_.lo[0]) + dims_[0] * ((k[1] - box_.lo[1]) + dims_[1] * (k[2] - box_.lo[2]));
}

namespace {
// Key of p, or false when p is non-finite or beyond the octree (treated as outside).
bool to_key(const Eigen::Vector3d& p, double res, double inv, Key3* k) {
  const double lim = kKeyCenter * res;
  if (!p.allFinite() || (p.array().abs() >= lim).any()) return false;
  *k = coord_to_key(p, inv);
  return true;
}
// Distance along one axis from coordinate c to the voxel slab of key k.
inline double slab_distance(double c, int32_t k, double res) {
  const double lo = (k - kKeyCenter) * res;
  return std::max({0.0, lo - c, c - (lo + res)});
}
}  // namespace

bool OccupancyView::blocked_key(const Key3& k) const {
  const int64_t i = index_of(k);
  if (i < 0) return policy_.outside_window == UnknownPolicy::kOccupied;
  const auto s = static_cast<VoxelState>(cells_[static_cast<size_t>(i)]);
  if (s == VoxelState::kUnknown) return policy_.unknown_in_window == UnknownPolicy::kOccupied;
  return s == VoxelState::kOccupied;
}

VoxelState OccupancyView::state(const Eigen::Vector3d& p) const {
  Key3 k;
  if (!to_key(p, resolution_, inv_resolution_, &k)) return VoxelState::kUnknown;
  const int64_t i = index_of(k);
  return i < 0 ? VoxelState::kUnknown : static_cast<VoxelState>(cells_[static_cast<size_t>(i)]);
}

bool OccupancyView::in_window(const Eigen::Vector3d& p) const {
  Key3 k;
  return to_key(p, resolution_, inv_resolution_, &k) && box_.contains(k);
}

bool OccupancyView::is_occupied(const Eigen::Vector3d& p) const {
  Key3 k;
  if (!to_key(p, resolution_, inv_resolution_, &k))
    return policy_.outside_window == UnknownPolicy::kOccupied;
  return blocked_key(k);
}

double OccupancyView::distance_to_nearest(const Eigen::Vector3d& p, double max_dist) const {
  if (!(max_dist > 0)) return 0.0;
  Key3 pk;
  const bool outside_blocked = policy_.outside_window == UnknownPolicy::kOccupied;
  if (!to_key(p, resolution_, inv_resolution_, &pk)) return outside_blocked ? 0.0 : max_dist;
  double best = max_dist;
  if (outside_blocked) {
    // Distance to the window's exterior (0 when p is outside it).
    const Eigen::Vector3d lo = min_bound(), hi = max_bound();
    double d_out = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) d_out = std::min({d_out, p[a] - lo[a], hi[a] - p[a]});
    best = std::min(best, std::max(0.0, d_out));
    if (best <= 0.0) return 0.0;
  }
  // Cells of the window within the current best distance; rows pruned by partial distance.
  Key3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(coord_to_key(p[a] - best, inv_resolution_), box_.lo[a]);
    hi[a] = std::min(coord_to_key(p[a] + best, inv_resolution_), box_.hi[a]);
    if (hi[a] < lo[a]) return best;
  }
  const bool unknown_blocked = policy_.unknown_in_window == UnknownPolicy::kOccupied;
  double best2 = best * best;
  for (int32_t z = lo[2]; z <= hi[2]; ++z) {
    const double dz = slab_distance(p.z(), z, resolution_);
    const double dz2 = dz * dz;
    if (dz2 >= best2) continue;
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      const double dy = slab_distance(p.y(), y, resolution_);
      const double dzy2 = dz2 + dy * dy;
      if (dzy2 >= best2) continue;
      const int64_t row = dims_[0] * ((y - box_.lo[1]) + dims_[1] * (z - box_.lo[2])) - box_.lo[0];
      for (int32_t x = lo[0]; x <= hi[0]; ++x) {
        const auto s = static_cast<VoxelState>(cells_[static_cast<size_t>(row + x)]);
        if (s == VoxelState::kFree || (s == VoxelState::kUnknown && !unknown_blocked)) continue;
        const double dx = slab_distance(p.x(), x, resolution_);
        const double d2 = dzy2 + dx * dx;
        if (d2 < best2) best2 = d2;
      }
    }
  }
  return std::min(best, std::sqrt(best2));
}

bool OccupancyView::is_occupied_inflated(const Eigen::Vector3d& p, double radius) const {
  if (!(radius > 0)) return is_occupied(p);
  Key3 pk;
  const bool outside_blocked = policy_.outside_window == UnknownPolicy::kOccupied;
  if (!to_key(p, resolution_, inv_resolution_, &pk)) return outside_blocked;
  if (outside_blocked) {
    const Eigen::Vector3d lo = min_bound(), hi = max_bound();
    for (int a = 0; a < 3; ++a)
      if (p[a] - lo[a] <= radius || hi[a] - p[a] <= radius) return true;
  }
  Key3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(coord_to_key(p[a] - radius, inv_resolution_), box_.lo[a]);
    hi[a] = std::min(coord_to_key(p[a] + radius, inv_resolution_), box_.hi[a]);
    if (hi[a] < lo[a]) return false;
  }
  const bool unknown_blocked = policy_.unknown_in_window == UnknownPolicy::kOccupied;
  const double r2 = radius * radius;
  for (int32_t z = lo[2]; z <= hi[2]; ++z) {
    const double dz = slab_distance(p.z(), z, resolution_);
    const double dz2 = dz * dz;
    if (dz2 > r2) continue;
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      const double dy = slab_distance(p.y(), y, resolution_);
      const double dzy2 = dz2 + dy * dy;
      if (dzy2 > r2) continue;
      const int64_t row = dims_[0] * ((y - box_.lo[1]) + dims_[1] * (z - box_.lo[2])) - box_.lo[0];
      for (int32_t x = lo[0]; x <= hi[0]; ++x) {
        const auto s = static_cast<VoxelState>(cells_[static_cast<size_t>(row + x)]);
        if (s == VoxelState::kFree || (s == VoxelState::kUnknown && !unknown_blocked)) continue;
        const double dx = slab_distance(p.x(), x, resolution_);
        if (dzy2 + dx * dx <= r2) return true;
      }
    }
  }
  return false;
}

std::vector<Eigen::Vector3d> OccupancyView::occupied_centers_in_box(const Eigen::Vector3d& min,
                                                                    const Eigen::Vector3d& max) const {
  std::vector<Eigen::Vector3d> out;
  if (!min.allFinite() || !max.allFinite()) return out;
  Key3 lo, hi;
  for (int a = 0; a < 3; ++a) {
    // Keys whose centre (k - C + 0.5) * res lies in [min, max].
    const double klo = std::ceil(min[a] * inv_resolution_ - 0.5);
    const double khi = std::floor(max[a] * inv_resolution_ - 0.5);
    lo[a] = static_cast<int32_t>(std::max<double>(klo + kKeyCenter, box_.lo[a]));
    hi[a] = static_cast<int32_t>(std::min<double>(khi + kKeyCenter, box_.hi[a]));
    if (hi[a] < lo[a]) return out;
  }
  const auto occ = static_cast<uint8_t>(VoxelState::kOccupied);
  for (int32_t z = lo[2]; z <= hi[2]; ++z)
    for (int32_t y = lo[1]; y <= hi[1]; ++y) {
      const int64_t row = dims_[0] * ((y - box_.lo[1]) + dims_[1] * (z - box_.lo[2])) - box_.lo[0];
      for (int32_t x = lo[0]; x <= hi[0]; ++x)
        if (cells_[static_cast<size_t>(row + x)] == occ)
          out.emplace_back(key_to_coord(x, resolution_), key_to_coord(y, resolution_),
                           key_to_coord(z, resolution_));
    }
  return out;
}

}  // namespace gust::mapping
