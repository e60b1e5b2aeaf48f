#include "gust/mapping/map_builder.hpp"

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <istream>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "gust_octree.hpp"

namespace gust::mapping {

using detail::GustOcTree;

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

std::unique_ptr<GustOcTree> make_tree(const MapBuilderConfig& c) {
  auto t = std::make_unique<GustOcTree>(c.resolution);
  t->setProbHit(c.prob_hit);
  t->setProbMiss(c.prob_miss);
  t->setClampingThresMin(c.clamp_min);
  t->setClampingThresMax(c.clamp_max);
  t->setOccupancyThres(c.occupied_threshold);
  return t;
}

bool pose_valid(const Eigen::Isometry3d& pose) {
  if (!pose.matrix().allFinite()) return false;
  const Eigen::Matrix3d r = pose.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-3 &&
         r.determinant() > 0;
}

constexpr const char* kStateFormat = "gust_mapping_state 1";
constexpr size_t kMaxStateBytes = size_t{1} << 30;  // 1 GiB: far beyond any local window

uint64_t fnv1a64(const std::string& bytes) {
  uint64_t h = 14695981039346656037ull;
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return h;
}

// Reads one header line (at most 255 characters) into buf; false at end, error or overlong.
bool read_line(std::istream& in, char (&buf)[256]) {
  in.getline(buf, sizeof(buf));
  return !in.fail();
}

// Whether sscanf matched `want` fields and consumed the whole line (its format ends with
// %n into *used, read here, after the call).
bool whole(const char* line, int matched, int want, const int* used) {
  return matched == want && *used > 0 && static_cast<size_t>(*used) == std::strlen(line);
}

}  // namespace

const char* to_string(DropReason r) {
  switch (r) {
    case DropReason::kNone: return "none";
    case DropReason::kEmpty: return "empty";
    case DropReason::kTooManyPoints: return "too_many_points";
    case DropReason::kInvalidPose: return "invalid_pose";
    case DropReason::kPoseOutOfBounds: return "pose_out_of_bounds";
    case DropReason::kAbsurdRange: return "absurd_range";
    case DropReason::kNoValidPoints: return "no_valid_points";
    case DropReason::kMalformed: return "malformed";
    case DropReason::kInternalError: return "internal_error";
    case DropReason::kCount: break;
  }
  return "invalid";
}

std::string InsertSummary::brief() const {
  char buf[512];
  if (!accepted) {
    std::snprintf(buf, sizeof(buf), "dropped (%s): %zu points, %zu non-finite", to_string(drop_reason),
                  points_in, nan_dropped);
  } else {
    std::snprintf(buf, sizeof(buf),
                  "accepted: %zu points in, %zu NaN, %zu out of range, %zu beyond max range, %zu rays "
                  "after filter, %zu occupied + %zu free voxels updated, %zu changed; filter %.2f ms, "
                  "raycast %.2f ms, update %.2f ms, prune %.2f ms",
                  points_in, nan_dropped, out_of_range, beyond_max_range, points_after_filter,
                  occupied_voxels, free_voxels, changed_voxels, filter_ms, raycast_ms, update_ms, prune_ms);
  }
  return buf;
}

uint64_t MapCounters::dropped_total() const {
  uint64_t n = 0;
  for (uint64_t d : dropped) n += d;
  return n;
}

// ---------------------------------------------------------------------------------------

struct MapBuilder::Impl {
  explicit Impl(const MapBuilderConfig& c)
      : config(c),
        tree(make_tree(c)),
        rays(static_cast<int32_t>(std::ceil(c.max_range / c.resolution)) + 2) {
    hits = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    far = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    const auto leaf = static_cast<float>(c.filter_leaf());
    grid.setLeafSize(leaf, leaf, leaf);
  }

  InsertSummary insert(std::span<const Eigen::Vector3f> pts, const Eigen::Isometry3d& pose,
                       TimeNs stamp);
  // VoxelGrid output in `out`, or `in` itself when the filter is off.
  const pcl::PointCloud<pcl::PointXYZ>& filter(const pcl::PointCloud<pcl::PointXYZ>::Ptr& in,
                                               pcl::PointCloud<pcl::PointXYZ>& out);
  InsertSummary drop(InsertSummary s, DropReason r) {
    s.accepted = false;
    s.drop_reason = r;
    ++counters.dropped[static_cast<size_t>(r)];
    counters.nan_points += s.nan_dropped;
    return s;
  }

