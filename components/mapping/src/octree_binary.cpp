#include "gust/mapping/octree_binary.hpp"

#include <locale>
#include <sstream>

namespace gust::mapping {

KeyBox window_key_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_extent,
                      double resolution) {
  const double inv = 1.0 / resolution;
  KeyBox box;
  for (int a = 0; a < 3; ++a) {
    // Outward-snapped so the box covers [c - h, c + h]; the 1e-9 voxel tolerance keeps an
    // aligned face (e.g. -6.7 m, which is -67.00000000000001 voxels) from adding a layer.
    constexpr double kTol = 1e-9;
    box.lo[a] = static_cast<int32_t>(std::floor((center[a] - half_extent[a]) * inv + kTol)) + kKeyCenter;
    box.hi[a] = static_cast<int32_t>(std::ceil((center[a] + half_extent[a]) * inv - kTol)) - 1 + kKeyCenter;
    if (box.hi[a] < box.lo[a]) box.hi[a] = box.lo[a];
  }
  return box;
}

KeyBox key_box_from_bounds(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                           double resolution) {
  const double inv = 1.0 / resolution;
  KeyBox box;
  for (int a = 0; a < 3; ++a) {
    box.lo[a] = coord_to_key(min[a] + 0.5 * resolution, inv);
    box.hi[a] = coord_to_key(max[a] - 0.5 * resolution, inv);
  }
  return box;
}

std::string binary_header(size_t node_count, double resolution) {
  std::ostringstream s;
  s.imbue(std::locale::classic());
  // Same lines and number formatting as AbstractOccupancyOcTree::writeBinaryConst.
  s << "# Octomap OcTree binary file\n"
    << "# (feel free to add / change comments, but leave the first line as it is!)\n#\n"
    << "id OcTree\n"
    << "size " << node_count << "\n"
    << "res " << resolution << "\n"
    << "data\n";
  return s.str();
}

}  // namespace gust::mapping
