// The geofence: an axis-aligned box (m, world) the planner never leaves (Gust issue 20).
// A goal outside it is refused (FrontendComponent); the search sees the world through a
// FencedChecker, so every checked point of every path, partial paths toward far goals
// included, lies inside the box (nodes, sub-steps and shots outside are blocked) and the
// search's horizon is clipped to the box along the start-goal ray (known_region).
//
//   geofence:
//     min: [-10000, -10000, -10000]   # m, world; default: effectively unbounded but finite
//     max: [10000, 10000, 10000]
#pragma once

#include <Eigen/Core>
#include <string>

#include "gust/frontend/collision_checker.hpp"

namespace gust {
class ConfigNode;
}

namespace gust::frontend {

struct Geofence {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1.0e4);  // m, world; key `min`
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1.0e4);   // m, world; key `max`

  // Inside the closed box (NaN: outside).
  bool contains(const Eigen::Vector3d& p) const;
  // "" or "geofence.max = (..): must be > min (..) on every axis" (finite, |value| <= 1e6).
  std::string validate() const;
  // "(-10, -10, 0) .. (10, 10, 5)"
  std::string describe() const;
  // Keys `min`, `max` (both optional); throws ConfigError naming the key and the rule.
  static Geofence load(const ConfigNode& node);
};

// The inner checker's answers inside the fence; blocked outside it. known_region() is the
// fence, intersected with the inner checker's region when it has one. Keeps a reference:
// `inner` must outlive it.
class FencedChecker final : public CollisionChecker {
 public:
  FencedChecker(const CollisionChecker& inner, const Geofence& fence) : inner_(&inner), fence_(fence) {}
  bool is_free(const Eigen::Vector3d& p, double radius) const override {
    return fence_.contains(p) && inner_->is_free(p, radius);
  }
  QuickCheck quick_check(const Eigen::Vector3d& p, double radius) const override {
    return fence_.contains(p) ? inner_->quick_check(p, radius) : QuickCheck::kBlocked;
  }
  const GuideGrid* guide_grid() const override { return inner_->guide_grid(); }
  bool known_region(Eigen::Vector3d* min, Eigen::Vector3d* max) const override;

 private:
  const CollisionChecker* inner_;
  Geofence fence_;
};

}  // namespace gust::frontend
