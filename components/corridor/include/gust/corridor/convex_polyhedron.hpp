// Boundary representation of a bounded {p : A p <= b}: one vertex loop per facet, built by
// clipping a cube by every halfspace in turn. Gives the exact volume, the vertices, and
// which halfspaces are facets (the others are redundant and can be dropped without
// changing the set). O(halfspaces x boundary size); a few microseconds for 30 halfspaces.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "gust/corridor/polytope.hpp"

namespace gust::corridor {

class ConvexPolyhedron {
 public:
  struct Face {
    int halfspace = -1;  // row of A; -1 for a face of the starting cube
    std::vector<Eigen::Vector3d> loop;  // counter-clockwise seen from outside
  };

  // `bound`: half edge of the starting cube around the origin, m. The input must describe
  // a set inside that cube (the corridor's polytopes always contain their local box faces);
  // faces of the cube that survive mean the set was unbounded there (bounded() false).
  static ConvexPolyhedron from_halfspaces(const HalfspaceNormals& normals,
                                          const Eigen::VectorXd& offsets, double bound = 1e4);

  bool empty() const { return faces_.empty(); }
  bool bounded() const;
  double volume() const;  // m^3, 0 when empty
  const std::vector<Face>& faces() const { return faces_; }
  std::vector<Eigen::Vector3d> vertices() const;  // unique within 1e-9 m
  // Per row of A: true when it supports a facet of positive area (not redundant).
  const std::vector<bool>& facet() const { return facet_; }
  // Euclidean distance from p to the set (0 inside). Exact: min over facet polygons.
  double distance(const Eigen::Vector3d& p) const;

 private:
  void clip(const Eigen::Vector3d& a, double b, int halfspace);

  std::vector<Face> faces_;
  std::vector<bool> facet_;
};

}  // namespace gust::corridor
