// What rviz2 / Foxglove draw of Gust's plan, as plain geometry (the component puts it into
// visualization_msgs/Marker): polytope edges for LINE_LIST markers. Polytope meshes and
// ellipsoid shapes come from gust/viz/geometry.hpp.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "gust/viz/geometry.hpp"

namespace gust::ros2_bridge {

// Every edge of the mesh once, as consecutive point pairs (a LINE_LIST's points).
std::vector<Eigen::Vector3d> polytope_edge_points(const viz::PolytopeMesh& mesh);

}  // namespace gust::ros2_bridge
