// Plain geometric types of the corridor: an ellipsoid and a convex polytope {p : A p <= b}.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace gust::corridor {

// E = {shape * u + center : |u| <= 1}; shape is lower triangular with a positive diagonal
// (the form the MVIE solver optimises), so det(shape) is the product of its diagonal.
struct Ellipsoid {
  Eigen::Matrix3d shape = Eigen::Matrix3d::Zero();
  Eigen::Vector3d center = Eigen::Vector3d::Zero();

  double volume() const;  // m^3
  // Largest a . x over E: the support function a . center + |shape^T a|.
  double support(const Eigen::Vector3d& a) const;
};

// Rows of the polytope's inequality matrix: one unit outward normal per row.
using HalfspaceNormals = Eigen::Matrix<double, Eigen::Dynamic, 3>;

// {p : normals.row(i) . p <= offsets(i) for all i}, normals of unit length, world frame.
struct Polytope {
  HalfspaceNormals normals;
  Eigen::VectorXd offsets;
  // The seed segment this polytope was built around; it lies inside with a margin.
  Eigen::Vector3d seed_start = Eigen::Vector3d::Zero();
  Eigen::Vector3d seed_end = Eigen::Vector3d::Zero();
  // An ellipsoid inside the polytope: its MVIE when the last round solved it (kMvie, or
  // final_mvie), else the metric of the result's round shrunk about its centre to fit.
  Ellipsoid ellipsoid;
  double volume_m3 = 0.0;  // exact volume of the polytope

  int size() const { return static_cast<int>(offsets.size()); }
  // min_i (b_i - a_i . p): > 0 strictly inside, distance to the nearest face plane.
  double slack(const Eigen::Vector3d& p) const;
  bool contains(const Eigen::Vector3d& p, double margin = 0.0) const { return slack(p) >= margin; }
};

}  // namespace gust::corridor
