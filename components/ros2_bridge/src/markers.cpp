#include "gust/ros2_bridge/markers.hpp"

#include <set>
#include <utility>

namespace gust::ros2_bridge {

std::vector<Eigen::Vector3d> polytope_edge_points(const viz::PolytopeMesh& mesh) {
  std::set<std::pair<int, int>> edges;
  for (const auto& face : mesh.faces)
    for (size_t i = 0; i < face.size(); ++i) {
      const int a = face[i], b = face[(i + 1) % face.size()];
      if (a != b) edges.insert({std::min(a, b), std::max(a, b)});
    }
  std::vector<Eigen::Vector3d> points;
  points.reserve(2 * edges.size());
  for (const auto& [a, b] : edges) {
    points.push_back(mesh.vertices[static_cast<size_t>(a)]);
    points.push_back(mesh.vertices[static_cast<size_t>(b)]);
  }
  return points;
}

}  // namespace gust::ros2_bridge
