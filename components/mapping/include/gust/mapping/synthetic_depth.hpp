// A deterministic synthetic depth camera over axis-aligned boxes, for the mapping tests
// and benchmark (and for anyone who needs a cloud without the simulator). Ideal pinhole,
// optional Gaussian range noise from a caller-seeded generator.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <vector>

namespace gust::mapping::synthetic {

struct Box {
  Eigen::Vector3d min;  // m, world
  Eigen::Vector3d max;
};

struct DepthCamera {
  int width = 320;
  int height = 240;
  double hfov = 1.5707963267948966;  // rad, horizontal field of view (90 deg)
  double max_depth = 10.0;           // m, no return (NaN point) beyond this
  double range_noise = 0.0;          // m, 1-sigma along the ray
};

// Distance along the unit ray (o, d) to the first box, or +inf.
double ray_cast(const std::vector<Box>& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d);

// One scan: points in the SENSOR frame (x forward, y left, z up: the sensor looks along +x),
// row-major, NaN where nothing is hit within max_depth. `sensor_pose` maps sensor -> world.
std::vector<Eigen::Vector3f> render(const std::vector<Box>& scene, const DepthCamera& cam,
                                    const Eigen::Isometry3d& sensor_pose, std::mt19937* rng = nullptr);

}  // namespace gust::mapping::synthetic
