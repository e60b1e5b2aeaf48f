// Test and bench support: seeded random forests (vertical cylinders on a ground plane),
// as an exact AnalyticCollisionChecker and as a real OccupancyView built by the mapping
// pipeline (MapBuilder insertion of synthetic surface points, serialize_window, parse), so
// searches run on the same query path as in flight.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "gust/frontend/collision_checker.hpp"
#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/occupancy_view.hpp"

namespace gust::frontend::test_worlds {

struct Tree {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  // m, world xy
  double radius = 0.2;                               // m
  double height = 4.0;                               // m, from z = 0
};

struct ForestSpec {
  Eigen::Vector2d region_min{-5.5, -5.5};
  Eigen::Vector2d region_max{5.5, 5.5};
  int count = 40;
  double radius_min = 0.15;
  double radius_max = 0.35;
  double height = 4.0;
  double min_gap = 0.9;  // m, surface to surface
};

// Rejection sampling; fewer trees than asked only when the region is too crowded.
inline std::vector<Tree> random_forest(const ForestSpec& spec, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(spec.region_min.x(), spec.region_max.x());
  std::uniform_real_distribution<double> uy(spec.region_min.y(), spec.region_max.y());
  std::uniform_real_distribution<double> ur(spec.radius_min, spec.radius_max);
  std::vector<Tree> trees;
  for (int attempt = 0; attempt < 200 * spec.count && static_cast<int>(trees.size()) < spec.count;
       ++attempt) {
    Tree t{{ux(rng), uy(rng)}, ur(rng), spec.height};
    bool ok = true;
    for (const Tree& o : trees)
      if ((o.center - t.center).norm() < o.radius + t.radius + spec.min_gap) ok = false;
    if (ok) trees.push_back(t);
  }
  return trees;
}

// Exact geometry: trees plus the ground (z <= 0) inside the box [min, max].
inline AnalyticCollisionChecker analytic_forest(const std::vector<Tree>& trees,
                                                const Eigen::Vector3d& min,
                                                const Eigen::Vector3d& max, bool ground = true) {
  AnalyticCollisionChecker c(min, max, 1.0);
  if (ground) c.add_box(Eigen::Vector3d(min.x(), min.y(), min.z() - 1.0),
                        Eigen::Vector3d(max.x(), max.y(), 0.0));
  for (const Tree& t : trees) c.add_cylinder(t.center.x(), t.center.y(), t.radius, 0.0, t.height);
  return c;
}

// World points on the tree surfaces (0.04 m spacing) and one layer of ground points just
// below z = 0, covering the window [center - half, center + half].
inline std::vector<Eigen::Vector3d> forest_surface_points(const std::vector<Tree>& trees,
                                                          const Eigen::Vector3d& center,
                                                          const Eigen::Vector3d& half,
                                                          bool ground = true) {
  std::vector<Eigen::Vector3d> pts;
  constexpr double kStep = 0.04;
  for (const Tree& t : trees) {
    const int na = std::max(8, static_cast<int>(std::ceil(2.0 * M_PI * t.radius / kStep)));
    for (double z = 0.02; z < t.height; z += kStep)
      for (int a = 0; a < na; ++a) {
        const double th = 2.0 * M_PI * a / na;
        pts.emplace_back(t.center.x() + t.radius * std::cos(th),
                         t.center.y() + t.radius * std::sin(th), z);
      }
  }
  if (ground)
    for (double x = center.x() - half.x() + 0.05; x < center.x() + half.x(); x += 0.1)
      for (double y = center.y() - half.y() + 0.05; y < center.y() + half.y(); y += 0.1)
        pts.emplace_back(x, y, -0.05);
  return pts;
}

// One scan of world `points` from a sensor at `center` (identity orientation) into a
// MapBuilder at `resolution`, the window of half extent `half` around `center` serialised:
// the occupancy_map content the mapping component would publish. nullopt (and *error) when
// the mapping pipeline refuses the cloud.
inline std::optional<mapping::MapSnapshot> scan_snapshot(const std::vector<Eigen::Vector3d>& points,
                                                         const Eigen::Vector3d& center,
                                                         const Eigen::Vector3d& half,
                                                         double resolution = 0.1,
                                                         std::string* error = nullptr) {
  mapping::MapBuilderConfig cfg;
  cfg.resolution = resolution;
  cfg.max_range = std::min(200.0 * resolution, half.norm() + 1.0);
  cfg.max_clearing_range = cfg.max_range;
  cfg.window_half_extent = half;
  cfg.prune_outside_window = false;
  mapping::MapBuilder builder(cfg);
  std::vector<Eigen::Vector3f> sensor_points;
  for (const Eigen::Vector3d& p : points) sensor_points.push_back((p - center).cast<float>());
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = center;
  const mapping::InsertSummary s = builder.insert(sensor_points, pose, 1);
  if (!s.accepted) {
    if (error) *error = "MapBuilder dropped the cloud: " + s.brief();
    return std::nullopt;
  }
  return builder.serialize_window(center);
}

// The forest's points scanned (scan_snapshot) and parsed back: the OccupancyView the
// frontend would receive on `occupancy_map`.
inline std::optional<mapping::OccupancyView> forest_view(const std::vector<Tree>& trees,
                                                         const Eigen::Vector3d& center,
                                                         const Eigen::Vector3d& half,
                                                         double resolution = 0.1,
                                                         bool ground = true,
                                                         std::string* error = nullptr,
                                                         const mapping::OccupancyPolicy& policy = {}) {
  const auto snapshot =
      scan_snapshot(forest_surface_points(trees, center, half, ground), center, half, resolution, error);
  if (!snapshot) return std::nullopt;
  return mapping::OccupancyView::parse(*snapshot, policy, error);
}

}  // namespace gust::frontend::test_worlds
