// Static world of the simulator: obstacle geometry, the ground plane and the world
// bounds, with the queries the simulator needs (signed distance, body-ellipsoid
// clearance, ray casting, depth-image rendering). All in the world frame (z up), metres.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <limits>
#include <optional>
#include <vector>

namespace gust::sim {

// Box rotated by `yaw` (rad) about the world z axis through its centre. An axis-aligned
// box has yaw 0; walls are boxes with the wall's direction as yaw.
struct OrientedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();        // m, world
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  // m, > 0, in the box frame
  double yaw = 0.0;                                        // rad
};

// Vertical cylinder (a tree trunk, a pole).
struct Cylinder {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m, world xy
  double radius = 0.0;                               // m, > 0
  double z_min = 0.0;                                // m
  double z_max = 0.0;                                // m, > z_min
};

struct WorldSpec {
  Eigen::Vector3d bounds_min{-20.0, -20.0, -1.0};  // m; the vehicle centre leaving
  Eigen::Vector3d bounds_max{20.0, 20.0, 6.0};     // [min, max] counts as a collision
  bool ground = true;                              // plane z = 0, solid below
  std::vector<OrientedBox> boxes;
  std::vector<Cylinder> cylinders;  // includes the trees of a generated forest
};

// Pinhole depth camera. Sensor frame: +x along the optical axis, +y left, +z up (the
// body frame's convention). Pixel (u, v): column u from the left, row v from the top;
// its ray goes through the pixel centre. Range is the Euclidean distance along the ray.
struct DepthCameraModel {
  int width = 160;            // pixels
  int height = 120;           // pixels
  double fov_h_deg = 87.0;    // horizontal field of view (RealSense D435-like)
  double fov_v_deg = 58.0;    // vertical field of view
  double range_min = 0.1;     // m, closer returns are dropped
  double range_max = 6.0;     // m, farther returns are dropped

  // Unit ray of pixel (u, v) in the sensor frame.
  Eigen::Vector3d ray(int u, int v) const;
};

// Index of the obstacle a query found: >= 0 indexes obstacles(); or one of these.
constexpr int kGroundIndex = -1;
constexpr int kNoObstacle = -2;

struct Clearance {
  // m. > 0: a lower bound on the gap between the body ellipsoid and the nearest obstacle
  // (exact up to a tolerance of ~1 mm). <= 0: touching or penetrating.
  double distance = std::numeric_limits<double>::infinity();
  int obstacle = kNoObstacle;
};

class World {
 public:
  enum class Kind { kBox, kCylinder };
  // One obstacle, for enumeration (mapping ground truth, visualisation).
  struct Obstacle {
    Kind kind;
    OrientedBox box;        // valid when kind == kBox
    Cylinder cylinder;      // valid when kind == kCylinder
    Eigen::Vector3d aabb_min;  // m, world-aligned bounding box
    Eigen::Vector3d aabb_max;
  };

  // Throws std::invalid_argument on degenerate geometry (checked by the scenario loader
  // first, so a scenario file never gets here with it).
  explicit World(const WorldSpec& spec);

  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  bool ground() const { return ground_; }
  const Eigen::Vector3d& bounds_min() const { return bounds_min_; }
  const Eigen::Vector3d& bounds_max() const { return bounds_max_; }
  bool in_bounds(const Eigen::Vector3d& p) const;

  // Signed distance (m) from p to the nearest obstacle surface, ground included when on;
  // negative inside. +inf when the world is empty.
  double distance(const Eigen::Vector3d& p) const;
  bool occupied(const Eigen::Vector3d& p) const { return distance(p) <= 0.0; }

  // Body ellipsoid {p + R diag(r, r, h) u : |u| <= 1} (R body -> world) against every
  // obstacle and the ground. Conservative: the distance is never larger than the true gap.
  Clearance clearance_ellipsoid(const Eigen::Vector3d& p, const Eigen::Matrix3d& R, double r,
                                double h) const;

  // Distance along the unit direction `dir` to the first surface within max_range.
  std::optional<double> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                                double max_range) const;

  // Range image (row-major, width * height) for a camera at p_ws with orientation R_ws
  // (sensor -> world): range in m, +inf where nothing is hit within range_max. Obstacles
  // are culled by range and projected to a pixel rectangle first, so the cost scales with
  // the pixels they cover, not with the number of obstacles.
  void render_ranges(const DepthCameraModel& cam, const Eigen::Vector3d& p_ws,
                     const Eigen::Matrix3d& R_ws, std::vector<float>* ranges) const;
  // The same as points in the sensor frame, returns in [range_min, range_max] only.
  std::vector<Eigen::Vector3f> render_depth(const DepthCameraModel& cam,
                                            const Eigen::Vector3d& p_ws,
                                            const Eigen::Matrix3d& R_ws) const;

 private:
  double obstacle_sdf(const Obstacle& o, const Eigen::Vector3d& p) const;
  Eigen::Vector3d closest_point(const Obstacle& o, const Eigen::Vector3d& p) const;
  // Entry distance of the ray into the obstacle in [0, t_max], if any.
  std::optional<double> ray_obstacle(const Obstacle& o, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& dir, double t_max) const;
  double ellipsoid_gap(const Obstacle& o, const Eigen::Vector3d& p, const Eigen::Matrix3d& M) const;

  std::vector<Obstacle> obstacles_;
  bool ground_;
  Eigen::Vector3d bounds_min_, bounds_max_;
};

}  // namespace gust::sim
