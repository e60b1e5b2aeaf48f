// Uniform bucket grid over an obstacle point cloud, built once per corridor, so that each
// polytope only touches the points of its local box (the cost of a polytope is driven by
// how many points reach the separation step).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace gust::corridor {

class PointGrid {
 public:
  // Non-finite points are dropped (counted in dropped()); at most 2^32 - 1 points. `cell` in m, > 0; if the cloud's
  // bounding box would need more than `max_cells` cells the cell grows until it fits.
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell, size_t max_cells = size_t{1} << 22);

  // Appends to *out every point p with lo <= p <= hi (component-wise). Returns the count.
  size_t crop(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              std::vector<Eigen::Vector3d>* out) const;

  size_t size() const { return points_.size(); }
  size_t dropped() const { return dropped_; }
  double cell() const { return cell_; }
  // Points in cell order (the grid's own copy).
  const std::vector<Eigen::Vector3d>& points() const { return points_; }

 private:
  std::vector<Eigen::Vector3d> points_;  // sorted by cell
  std::vector<uint32_t> cell_start_;     // CSR: points of cell c are [start[c], start[c+1])
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3i dims_ = Eigen::Vector3i::Zero();
  double cell_ = 1.0;
  size_t dropped_ = 0;
};

}  // namespace gust::corridor
