// Private helpers of gust_mapping_lib: an OcTree subclass (access to the protected root and
// single-descent update), a flat key hash set, window cropping and window encoding.
#pragma once

#include <octomap/OcTree.h>

#include <cstdint>
#include <memory>
#include <vector>

#include "gust/mapping/octree_binary.hpp"

namespace gust::mapping::detail {

class GustOcTree : public octomap::OcTree {
 public:
  explicit GustOcTree(double resolution) : octomap::OcTree(resolution) {}

  // Applies one scan's updates in a single pre-order descent: `updates` holds, per unique
  // voxel, its Morton code (bits 0..47, tree child order) and bit 48 set for a hit (else
  // a miss); it is sorted in place. Every touched inner node is recomputed (or pruned)
  // once, instead of once per voxel as with OcTree::updateNode. Leaves saturated in the
  // direction of all their updates are skipped, pruned ones without expanding them.
  // Returns the number of voxels whose occupied/free/unknown state changed.
  size_t apply_updates(std::vector<uint64_t>* updates);

  // Deletes, in place, every subtree lying entirely outside `box` (coarse leaves that
  // straddle it are kept whole). Returns whether anything was deleted.
  bool crop(const KeyBox& box);

 private:
  void apply(octomap::OcTreeNode* node, int depth, const uint64_t* b, const uint64_t* e,
             bool just_created, size_t* changed);
  void delete_child(octomap::OcTreeNode* parent, unsigned i);
  bool crop_node(octomap::OcTreeNode* node, int depth, const Key3& base, const KeyBox& box);
  bool has_overlap(const octomap::OcTreeNode* node, int depth, const Key3& base,
                   const KeyBox& box) const;
  std::vector<uint64_t> sort_buffer_;
};

constexpr uint64_t kHitBit = uint64_t{1} << 48;
constexpr uint64_t kMortonMask = kHitBit - 1;
// Morton code in tree order: the 3 bits of level L (key bit L) are child index bits
// x | y << 1 | z << 2, most significant level first.
uint64_t morton(const Key3& k);

// Dense bit grid of the cube of voxels a scan can touch (the sensor voxel +- half cells),
// marking voxels crossed by rays (free), endpoint voxels (occupied) and clearing-only
// endpoints. Marks are O(1) bit operations and are reset through the lists of set cells,
// so a scan costs O(voxels touched), never O(grid).
class RayGrid {
 public:
  // half_cells: max ray length in voxels + margin.
  explicit RayGrid(int32_t half_cells);
  // Centres the grid on the sensor voxel and clears the previous scan's marks.
  void reset(const Key3& sensor_key);
  // Marks the endpoint voxel; false if already marked (one ray per voxel) or off-grid.
  bool mark_occupied(const Key3& k) { return mark(k, &occupied_, &occupied_list_); }
  bool mark_clearing_end(const Key3& k) { return mark(k, &clearing_end_, &clearing_list_); }
  // Marks as free every voxel on the segment from `origin` to `end` (world, m) except the
  // endpoint voxel `end_key`: a 3D DDA (Amanatides & Woo) of exactly |end_key - origin
  // key|_1 steps, so it always terminates in end_key. False if the end is off-grid.
  bool trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& end, const Key3& end_key,
             double resolution);
  bool is_occupied(uint32_t index) const { return test(occupied_, index); }
  const std::vector<uint32_t>& free_cells() const { return free_list_; }
  const std::vector<uint32_t>& occupied_cells() const { return occupied_list_; }
  Key3 key_of(uint32_t index) const {
    return {base_[0] + static_cast<int32_t>(index % dim_),
            base_[1] + static_cast<int32_t>((index / dim_) % dim_),
            base_[2] + static_cast<int32_t>(index / (dim_ * dim_))};
  }

 private:
  bool index_of(const Key3& k, uint32_t* index) const {
    uint32_t idx = 0, stride = 1;
    for (int a = 0; a < 3; ++a) {
      const int32_t l = k[a] - base_[a];
      if (l < 0 || l >= static_cast<int32_t>(dim_)) return false;
      idx += static_cast<uint32_t>(l) * stride;
      stride *= dim_;
    }
    *index = idx;
    return true;
  }
  static bool test(const std::vector<uint64_t>& bits, uint32_t i) {
    return (bits[i >> 6] >> (i & 63)) & 1u;
  }
  static bool test_and_set(std::vector<uint64_t>* bits, uint32_t i) {
    uint64_t& w = (*bits)[i >> 6];
    const uint64_t m = uint64_t{1} << (i & 63);
    const bool was = w & m;
    w |= m;
    return was;
  }
  bool mark(const Key3& k, std::vector<uint64_t>* bits, std::vector<uint32_t>* list) {
    uint32_t i;
    if (!index_of(k, &i) || test_and_set(bits, i)) return false;
    list->push_back(i);
    return true;
  }
  static void unmark(std::vector<uint64_t>* bits, std::vector<uint32_t>* list) {
    for (uint32_t i : *list) (*bits)[i >> 6] = 0;  // whole word: cheaper than a bit
    list->clear();
  }

  uint32_t dim_;
  int32_t half_;
  Key3 base_{0, 0, 0};
  std::vector<uint64_t> free_, occupied_, clearing_end_;
  std::vector<uint32_t> free_list_, occupied_list_, clearing_list_;
};

// OctoMap binary stream (header + data) of src cropped exactly to `box`, maximum
// likelihood, pruned. Returns the node count written in the header.
size_t encode_window(const octomap::OcTree& src, const KeyBox& box, std::vector<uint8_t>* out);

}  // namespace gust::mapping::detail
