#include "gust/corridor/polytope.hpp"

#include <Eigen/LU>

#include <cmath>
#include <limits>
#include <numbers>

namespace gust::corridor {

double Ellipsoid::volume() const {
  return 4.0 / 3.0 * std::numbers::pi * std::abs(shape.determinant());
}

double Ellipsoid::support(const Eigen::Vector3d& a) const {
  return a.dot(center) + (shape.transpose() * a).norm();
}

double Polytope::slack(const Eigen::Vector3d& p) const {
  if (offsets.size() == 0) return std::numeric_limits<double>::infinity();
  return (offsets - normals * p).minCoeff();
}

}  // namespace gust::corridor
