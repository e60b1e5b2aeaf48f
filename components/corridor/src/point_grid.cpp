#include "gust/corridor/point_grid.hpp"

#include <algorithm>
#include <cmath>

namespace gust::corridor {

PointGrid::PointGrid(const std::vector<Eigen::Vector3d>& points, double cell, size_t max_cells) {
  cell_ = std::isfinite(cell) && cell > 0 ? cell : 1.0;
  std::vector<Eigen::Vector3d> finite;
  finite.reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    if (p.allFinite())
      finite.push_back(p);
    else
      ++dropped_;
  }
  if (finite.empty()) {
    cell_start_.assign(1, 0);
    return;
  }
  Eigen::Vector3d lo = finite.front(), hi = finite.front();
  for (const Eigen::Vector3d& p : finite) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  origin_ = lo;
  const Eigen::Vector3d span = hi - lo;
  for (;;) {
    const Eigen::Vector3d n = (span / cell_).array().floor() + 1.0;
    if (n.prod() <= static_cast<double>(std::max<size_t>(max_cells, 1))) {
      dims_ = n.cast<int>();
      break;
    }
    cell_ *= 1.5;
  }
  const size_t ncell = static_cast<size_t>(dims_.prod());
  std::vector<uint32_t> idx(finite.size());
  cell_start_.assign(ncell + 1, 0);
  for (size_t i = 0; i < finite.size(); ++i) {
    const Eigen::Vector3i c = ((finite[i] - origin_) / cell_).array().floor().cast<int>().cwiseMin(dims_.array() - 1);
    idx[i] = static_cast<uint32_t>((static_cast<size_t>(c.z()) * static_cast<size_t>(dims_.y()) + static_cast<size_t>(c.y())) *
                                       static_cast<size_t>(dims_.x()) +
                                   static_cast<size_t>(c.x()));
    ++cell_start_[idx[i] + 1];
  }
  for (size_t c = 0; c < ncell; ++c) cell_start_[c + 1] += cell_start_[c];
  points_.resize(finite.size());
  std::vector<uint32_t> fill(cell_start_.begin(), cell_start_.end() - 1);
  for (size_t i = 0; i < finite.size(); ++i) points_[fill[idx[i]]++] = finite[i];
}

size_t PointGrid::crop(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                       std::vector<Eigen::Vector3d>* out) const {
  if (points_.empty() || !lo.allFinite() || !hi.allFinite()) return 0;
  const Eigen::Vector3i c0 =
      ((lo - origin_) / cell_).array().floor().cwiseMax(0.0).cwiseMin((dims_.array() - 1).cast<double>()).cast<int>();
  const Eigen::Vector3i c1 =
      ((hi - origin_) / cell_).array().floor().cwiseMax(0.0).cwiseMin((dims_.array() - 1).cast<double>()).cast<int>();
  if ((hi.array() < origin_.array()).any() ||
      (lo.array() > (origin_ + dims_.cast<double>() * cell_).array()).any())
    return 0;
  size_t n = 0;
  for (int z = c0.z(); z <= c1.z(); ++z)
    for (int y = c0.y(); y <= c1.y(); ++y) {
      const size_t row = (static_cast<size_t>(z) * static_cast<size_t>(dims_.y()) + static_cast<size_t>(y)) *
                         static_cast<size_t>(dims_.x());
      // Cells of one row are contiguous in memory: one range per row.
      const uint32_t b = cell_start_[row + static_cast<size_t>(c0.x())];
      const uint32_t e = cell_start_[row + static_cast<size_t>(c1.x()) + 1];
      for (uint32_t i = b; i < e; ++i) {
        const Eigen::Vector3d& p = points_[i];
        if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) {
          out->push_back(p);
          ++n;
        }
      }
    }
  return n;
}

}  // namespace gust::corridor