  MapBuilderConfig config;
  std::unique_ptr<GustOcTree> tree;
  pcl::PointCloud<pcl::PointXYZ>::Ptr hits, far;
  pcl::PointCloud<pcl::PointXYZ> hits_filtered, far_filtered;
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  detail::RayGrid rays;
  std::vector<uint64_t> updates;
  MapCounters counters;
  uint64_t revision = 0;
  TimeNs latest_stamp = 0;
  Eigen::Vector3d vehicle = Eigen::Vector3d::Zero();
  bool have_prune_center = false;
  Eigen::Vector3d prune_center = Eigen::Vector3d::Zero();
};

const pcl::PointCloud<pcl::PointXYZ>& MapBuilder::Impl::filter(
    const pcl::PointCloud<pcl::PointXYZ>::Ptr& in, pcl::PointCloud<pcl::PointXYZ>& out) {
  if (config.filter_leaf() <= 0 || in->empty()) return *in;
  grid.setInputCloud(in);
  grid.filter(out);
  return out;
}

InsertSummary MapBuilder::Impl::insert(std::span<const Eigen::Vector3f> pts,
                                       const Eigen::Isometry3d& pose, TimeNs stamp) {
  const auto t0 = Clock::now();
  InsertSummary s;
  s.stamp = stamp;
  s.points_in = pts.size();
  if (pts.empty()) return drop(s, DropReason::kEmpty);
  if (pts.size() > static_cast<size_t>(config.max_points)) return drop(s, DropReason::kTooManyPoints);
  if (!pose_valid(pose)) return drop(s, DropReason::kInvalidPose);
  const Eigen::Vector3d origin = pose.translation();
  // The whole clearing sphere must lie inside the octree's key range.
  const double reach = kKeyCenter * config.resolution - config.max_range - 2 * config.resolution;
  if ((origin.array().abs() >= reach).any()) return drop(s, DropReason::kPoseOutOfBounds);

  // 1-3: validate, range filter (sensor frame), transform to world.
  hits->clear();
  far->clear();
  hits->reserve(pts.size());
  const float min_r2 = static_cast<float>(config.min_range * config.min_range);
  const float max_r2 = static_cast<float>(config.max_range * config.max_range);
  const float absurd_r2 = static_cast<float>(config.absurd_range * config.absurd_range);
  const Eigen::Matrix3f rot = pose.linear().cast<float>();
  const Eigen::Vector3f org = origin.cast<float>();
  const auto clear_len = static_cast<float>(config.max_clearing_range);
  for (const Eigen::Vector3f& p : pts) {
    if (!p.allFinite()) {
      ++s.nan_dropped;
      continue;
    }
    const float r2 = p.squaredNorm();
    if (r2 > absurd_r2) return drop(s, DropReason::kAbsurdRange);
    if (r2 < min_r2) {
      ++s.out_of_range;
      continue;
    }
    if (r2 <= max_r2) {
      const Eigen::Vector3f w = rot * p + org;
      hits->push_back(pcl::PointXYZ(w.x(), w.y(), w.z()));
    } else {
      ++s.beyond_max_range;
      const Eigen::Vector3f w = rot * (p * (clear_len / std::sqrt(r2))) + org;
      far->push_back(pcl::PointXYZ(w.x(), w.y(), w.z()));
    }
  }
  if (hits->empty() && far->empty()) return drop(s, DropReason::kNoValidPoints);
  const auto& hit_pts = filter(hits, hits_filtered);
  const auto& far_pts = filter(far, far_filtered);
  s.points_after_filter = hit_pts.size() + far_pts.size();
  const auto t1 = Clock::now();
  s.filter_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();

  // 4: discretised ray casting into the ray grid: one ray per endpoint voxel.
  const double inv_res = 1.0 / config.resolution;
  rays.reset(coord_to_key(origin, inv_res));
  const bool crop = config.prune_outside_window;
  const KeyBox window = window_key_box(origin, config.window_half_extent, config.resolution);
  for (const pcl::PointXYZ& q : hit_pts.points) {
    const Eigen::Vector3d e(q.x, q.y, q.z);
    const Key3 k = coord_to_key(e, inv_res);
    if (!key_in_tree(k)) {
      ++s.out_of_range;
      continue;
    }
    if (rays.mark_occupied(k)) rays.trace(origin, e, k, config.resolution);
  }
  for (const pcl::PointXYZ& q : far_pts.points) {
    const Eigen::Vector3d e(q.x, q.y, q.z);
    const Key3 k = coord_to_key(e, inv_res);
    if (key_in_tree(k) && rays.mark_clearing_end(k)) rays.trace(origin, e, k, config.resolution);
  }
  counters.out_of_range_points += s.out_of_range;
  const auto t_rays = Clock::now();
  s.raycast_ms = std::chrono::duration<double, std::milli>(t_rays - t1).count();

  // Each voxel once, occupied beating free within a scan, applied in one tree descent.
  updates.clear();
  for (uint32_t cell : rays.free_cells()) {
    if (rays.is_occupied(cell)) continue;
    const Key3 k = rays.key_of(cell);
    if (crop && !window.contains(k)) continue;
    updates.push_back(detail::morton(k));
  }
  s.free_voxels = updates.size();
  for (uint32_t cell : rays.occupied_cells()) {
    const Key3 k = rays.key_of(cell);
    if (crop && !window.contains(k)) continue;
    updates.push_back(detail::morton(k) | detail::kHitBit);
  }
  s.occupied_voxels = updates.size() - s.free_voxels;
  s.changed_voxels = tree->apply_updates(&updates);
  const auto t2 = Clock::now();
  s.update_ms = std::chrono::duration<double, std::milli>(t2 - t_rays).count();

  // 5: crop to the window once the vehicle moved prune_margin since the last crop.
  vehicle = origin;
  bool removed = false;
  if (crop && (!have_prune_center ||
               (origin - prune_center).cwiseAbs().maxCoeff() >= config.prune_margin)) {
    removed = tree->crop(window);
    prune_center = origin;
    have_prune_center = true;
    s.pruned = true;
    s.prune_ms = ms_since(t2);
  }
  if (s.changed_voxels > 0 || removed) ++revision;
  if (stamp > latest_stamp) latest_stamp = stamp;
  s.accepted = true;
  ++counters.accepted;
  counters.nan_points += s.nan_dropped;
  s.total_ms = ms_since(t0);
  return s;
}

