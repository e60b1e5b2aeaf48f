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

  octomap::OcTreeNode* ensure_root() {
    if (!root) {
      root = new octomap::OcTreeNode();
      ++tree_size;
      size_changed = true;
    }
    return root;
  }

  // One clamped log-odds update. Returns -1 when skipped (voxel already saturated in that
  // direction), else 1 if the voxel's occupied/free/unknown state changed, 0 if not.
  // One search + one descent, against OcTree::updateNode's search + descent plus the
  // caller's own search to learn the previous state.
  int update_key(const octomap::OcTreeKey& key, float log_odds, bool lazy);
};

// Open-addressing set of packed keys, emptied in O(1) by a generation tag.
class KeyHashSet {
 public:
  KeyHashSet();
  void clear();
  bool insert(uint64_t packed);  // true when newly inserted
  bool contains(uint64_t packed) const;
  const std::vector<uint64_t>& keys() const { return keys_; }

 private:
  void grow();
  size_t slot_of(uint64_t packed) const {
    return static_cast<size_t>((packed * 0x9E3779B97F4A7C15ull) >> shift_);
  }
  std::vector<uint64_t> slots_;  // (generation << 48) | packed key
  std::vector<uint64_t> keys_;   // insertion order, for deterministic iteration
  uint64_t generation_ = 1;
  int shift_ = 48;
};

inline uint64_t pack(const octomap::OcTreeKey& k) {
  return uint64_t{k.k[0]} | (uint64_t{k.k[1]} << 16) | (uint64_t{k.k[2]} << 32);
}
inline octomap::OcTreeKey unpack(uint64_t p) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 16) & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 32) & 0xFFFF));
}
inline Key3 to_key3(const octomap::OcTreeKey& k) { return {k.k[0], k.k[1], k.k[2]}; }

// A new tree holding src's nodes that overlap `box` (leaves straddling the box are kept
// whole). *dropped tells whether anything was left out.
std::unique_ptr<GustOcTree> crop_tree(const GustOcTree& src, const KeyBox& box, bool* dropped);

// OctoMap binary stream (header + data) of src cropped exactly to `box`, maximum
// likelihood, pruned. Returns the node count written in the header.
size_t encode_window(const octomap::OcTree& src, const KeyBox& box, std::vector<uint8_t>* out);

}  // namespace gust::mapping::detail
