#include <array>
#include <cstring>

#include "gust_octree.hpp"

namespace gust::mapping::detail {

namespace {

// Pre-order writer. A node's 2 bytes are reserved before its children are written; a
// subtree that turns out uniform (8 equal leaves) is rolled back and reported as a leaf,
// which is what OcTree::toMaxLikelihood() + prune() + writeBinary would produce.
class Encoder {
 public:
  Encoder(const octomap::OcTree& t, const KeyBox& box, std::vector<uint8_t>* data)
      : t_(t), box_(box), data_(data) {}

  // Returns the 2-bit code of the node as its parent sees it. `n` is null inside a coarse
  // source leaf being split at the box boundary; `leaf_code` is that leaf's code then.
  uint8_t node(const octomap::OcTreeNode* n, int depth, const Key3& base, uint8_t leaf_code,
               bool is_root) {
    const int32_t size = int32_t{1} << (kTreeDepth - depth);
    const Overlap ov = classify(base, size, box_);
    if (ov == Overlap::kOutside) return kCodeUnknown;
    const bool real_inner = n && t_.nodeHasChildren(n);
    if (n && !real_inner) leaf_code = t_.isNodeOccupied(n) ? kCodeOccupied : kCodeFree;
    if (!real_inner && (ov == Overlap::kInside || depth == kTreeDepth) && !is_root)
      return leaf_code;

    const size_t at = data_->size();
    const size_t nodes_before = nodes_;
    data_->push_back(0);
    data_->push_back(0);
    const int32_t child_size = size / 2;
    std::array<uint8_t, 8> codes{};
    // GCC 12 at -O2 reports a false "writing 8 bytes into a region of size 7" on this
    // loop (a known -Wstringop-overflow false positive); the indices are 0..7.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overflow"
    for (unsigned i = 0; i < 8; ++i) {
      const Key3 cb = child_base(base, child_size, i);
      uint8_t code = kCodeUnknown;
      if (!real_inner)
        code = node(nullptr, depth + 1, cb, leaf_code, false);
      else if (t_.nodeChildExists(n, i))
        code = node(t_.getNodeChild(n, i), depth + 1, cb, kCodeUnknown, false);
      codes[i] = code;
    }
#pragma GCC diagnostic pop
    bool uniform = codes[0] == kCodeFree || codes[0] == kCodeOccupied;
    bool any = false;
    for (unsigned i = 0; i < 8; ++i) {
      uniform = uniform && codes[i] == codes[0];
      any = any || codes[i] != kCodeUnknown;
    }
    if (!is_root && (uniform || !any)) {
      data_->resize(at);
      nodes_ = nodes_before;
      return uniform ? codes[0] : static_cast<uint8_t>(kCodeUnknown);
    }
    uint8_t b0 = 0, b1 = 0;
    for (unsigned i = 0; i < 8; ++i) {
      if (codes[i] != kCodeUnknown) ++nodes_;
      if (i < 4)
        b0 = static_cast<uint8_t>(b0 | (codes[i] << (2 * i)));
      else
        b1 = static_cast<uint8_t>(b1 | (codes[i] << (2 * (i - 4))));
    }
    (*data_)[at] = b0;
    (*data_)[at + 1] = b1;
    return kCodeInner;
  }
  size_t nodes() const { return nodes_; }

 private:
  const octomap::OcTree& t_;
  const KeyBox& box_;
  std::vector<uint8_t>* data_;
  size_t nodes_ = 0;
};

}  // namespace

size_t encode_window(const octomap::OcTree& src, const KeyBox& box, std::vector<uint8_t>* out) {
  std::vector<uint8_t> data;
  data.reserve(1 << 16);
  size_t count = 0;
  if (const octomap::OcTreeNode* root = src.getRoot()) {
    Encoder enc(src, box, &data);
    enc.node(root, 0, {0, 0, 0}, kCodeUnknown, true);
    if (data.size() >= 2 && (data[0] | data[1]) != 0) {
      count = enc.nodes() + 1;  // + the root
    } else {
      data.clear();  // nothing inside the window: an empty tree
    }
  }
  const std::string header = binary_header(count, src.getResolution());
  out->resize(header.size() + data.size());
  std::memcpy(out->data(), header.data(), header.size());
  if (!data.empty()) std::memcpy(out->data() + header.size(), data.data(), data.size());
  return count;
}

}  // namespace gust::mapping::detail