// ---------------------------------------------------------------------------------------

MapBuilder::MapBuilder(const MapBuilderConfig& config) {
  if (const auto bad = config.validate())
    throw std::invalid_argument("MapBuilderConfig: key '" + bad->key + "': " + bad->message);
  impl_ = std::make_unique<Impl>(config);
}
MapBuilder::~MapBuilder() = default;
MapBuilder::MapBuilder(MapBuilder&&) noexcept = default;
MapBuilder& MapBuilder::operator=(MapBuilder&&) noexcept = default;

InsertSummary MapBuilder::insert(std::span<const Eigen::Vector3f> points_sensor,
                                 const Eigen::Isometry3d& sensor_pose, TimeNs stamp) noexcept {
  try {
    return impl_->insert(points_sensor, sensor_pose, stamp);
  } catch (...) {
    InsertSummary s;
    s.stamp = stamp;
    s.points_in = points_sensor.size();
    try {
      return impl_->drop(s, DropReason::kInternalError);
    } catch (...) {
      return s;
    }
  }
}

void MapBuilder::count_drop(DropReason reason) {
  if (reason == DropReason::kNone || reason == DropReason::kCount) reason = DropReason::kMalformed;
  ++impl_->counters.dropped[static_cast<size_t>(reason)];
}

MapSnapshot MapBuilder::serialize_window(const Eigen::Vector3d& center) const {
  MapSnapshot snap;
  const double res = impl_->config.resolution;
  const KeyBox box = window_key_box(center, impl_->config.window_half_extent, res);
  snap.resolution = res;
  snap.min_bound = box.min_corner(res);
  snap.max_bound = box.max_corner(res);
  snap.center = center;
  snap.revision = impl_->revision;
  snap.stamp = impl_->latest_stamp;
  snap.node_count = detail::encode_window(*impl_->tree, box, &snap.octomap_binary);
  return snap;
}

VoxelState MapBuilder::state(const Eigen::Vector3d& p) const {
  octomap::OcTreeKey key;
  if (!impl_->tree->coordToKeyChecked(p.x(), p.y(), p.z(), key)) return VoxelState::kUnknown;
  const octomap::OcTreeNode* n = impl_->tree->search(key);
  if (!n) return VoxelState::kUnknown;
  return impl_->tree->isNodeOccupied(n) ? VoxelState::kOccupied : VoxelState::kFree;
}

const octomap::OcTree& MapBuilder::tree() const { return *impl_->tree; }
uint64_t MapBuilder::revision() const { return impl_->revision; }
TimeNs MapBuilder::latest_stamp() const { return impl_->latest_stamp; }
Eigen::Vector3d MapBuilder::vehicle_position() const { return impl_->vehicle; }
const MapCounters& MapBuilder::counters() const { return impl_->counters; }
const MapBuilderConfig& MapBuilder::config() const { return impl_->config; }

