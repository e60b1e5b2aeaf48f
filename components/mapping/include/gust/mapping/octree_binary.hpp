// OctoMap key arithmetic and the OctoMap OcTree binary stream format ("# Octomap OcTree
// binary file"), implemented here without the OctoMap library so consumers can decode a
// map without linking it and without trusting the bytes (octomap::readBinary recurses
// on corrupt input without bounds or depth checks).
//
// Format facts (OctoMap 1.9, OccupancyOcTreeBase::writeBinaryNode): a text header ending
// in "data\n", then the nodes in pre-order. Each inner node is 2 bytes = 8 children x 2
// bits, child i's 2-bit code at bit 2*(i%4) of byte i/4 (codes below); the 2 bytes of
// every inner child follow in child order. Child index bit 0 = x, bit 1 = y, bit 2 = z
// half. Depth 16, keys 0..65535, key = floor(coord / resolution) + 32768 per axis. The
// header's "size" is the node count (root included); octomap::readBinary checks it.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

namespace gust::mapping {

constexpr int kTreeDepth = 16;
constexpr int32_t kKeyCenter = 1 << (kTreeDepth - 1);  // 32768
constexpr int32_t kKeyCount = 1 << kTreeDepth;          // 65536

// 2-bit child codes of the stream.
enum ChildCode : uint8_t { kCodeUnknown = 0, kCodeFree = 1, kCodeOccupied = 2, kCodeInner = 3 };

using Key3 = std::array<int32_t, 3>;

// Same arithmetic as octomap::OcTreeBaseImpl::coordToKey (floor(c * (1/res)) + 32768), so
// a key computed here names the same voxel as the tree's. May be outside [0, 65535].
inline int32_t coord_to_key(double c, double inv_resolution) {
  return static_cast<int32_t>(std::floor(inv_resolution * c)) + kKeyCenter;
}
inline Key3 coord_to_key(const Eigen::Vector3d& p, double inv_resolution) {
  return {coord_to_key(p.x(), inv_resolution), coord_to_key(p.y(), inv_resolution),
          coord_to_key(p.z(), inv_resolution)};
}
// Centre of a voxel (m, world frame).
inline double key_to_coord(int32_t k, double resolution) {
  return (static_cast<double>(k - kKeyCenter) + 0.5) * resolution;
}
inline Eigen::Vector3d key_to_coord(const Key3& k, double resolution) {
  return {key_to_coord(k[0], resolution), key_to_coord(k[1], resolution),
          key_to_coord(k[2], resolution)};
}
inline bool key_in_tree(const Key3& k) {
  for (int32_t v : k)
    if (v < 0 || v >= kKeyCount) return false;
  return true;
}

// Inclusive box of voxel keys.
struct KeyBox {
  Key3 lo{0, 0, 0};
  Key3 hi{-1, -1, -1};
  bool contains(const Key3& k) const {
    for (int a = 0; a < 3; ++a)
      if (k[a] < lo[a] || k[a] > hi[a]) return false;
    return true;
  }
  bool empty() const { return hi[0] < lo[0] || hi[1] < lo[1] || hi[2] < lo[2]; }
  // World-frame corners of the box's outer faces (m).
  Eigen::Vector3d min_corner(double res) const {
    return {(lo[0] - kKeyCenter) * res, (lo[1] - kKeyCenter) * res, (lo[2] - kKeyCenter) * res};
  }
  Eigen::Vector3d max_corner(double res) const {
    return {(hi[0] + 1 - kKeyCenter) * res, (hi[1] + 1 - kKeyCenter) * res,
            (hi[2] + 1 - kKeyCenter) * res};
  }
};

// How a cube of keys [base, base + size) relates to a box.
enum class Overlap { kOutside, kPartial, kInside };
inline Overlap classify(const Key3& base, int32_t size, const KeyBox& box) {
  bool inside = true;
  for (int a = 0; a < 3; ++a) {
    const int32_t lo = base[a], hi = base[a] + size - 1;
    if (hi < box.lo[a] || lo > box.hi[a]) return Overlap::kOutside;
    if (lo < box.lo[a] || hi > box.hi[a]) inside = false;
  }
  return inside ? Overlap::kInside : Overlap::kPartial;
}
inline Key3 child_base(const Key3& base, int32_t child_size, unsigned i) {
  return {base[0] + ((i & 1u) ? child_size : 0), base[1] + ((i & 2u) ? child_size : 0),
          base[2] + ((i & 4u) ? child_size : 0)};
}

// The voxel-aligned box covering [center - half_extent, center + half_extent].
KeyBox window_key_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_extent,
                      double resolution);
// The voxel-aligned box whose outer faces are min/max (as written by KeyBox corners);
// tolerant of rounding because it takes the voxel containing each half-voxel-inset corner.
KeyBox key_box_from_bounds(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                           double resolution);

// The text header OctoMap writes before the node data (byte-identical to writeBinary).
std::string binary_header(size_t node_count, double resolution);

}  // namespace gust::mapping
