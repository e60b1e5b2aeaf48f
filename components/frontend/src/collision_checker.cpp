#include "gust/frontend/collision_checker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace gust::frontend {

AnalyticCollisionChecker::AnalyticCollisionChecker(const Eigen::Vector3d& min,
                                                   const Eigen::Vector3d& max, double index_cell)
    : bounded_(true), min_(min), max_(max), cell_(index_cell) {
  if (!((max - min).minCoeff() > 0) || !(index_cell > 0) || !min.allFinite() || !max.allFinite())
    throw std::invalid_argument("AnalyticCollisionChecker: need max > min and index_cell > 0");
  nx_ = std::max(1, static_cast<int>(std::ceil((max.x() - min.x()) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((max.y() - min.y()) / cell_)));
  cells_.resize(static_cast<size_t>(nx_) * static_cast<size_t>(ny_));
}

void AnalyticCollisionChecker::index(int id, double x0, double y0, double x1, double y1) {
  if (!bounded_) return;
  const auto cx = [&](double x) {
    return std::clamp(static_cast<int>(std::floor((x - min_.x()) / cell_)), 0, nx_ - 1);
  };
  const auto cy = [&](double y) {
    return std::clamp(static_cast<int>(std::floor((y - min_.y()) / cell_)), 0, ny_ - 1);
  };
  if (x1 < min_.x() || y1 < min_.y() || x0 > max_.x() || y0 > max_.y()) return;
  for (int j = cy(y0); j <= cy(y1); ++j)
    for (int i = cx(x0); i <= cx(x1); ++i) cells_[static_cast<size_t>(j * nx_ + i)].push_back(id);
}

void AnalyticCollisionChecker::add_sphere(const Eigen::Vector3d& center, double radius) {
  if (!center.allFinite() || !(radius > 0) || !std::isfinite(radius))
    throw std::invalid_argument("AnalyticCollisionChecker::add_sphere: need a finite centre and radius > 0");
  shapes_.push_back({Kind::kSphere, center, Eigen::Vector3d::Zero(), radius});
  index(static_cast<int>(shapes_.size()) - 1, center.x() - radius, center.y() - radius,
        center.x() + radius, center.y() + radius);
}

void AnalyticCollisionChecker::add_cylinder(double x, double y, double radius, double z_min,
                                            double z_max) {
  if (!std::isfinite(x) || !std::isfinite(y) || !(radius > 0) || !std::isfinite(radius) ||
      !std::isfinite(z_min) || !std::isfinite(z_max) || !(z_max > z_min))
    throw std::invalid_argument(
        "AnalyticCollisionChecker::add_cylinder: need finite values, radius > 0, z_max > z_min");
  shapes_.push_back({Kind::kCylinder, {x, y, z_min}, {radius, z_max, 0.0}, radius});
  index(static_cast<int>(shapes_.size()) - 1, x - radius, y - radius, x + radius, y + radius);
}

void AnalyticCollisionChecker::add_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max) {
  if (!min.allFinite() || !max.allFinite() || !((max - min).minCoeff() > 0))
    throw std::invalid_argument("AnalyticCollisionChecker::add_box: need finite corners, max > min");
  shapes_.push_back({Kind::kBox, min, max, 0.0});
  index(static_cast<int>(shapes_.size()) - 1, min.x(), min.y(), max.x(), max.y());
}

double AnalyticCollisionChecker::shape_distance(const Shape& s, const Eigen::Vector3d& p) const {
  switch (s.kind) {
    case Kind::kSphere:
      return (p - s.a).norm() - s.radius;
    case Kind::kCylinder: {
      const double radial = std::hypot(p.x() - s.a.x(), p.y() - s.a.y()) - s.radius;
      const double axial = std::max(s.a.z() - p.z(), p.z() - s.b.y());
      if (radial <= 0 && axial <= 0) return std::max(radial, axial);
      return std::hypot(std::max(radial, 0.0), std::max(axial, 0.0));
    }
    case Kind::kBox: {
      const Eigen::Vector3d d = (s.a - p).cwiseMax(p - s.b);  // > 0 outside on that axis
      if (d.maxCoeff() <= 0) return d.maxCoeff();
      return d.cwiseMax(0.0).norm();
    }
  }
  return std::numeric_limits<double>::infinity();
}

double AnalyticCollisionChecker::bounds_distance(const Eigen::Vector3d& p) const {
  if (!bounded_) return std::numeric_limits<double>::infinity();
  return std::min((p - min_).minCoeff(), (max_ - p).minCoeff());
}

bool AnalyticCollisionChecker::is_free(const Eigen::Vector3d& p, double radius) const {
  if (!p.allFinite()) return false;
  if (!bounded_) {
    for (const Shape& s : shapes_)
      if (shape_distance(s, p) <= radius) return false;
    return true;
  }
  if (bounds_distance(p) <= radius) return false;
  const int i0 = std::max(0, static_cast<int>(std::floor((p.x() - radius - min_.x()) / cell_)));
  const int i1 = std::min(nx_ - 1, static_cast<int>(std::floor((p.x() + radius - min_.x()) / cell_)));
  const int j0 = std::max(0, static_cast<int>(std::floor((p.y() - radius - min_.y()) / cell_)));
  const int j1 = std::min(ny_ - 1, static_cast<int>(std::floor((p.y() + radius - min_.y()) / cell_)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i)
      for (int id : cells_[static_cast<size_t>(j * nx_ + i)])
        if (shape_distance(shapes_[static_cast<size_t>(id)], p) <= radius) return false;
  return true;
}

bool AnalyticCollisionChecker::known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const {
  if (!bounded_) return false;
  *min = min_;
  *max = max_;
  return true;
}

double AnalyticCollisionChecker::clearance(const Eigen::Vector3d& p) const {
  double d = bounds_distance(p);
  for (const Shape& s : shapes_) d = std::min(d, shape_distance(s, p));
  return d;
}

}  // namespace gust::frontend