std::string MapBuilder::save_state(std::ostream& out) const noexcept {
  try {
    const Impl& m = *impl_;
    std::ostringstream data;
    m.tree->writeData(data);
    if (!data) return "cannot serialise the octree";
    const std::string bytes = data.str();
    char head[1024];
    std::snprintf(head, sizeof(head),
                  "%s\nresolution %.17g\nstamp_ns %" PRId64 "\nrevision %" PRIu64
                  "\nvehicle %.17g %.17g %.17g\ncrop_center %d %.17g %.17g %.17g\noctree_bytes %zu fnv1a64 "
                  "%016" PRIx64 "\n",
                  kStateFormat, m.config.resolution, static_cast<int64_t>(m.latest_stamp), m.revision,
                  m.vehicle.x(), m.vehicle.y(), m.vehicle.z(), m.have_prune_center ? 1 : 0, m.prune_center.x(),
                  m.prune_center.y(), m.prune_center.z(), bytes.size(), fnv1a64(bytes));
    out << head;
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return "write error";
    return "";
  } catch (const std::exception& e) {
    return std::string("cannot save the map state: ") + e.what();
  } catch (...) {
    return "cannot save the map state";
  }
}

std::string MapBuilder::restore_state(std::istream& in) noexcept {
  try {
    char line[256];
    int used = 0;
    if (!read_line(in, line) || std::strcmp(line, kStateFormat) != 0)
      return std::string("not a map state (its first line is not '") + kStateFormat + "')";
    auto field = [&](const char* name) { return std::string("bad or missing '") + name + "' line"; };
    double res = 0;
    if (!read_line(in, line) || !whole(line, std::sscanf(line, "resolution %lf%n", &res, &used), 1, &used) ||
        !std::isfinite(res))
      return field("resolution");
    if (std::abs(res - impl_->config.resolution) > 1e-9 * impl_->config.resolution) {
      char buf[160];
      std::snprintf(buf, sizeof(buf), "resolution %g m, this map's is %g m", res, impl_->config.resolution);
      return buf;
    }
    int64_t stamp = 0;
    used = 0;
    if (!read_line(in, line) || !whole(line, std::sscanf(line, "stamp_ns %" SCNd64 "%n", &stamp, &used), 1, &used) ||
        stamp < 0)
      return field("stamp_ns");
    uint64_t revision = 0;
    used = 0;
    if (!read_line(in, line) || !whole(line, std::sscanf(line, "revision %" SCNu64 "%n", &revision, &used), 1, &used))
      return field("revision");
    Eigen::Vector3d vehicle, crop;
    used = 0;
    if (!read_line(in, line) ||
        !whole(line, std::sscanf(line, "vehicle %lf %lf %lf%n", &vehicle.x(), &vehicle.y(), &vehicle.z(), &used), 3,
               &used) ||
        !vehicle.allFinite())
      return field("vehicle");
    int have_crop = 0;
    used = 0;
    if (!read_line(in, line) ||
        !whole(line,
               std::sscanf(line, "crop_center %d %lf %lf %lf%n", &have_crop, &crop.x(), &crop.y(), &crop.z(), &used),
               4, &used) ||
        (have_crop != 0 && have_crop != 1) || !crop.allFinite())
      return field("crop_center");
    size_t size = 0;
    uint64_t sum = 0;
    used = 0;
    if (!read_line(in, line) ||
        !whole(line, std::sscanf(line, "octree_bytes %zu fnv1a64 %" SCNx64 "%n", &size, &sum, &used), 2, &used) ||
        size > kMaxStateBytes)
      return field("octree_bytes");
    std::string bytes(size, '\0');
    in.read(bytes.data(), static_cast<std::streamsize>(size));
    if (static_cast<size_t>(in.gcount()) != size)
      return "truncated: " + std::to_string(in.gcount()) + " of " + std::to_string(size) + " octree bytes";
    if (in.peek() != std::char_traits<char>::eof()) return "trailing bytes after the octree";
    if (fnv1a64(bytes) != sum) return "corrupt: the octree bytes do not match their checksum";

    // The checksum vouches for bytes save_state wrote; OctoMap's reader trusts its input.
    auto tree = make_tree(impl_->config);
    if (size > 0) {
      std::istringstream data(bytes);
      tree->readData(data);
      if (!data || data.peek() != std::char_traits<char>::eof()) return "corrupt: the octree does not parse";
    }
    Impl& m = *impl_;
    m.tree = std::move(tree);
    m.revision = revision;
    m.latest_stamp = stamp;
    m.vehicle = vehicle;
    m.have_prune_center = have_crop == 1;
    m.prune_center = crop;
    return "";
  } catch (const std::exception& e) {
    return std::string("cannot restore the map state: ") + e.what();
  } catch (...) {
    return "cannot restore the map state";
  }
}

void MapBuilder::skip_revisions(uint64_t n) { impl_->revision += n; }

void MapBuilder::clear() {
  impl_->tree = make_tree(impl_->config);
  impl_->counters = {};
  impl_->have_prune_center = false;
  ++impl_->revision;
}

}  // namespace gust::mapping
