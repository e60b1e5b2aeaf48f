// Drawing geometry for the viewer: corridor polytopes given as halfspace sets become
// vertex/face meshes, safe-ellipsoid shape matrices become centre/radii/rotation.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <vector>

namespace gust::viz {

// {p : normal . p <= offset}; the normal need not be unit length.
struct Halfspace {
  Eigen::Vector3d normal{0, 0, 1};
  double offset = 0.0;
};

// A convex polyhedron for drawing. Every face is a convex polygon of vertex indices,
// counter-clockwise seen from outside (right-hand rule gives the outward normal).
struct PolytopeMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<int>> faces;
  bool empty() const { return faces.empty(); }
};

// The polyhedron {p : a_i . p <= b_i} intersected with the box [clip_min, clip_max]
// (corridor polytopes are bounded, but a malformed one must not draw to infinity), by
// enumerating the vertices of every plane triple. O(n^4) for n halfspaces, which is fine
// for the <= ~40 planes of a corridor polytope. An empty intersection (infeasible set, or
// one of zero volume) gives an empty mesh; a halfspace with a zero or non-finite normal
// or offset gives nullopt and *error.
std::optional<PolytopeMesh> polytope_mesh(const std::vector<Halfspace>& halfspaces,
                                          const Eigen::Vector3d& clip_min, const Eigen::Vector3d& clip_max,
                                          std::string* error = nullptr);

// An ellipsoid {p : (p - c)^T Q^-1 (p - c) <= 1} as drawn: a unit sphere scaled by radii
// along its local axes, rotated, moved to center.
struct EllipsoidShape {
  Eigen::Vector3d center{0, 0, 0};
  Eigen::Vector3d radii{0, 0, 0};  // m, sqrt of Q's eigenvalues (ascending)
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // local axes -> world
};

// From the upper triangle q = {xx, xy, xz, yy, yz, zz} of Q (m^2). nullopt when q is not
// finite, or Q is not positive semi-definite (an eigenvalue below -1e-9 * trace).
// Eigenvalues within that tolerance below zero are clamped to a zero radius.
std::optional<EllipsoidShape> ellipsoid_shape(const Eigen::Vector3d& center, const std::array<double, 6>& q);

}  // namespace gust::viz
