// Seeded synthetic forest as an occupancy point set (voxel centres of tree surfaces), for
// tests and the bench: vertical trunks (cylinder shells) and, on some trees, a spherical
// crown shell. Trees are added at random positions until target_points is reached;
// optionally no tree comes within lane_clearance of a lane polyline (a free flight path).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace gust::corridor {

struct ForestOptions {
  uint64_t seed = 1;
  Eigen::Vector2d size{40.0, 40.0};  // m, trees in [0, size.x] x [0, size.y]
  double height = 5.0;               // m, trunk top; the ground (z = 0) has no points
  double resolution = 0.1;           // m, voxel edge: points are voxel centres, unique
  size_t target_points = 64000;      // stop adding trees once reached
  double trunk_radius_min = 0.1, trunk_radius_max = 0.25;  // m
  double crown_probability = 0.5;
  double crown_radius_min = 0.5, crown_radius_max = 1.0;  // m
  double crown_height_min = 2.5, crown_height_max = 4.0;  // m, crown centre
  std::vector<Eigen::Vector3d> lane;  // polyline kept free (may be empty)
  double lane_clearance = 1.0;        // m, from the lane to any point
  int max_trees = 100000;  // attempts (trees rejected by the lane count)
};

struct Forest {
  std::vector<Eigen::Vector3d> points;
  int trees = 0;
};

Forest make_forest(const ForestOptions& options);

}  // namespace gust::corridor
