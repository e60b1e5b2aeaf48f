// CollisionCheckers over the mapping team's OccupancyView (the decoded `occupancy_map`
// window). The only files of the front end that see the mapping API, so a change there
// stays here. The view's policy decides unknown / outside-window space (by default:
// unknown inside the window free, outside the window occupied, so a search stays inside
// the window).
//
//  - OccupancyViewChecker: every query is OccupancyView::is_occupied_inflated (scans the
//    ~(2r/res)^3 voxels of the sphere's bounding box).
//  - InflatedViewChecker: the same answers, O(1) for most queries. Built once per map for
//    one radius (the search's inflation_radius): each label cell (half a voxel per axis,
//    or a whole voxel on very large windows) is labelled "free for any point in it",
//    "occupied for any point in it" or "near an obstacle surface"; only the last needs an
//    exact query, which runs on a packed copy of the occupancy (one bit per voxel, rows
//    along x) testing only the nearest occupied voxel on each side in each row, with the
//    view's own arithmetic (so ties resolve identically). The labels come from two
//    separable min-plus distance transforms (nearest and farthest point of a cell to
//    each occupied cube), so the build costs O(cells x radius / resolution), not
//    O(occupied voxels x ball volume): build it when a map arrives, search many times.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "gust/frontend/collision_checker.hpp"

namespace gust::mapping {
class OccupancyView;
}

namespace gust::frontend {

class OccupancyViewChecker final : public CollisionChecker {
 public:
  // Keeps a reference: `view` must outlive the checker.
  explicit OccupancyViewChecker(const mapping::OccupancyView& view) : view_(&view) {}
  // Free when no voxel the view calls occupied has its cube within `radius` of p.
  bool is_free(const Eigen::Vector3d& p, double radius) const override;
  // The window, when the view's policy makes outside-window space occupied.
  bool known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const override;

 private:
  const mapping::OccupancyView* view_;
};

class InflatedViewChecker final : public CollisionChecker {
 public:
  // Keeps a reference: `view` must outlive the checker. radius (m) >= 0, finite (else
  // std::invalid_argument).
  InflatedViewChecker(const mapping::OccupancyView& view, double radius);

  // Exactly OccupancyViewChecker's answer, at any radius (other radii skip the labels).
  bool is_free(const Eigen::Vector3d& p, double radius) const override;
  // The label alone (kUnsure near a surface, or at another radius, or at the window's
  // outermost voxel layer).
  QuickCheck quick_check(const Eigen::Vector3d& p, double radius) const override;
  bool known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const override;
  // Cells of two voxels, passable when one of their label cells is kFree (none when the
  // labels are off).
  const GuideGrid* guide_grid() const override { return guide_.passable.empty() ? nullptr : &guide_; }

  double radius() const { return radius_; }
  // Label cells "near a surface" (exact query needed) and all label cells, for benchmarks.
  size_t boundary_voxels() const { return boundary_count_; }
  size_t voxels() const { return cell_count_; }
  // Label cells per voxel edge (2, or 1 on windows above kMaxLabelCells half-voxel cells).
  int cells_per_voxel() const { return sub_; }
  static constexpr int64_t kMaxLabelCells = int64_t{1} << 25;

 private:
  enum Label : uint8_t { kFree = 0, kBoundary = 1, kBlocked = 2 };
  // OccupancyView::is_occupied_inflated on the packed bits.
  bool exact_occupied(const Eigen::Vector3d& p, double radius) const;
  void build_near_tables();
  void build_labels();
  uint8_t label(int64_t x, int64_t y, int64_t z) const {
    const size_t i = static_cast<size_t>(x + cell_dims_[0] * (y + cell_dims_[1] * z));
    return (labels_[i >> 2] >> (2 * (i & 3))) & 3u;
  }
  bool bit(int64_t x, int64_t y, int64_t z) const {
    return (bits_[static_cast<size_t>((y + dims_[1] * z) * words_per_row_ + (x >> 6))] >> (x & 63)) & 1u;
  }

  const mapping::OccupancyView* view_;
  double radius_;
  double resolution_;
  Eigen::Vector3d origin_;      // m, min corner of the window
  Eigen::Vector3d max_corner_;  // m
  bool faces_block_;            // outside-window space is occupied
  std::array<int64_t, 3> dims_{0, 0, 0};
  double inv_resolution_;
  std::array<int32_t, 3> key_lo_{0, 0, 0};  // OctoMap key of voxel (0, 0, 0)
  int64_t words_per_row_ = 0;
  std::vector<uint64_t> bits_;   // occupied (per the view's policy), rows along x
  // Per voxel (x fastest): voxels to the nearest occupied voxel of its row at or before
  // (near_left_) / at or after (near_right_) it; kNoNear when none within kNoNear - 1.
  static constexpr uint8_t kNoNear = 255;
  std::vector<uint8_t> near_left_, near_right_;
  int sub_ = 2;                  // label cells per voxel edge
  double inv_cell_ = 0.0;        // 1 / label cell edge (1/m)
  std::array<int64_t, 3> cell_dims_{0, 0, 0};
  std::vector<uint8_t> labels_;  // 2-bit Label per cell, x fastest, 4 cells a byte
  size_t cell_count_ = 0;
  size_t boundary_count_ = 0;
  GuideGrid guide_;
};

}  // namespace gust::frontend
