// The search's only view of the world: "is a body of this radius at p free?". Keeps the
// search independent of the map representation. Implementations:
//  - AnalyticCollisionChecker (here): spheres, vertical cylinders and boxes inside world
//    bounds; exact, cheap; for tests, benchmarks and simple scenarios.
//  - OccupancyViewChecker (occupancy_checker.hpp): the mapping team's OccupancyView.
// All positions in metres, world frame (z up). Implementations must be safe to call
// concurrently from const methods (no hidden caches).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace gust::frontend {

// A coarse picture of free space for search guidance: cells of edge `cell` (m) from `min`
// (world), x fastest; passable[i] != 0 when cell i holds a region free at `radius`. A
// guide, not a proof: the search still checks every point, and a cell marked 0 is only
// explored last. The outermost layer of cells is always 0 (no bounds checks for
// neighbours); dims >= 3 per axis.
struct GuideGrid {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  double cell = 0.0;
  double radius = 0.0;
  std::array<int, 3> dims{0, 0, 0};
  std::vector<uint8_t> passable;
};

// Answer of CollisionChecker::quick_check.
enum class QuickCheck : uint8_t { kFree, kBlocked, kUnsure };

class CollisionChecker {
 public:
  virtual ~CollisionChecker() = default;
  // True when a sphere of `radius` (m, >= 0) centred at p touches no obstacle (and, for
  // bounded worlds, lies inside the bounds).
  virtual bool is_free(const Eigen::Vector3d& p, double radius) const = 0;
  // A cheap first look: kFree / kBlocked only when is_free(p, radius) says so, kUnsure
  // when only is_free can tell. Lets a caller testing many points reject on any blocked
  // point before paying for the unsure ones. Default: is_free itself (never kUnsure).
  virtual QuickCheck quick_check(const Eigen::Vector3d& p, double radius) const {
    return is_free(p, radius) ? QuickCheck::kFree : QuickCheck::kBlocked;
  }
  // The checker's GuideGrid, if it keeps one (nullptr: none).
  virtual const GuideGrid* guide_grid() const { return nullptr; }
  // The axis-aligned region (m, world) outside which everything counts as occupied, e.g.
  // the map window; false when there is none. The search clips its horizon to it, so a
  // goal outside the map gets a partial path to the map's edge instead of a failure.
  virtual bool known_region(Eigen::Vector3d* /*min*/, Eigen::Vector3d* /*max*/) const {
    return false;
  }
};

class AnalyticCollisionChecker final : public CollisionChecker {
 public:
  // Unbounded world, linear scan over the obstacles.
  AnalyticCollisionChecker() = default;
  // World box [min, max] (outside counts as occupied: the whole sphere must be inside).
  // Obstacles are indexed on an xy grid of `index_cell` metres over the box, so a query
  // looks at the few obstacles near p only.
  AnalyticCollisionChecker(const Eigen::Vector3d& min, const Eigen::Vector3d& max,
                           double index_cell = 1.0);

  void add_sphere(const Eigen::Vector3d& center, double radius);
  // Vertical cylinder, axis at (x, y), from z_min to z_max.
  void add_cylinder(double x, double y, double radius, double z_min, double z_max);
  void add_box(const Eigen::Vector3d& min, const Eigen::Vector3d& max);

  bool is_free(const Eigen::Vector3d& p, double radius) const override;
  // The world box when bounded.
  bool known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const override;
  // Distance (m) from p to the nearest obstacle surface, negative inside one; the world
  // bounds count as obstacles when set. +inf for an empty unbounded world.
  double clearance(const Eigen::Vector3d& p) const;

  size_t obstacle_count() const { return shapes_.size(); }

 private:
  enum class Kind : uint8_t { kSphere, kCylinder, kBox };
  struct Shape {
    Kind kind;
    Eigen::Vector3d a;  // sphere centre / cylinder (x, y, z_min) / box min
    Eigen::Vector3d b;  // cylinder (radius, z_max, -) / box max
    double radius;      // sphere, cylinder
  };
  double shape_distance(const Shape& s, const Eigen::Vector3d& p) const;
  void index(int id, double x0, double y0, double x1, double y1);
  double bounds_distance(const Eigen::Vector3d& p) const;

  std::vector<Shape> shapes_;
  bool bounded_ = false;
  Eigen::Vector3d min_ = Eigen::Vector3d::Zero(), max_ = Eigen::Vector3d::Zero();
  double cell_ = 1.0;
  int nx_ = 0, ny_ = 0;
  // Shape ids whose xy footprint touches each cell (footprints clipped to the bounds:
  // a free sphere lies inside them anyway).
  std::vector<std::vector<int>> cells_;
};

}  // namespace gust::frontend
