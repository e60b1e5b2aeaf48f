#include "gust/frontend/clearance.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace gust::frontend {

double required_check_radius(double corridor_radius, double voxel, double spacing, double sag) {
  const double need = corridor_radius + kCorridorFreeClearance + std::max(0.0, sag);
  return std::sqrt(need * need + 0.25 * spacing * spacing) - 0.5 * voxel;
}

double max_check_spacing(double check_radius, double corridor_radius, double voxel, double sag) {
  const double big = check_radius + 0.5 * voxel;
  const double need = corridor_radius + kCorridorFreeClearance + std::max(0.0, sag);
  if (big <= need) return 0.0;
  return 2.0 * std::sqrt(big * big - need * need);
}

double search_step_bound(const SearchOptions& o) {
  return std::sqrt(3.0) * o.max_vel * o.tau / o.collision_substeps;
}

double search_sag_bound(const SearchOptions& o, double force_bound, double reference_dt) {
  const double a_max = std::sqrt(3.0) * (o.max_acc + std::max(0.0, force_bound));
  const double dt_sub = o.tau / o.collision_substeps;
  return a_max * (dt_sub * dt_sub + reference_dt * reference_dt) / 8.0;
}

double search_check_radius(const SearchOptions& o, double corridor_radius, double voxel,
                           double force_bound, double reference_dt) {
  return std::max(o.inflation_radius,
                  required_check_radius(corridor_radius, voxel, search_step_bound(o),
                                        search_sag_bound(o, force_bound, reference_dt)));
}

double tube_check_radius(const Eigen::Matrix3d& safe, double base_radius, double max_radius,
                         const SearchOptions& o, double corridor_radius, double voxel, double force_bound,
                         double reference_dt) {
  if (!safe.allFinite()) return 0.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(0.5 * (safe + safe.transpose()),
                                                           Eigen::EigenvaluesOnly);
  if (eig.info() != Eigen::Success || eig.eigenvalues().minCoeff() < -1e-9) return 0.0;
  const double semi_axis = std::sqrt(std::max(0.0, eig.eigenvalues().maxCoeff()));
  const double need = search_check_radius(o, corridor_radius + semi_axis, voxel, force_bound, reference_dt);
  const double rounded = std::ceil(need / 0.05 - 1e-9) * 0.05;
  return std::max(base_radius, std::min(max_radius, rounded));
}

int first_blocked_piece(const std::vector<Eigen::Vector3d>& points, const CollisionChecker& checker,
                        double radius, double spacing, size_t from) {
  for (size_t k = from; k < points.size(); ++k) {
    if (!checker.is_free(points[k], radius)) return static_cast<int>(k);
    if (k + 1 == points.size() || !(spacing > 0)) continue;
    const Eigen::Vector3d d = points[k + 1] - points[k];
    const int n = static_cast<int>(std::ceil(d.norm() / spacing));
    for (int i = 1; i < n; ++i)
      if (!checker.is_free(points[k] + (static_cast<double>(i) / n) * d, radius))
        return static_cast<int>(k);
  }
  return -1;
}

}  // namespace gust::frontend
