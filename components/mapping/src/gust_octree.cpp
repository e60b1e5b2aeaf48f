#include "gust_octree.hpp"

#include <algorithm>
#include <array>
#include <limits>

namespace gust::mapping::detail {

// ---------------------------------------------------------------------------------------
// RayGrid

RayGrid::RayGrid(int32_t half_cells) : dim_(static_cast<uint32_t>(2 * half_cells + 1)), half_(half_cells) {
  const size_t cells = size_t{dim_} * dim_ * dim_;
  const size_t words = (cells + 63) / 64;
  free_.assign(words, 0);
  occupied_.assign(words, 0);
  clearing_end_.assign(words, 0);
}

void RayGrid::reset(const Key3& sensor_key) {
  unmark(&free_, &free_list_);
  unmark(&occupied_, &occupied_list_);
  unmark(&clearing_end_, &clearing_list_);
  for (int a = 0; a < 3; ++a) base_[a] = sensor_key[a] - half_;
}

bool RayGrid::trace(const Eigen::Vector3d& origin, const Eigen::Vector3d& end, const Key3& end_key,
                    double resolution) {
  const double inv = 1.0 / resolution;
  const Key3 start = coord_to_key(origin, inv);
  uint32_t idx, end_idx;
  if (!index_of(start, &idx) || !index_of(end_key, &end_idx)) return false;
  const Eigen::Vector3d d = end - origin;
  int32_t remaining[3];
  int32_t step[3];
  int64_t stride[3] = {1, dim_, int64_t{dim_} * dim_};
  double t_max[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    const int32_t n = end_key[a] - start[a];
    step[a] = n > 0 ? 1 : (n < 0 ? -1 : 0);
    remaining[a] = n > 0 ? n : -n;
    if (step[a] == 0 || d[a] == 0.0) {
      t_max[a] = t_delta[a] = std::numeric_limits<double>::infinity();
      continue;
    }
    // Parameter t in [0, 1] along d where the ray crosses the next voxel face.
    const double face = (start[a] - kKeyCenter + (step[a] > 0 ? 1 : 0)) * resolution;
    t_max[a] = (face - origin[a]) / d[a];
    t_delta[a] = resolution / std::abs(d[a]);
  }
  int32_t total = remaining[0] + remaining[1] + remaining[2];
  auto cur = static_cast<int64_t>(idx);
  while (total-- > 0) {
    const auto u = static_cast<uint32_t>(cur);
    if (!test_and_set(&free_, u)) free_list_.push_back(u);
    // Next axis: smallest crossing among the axes that still have steps to take.
    int a = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int b = 0; b < 3; ++b)
      if (remaining[b] > 0 && (a < 0 || t_max[b] < best)) {
        a = b;
        best = t_max[b];
      }
    cur += step[a] * stride[a];
    t_max[a] += t_delta[a];
    --remaining[a];
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Batched update

namespace {

// Spreads the low 21 bits of v to every third bit (standard magic-number interleave).
uint64_t spread3(uint64_t v) {
  v &= 0x1FFFFF;
  v = (v | (v << 32)) & 0x1F00000000FFFFull;
  v = (v | (v << 16)) & 0x1F0000FF0000FFull;
  v = (v | (v << 8)) & 0x100F00F00F00F00Full;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}

// LSD radix sort on the low 48 bits, 4 passes of 12 bits.
void radix_sort48(std::vector<uint64_t>* v, std::vector<uint64_t>* tmp) {
  tmp->resize(v->size());
  std::array<uint32_t, 4096> count;
  for (int pass = 0; pass < 4; ++pass) {
    const int shift = 12 * pass;
    count.fill(0);
    for (uint64_t x : *v) ++count[(x >> shift) & 0xFFF];
    uint32_t sum = 0;
    for (uint32_t& c : count) {
      const uint32_t n = c;
      c = sum;
      sum += n;
    }
    for (uint64_t x : *v) (*tmp)[count[(x >> shift) & 0xFFF]++] = x;
    v->swap(*tmp);
  }
}

}  // namespace

uint64_t morton(const Key3& k) {
  return spread3(static_cast<uint64_t>(k[0])) | (spread3(static_cast<uint64_t>(k[1])) << 1) |
         (spread3(static_cast<uint64_t>(k[2])) << 2);
}

size_t GustOcTree::apply_updates(std::vector<uint64_t>* updates) {
  if (updates->empty()) return 0;
  radix_sort48(updates, &sort_buffer_);
  bool created_root = false;
  if (!root) {
    root = new octomap::OcTreeNode();
    ++tree_size;
    created_root = true;
  }
  size_t changed = 0;
  apply(root, 0, updates->data(), updates->data() + updates->size(), created_root, &changed);
  size_changed = true;
  return changed;
}

void GustOcTree::apply(octomap::OcTreeNode* node, int depth, const uint64_t* b, const uint64_t* e,
                       bool just_created, size_t* changed) {
  if (depth == kTreeDepth) {
    // Keys are unique: exactly one update for this voxel.
    const int before = just_created ? 0 : (isNodeOccupied(node) ? 2 : 1);
    updateNodeLogOdds(node, (*b & kHitBit) ? prob_hit_log : prob_miss_log);
    if ((isNodeOccupied(node) ? 2 : 1) != before) ++*changed;
    return;
  }
  if (!just_created && !nodeHasChildren(node)) {
    // A (pruned) leaf: nothing changes if every update pushes it further into saturation.
    const float v = node->getLogOdds();
    const bool sat_hi = v >= clamping_thres_max, sat_lo = v <= clamping_thres_min;
    if (sat_hi || sat_lo) {
      bool all = true;
      for (const uint64_t* p = b; p != e && all; ++p) all = ((*p & kHitBit) != 0) == sat_hi;
      if (all) return;
    }
  }
  const int shift = 3 * (kTreeDepth - 1 - depth);
  for (const uint64_t* p = b; p != e;) {
    const auto i = static_cast<unsigned>((*p >> shift) & 7u);
    const uint64_t* q = p + 1;
    while (q != e && ((*q >> shift) & 7u) == i) ++q;
    bool created = false;
    if (!nodeChildExists(node, i)) {
      if (!nodeHasChildren(node) && !just_created) {
        expandNode(node);  // pruned leaf: children inherit its value
      } else {
        createNodeChild(node, i);
        created = true;
      }
    }
    apply(getNodeChild(node, i), depth + 1, p, q, created, changed);
    p = q;
  }
  if (!pruneNode(node)) node->updateOccupancyChildren();
}

// ---------------------------------------------------------------------------------------
// In-place crop

void GustOcTree::delete_child(octomap::OcTreeNode* parent, unsigned i) {
  octomap::OcTreeNode* c = getNodeChild(parent, i);
  if (nodeHasChildren(c)) {
    for (unsigned j = 0; j < 8; ++j)
      if (nodeChildExists(c, j)) delete_child(c, j);
    // OctoMap frees a node's child array only through pruneNode, so give c eight equal
    // fresh children and prune them: c becomes a plain leaf that deleteNodeChild can free.
    for (unsigned j = 0; j < 8; ++j) createNodeChild(c, j);
    pruneNode(c);
  }
  deleteNodeChild(parent, i);
}

bool GustOcTree::has_overlap(const octomap::OcTreeNode* node, int depth, const Key3& base,
                             const KeyBox& box) const {
  const int32_t child_size = int32_t{1} << (kTreeDepth - depth - 1);
  for (unsigned i = 0; i < 8; ++i) {
    if (!nodeChildExists(node, i)) continue;
    const octomap::OcTreeNode* c = getNodeChild(node, i);
    const Key3 cb = child_base(base, child_size, i);
    const Overlap ov = classify(cb, child_size, box);
    if (ov == Overlap::kOutside) continue;
    if (ov == Overlap::kInside || !nodeHasChildren(c)) return true;
    if (has_overlap(c, depth + 1, cb, box)) return true;
  }
  return false;
}

bool GustOcTree::crop_node(octomap::OcTreeNode* node, int depth, const Key3& base,
                           const KeyBox& box) {
  const int32_t child_size = int32_t{1} << (kTreeDepth - depth - 1);
  bool removed = false;
  for (unsigned i = 0; i < 8; ++i) {
    if (!nodeChildExists(node, i)) continue;
    octomap::OcTreeNode* c = getNodeChild(node, i);
    const Key3 cb = child_base(base, child_size, i);
    const Overlap ov = classify(cb, child_size, box);
    if (ov == Overlap::kInside || (ov == Overlap::kPartial && !nodeHasChildren(c))) continue;
    if (ov == Overlap::kOutside || !has_overlap(c, depth + 1, cb, box)) {
      delete_child(node, i);  // checked first, so no inner node is ever left childless
      removed = true;
    } else if (crop_node(c, depth + 1, cb, box)) {
      c->updateOccupancyChildren();
      removed = true;
    }
  }
  return removed;
}

bool GustOcTree::crop(const KeyBox& box) {
  if (!root) return false;
  if (!nodeHasChildren(root)) return false;
  if (!has_overlap(root, 0, {0, 0, 0}, box)) {
    clear();
    return true;
  }
  const bool removed = crop_node(root, 0, {0, 0, 0}, box);
  if (removed) root->updateOccupancyChildren();
  return removed;
}

}  // namespace gust::mapping::detail
