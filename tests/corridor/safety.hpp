// Exhaustive safety check shared by the corridor tests.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gust/corridor/convex_polyhedron.hpp"
#include "gust/corridor/corridor_builder.hpp"
#include "gust/corridor/polytope.hpp"

namespace gust::corridor::test {

// The geometry of these tests was laid out for an inflation radius of 0.3 m (the default
// before the body stopped being counted in the corridor as well as in the NMPC).
inline PolytopeOptions at_r03(PolytopeOptions o) {
  o.inflation_radius = 0.3;
  return o;
}
inline CorridorOptions at_r03(CorridorOptions o) {
  o.polytope.inflation_radius = 0.3;
  return o;
}


// Number of points closer than r (Euclidean) to the polytope, over the whole cloud. A
// single halfspace with a . p - b >= r proves a point safe; otherwise the exact distance
// to the polyhedron decides.
inline int points_within(const Polytope& P, const std::vector<Eigen::Vector3d>& cloud, double r) {
  const ConvexPolyhedron poly = ConvexPolyhedron::from_halfspaces(P.normals, P.offsets);
  int bad = 0;
  for (const Eigen::Vector3d& p : cloud) {
    if (!p.allFinite()) continue;
    if ((P.normals * p - P.offsets).maxCoeff() >= r - 1e-9) continue;
    if (poly.distance(p) < r - 1e-9) ++bad;
  }
  return bad;
}

}  // namespace gust::corridor::test
