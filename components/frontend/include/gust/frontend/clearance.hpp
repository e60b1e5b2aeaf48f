// ONE clearance rule for the front-end and the corridor (Gust issue 16).
//
// The two checks differ in kind:
//  - corridor (components/corridor, PolytopeBuilder): a seed segment, a chord of the
//    published reference_path polyline (after up to 6 halvings, a chord of a few cm), is
//    refused when an occupied voxel CENTRE is closer than
//    polytope.inflation_radius + 1 mm (kCorridorFreeClearance).
//  - front-end (InflatedViewChecker / OccupancyView::is_occupied_inflated): a POINT is free
//    at radius r when no occupied voxel CUBE is within r of it.
// Analysis (voxel edge h, check radius r, corridor radius rc, m = 1 mm):
//  1. A voxel cube contains the ball of radius h/2 around its centre, so a point free at r
//     is more than R = r + h/2 from every occupied centre (cube distance + h/2 <= centre
//     distance). The discretisation works FOR the front-end; no half-diagonal is needed.
//  2. Two checked points at most s apart, both more than R from a centre c: every point of
//     the segment between them is at least sqrt(R^2 - s^2 / 4) from c.
//  3. A curve whose acceleration is bounded by a_max leaves the chord between two of its
//     points dt apart by at most a_max dt^2 / 8 (the sag); the corridor sees the polyline
//     through the samples (reference_dt apart), the search checks sub-steps
//     (tau / collision_substeps apart), so both sags add up.
// Hence the front-end's paths always get a corridor seed when
//     sqrt((r + h/2)^2 - s^2/4) - sag >= rc + m,
// i.e. r >= required_check_radius(rc, h, s, sag). The front-end checks (search, and the
// map check of the current path) use at least that radius; the search's sub-step spacing
// is bounded by search_step_bound() also when the start is faster than max_vel.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "gust/frontend/collision_checker.hpp"
#include "gust/frontend/search_options.hpp"

namespace gust::frontend {

// m, the corridor's "free clearance must be > 1 mm" (polytope_builder.cpp kMinFreeClearance).
constexpr double kCorridorFreeClearance = 1e-3;

// Smallest point-check radius (m, cube distance) for which points `spacing` apart, each
// free at it on a map of voxel edge `voxel`, keep the chord between them, displaced by at
// most `sag`, at least corridor_radius + kCorridorFreeClearance from every occupied voxel
// centre. May be negative (any radius works).
double required_check_radius(double corridor_radius, double voxel, double spacing, double sag);

// Largest spacing (m) between checked points at check_radius for the same guarantee; 0 when
// check_radius is too small even for coincident points.
double max_check_spacing(double check_radius, double corridor_radius, double voxel, double sag);

// m, the longest step between two points the search checks: sqrt(3) max_vel tau /
// collision_substeps (primitives from a start faster than max_vel are checked more densely,
// see kinodynamic_astar.hpp).
double search_step_bound(const SearchOptions& o);

// m, sag of the search's sub-step chords plus that of the reference_dt polyline, for an
// acceleration per axis of at most max_acc + force_bound (the input plus the nominal force,
// which the front-end bounds by its force envelope).
double search_sag_bound(const SearchOptions& o, double force_bound, double reference_dt);

// The radius the search checks at on a map of voxel edge `voxel`: max(inflation_radius,
// required_check_radius(corridor_radius, voxel, search_step_bound, search_sag_bound)).
double search_check_radius(const SearchOptions& o, double corridor_radius, double voxel,
                           double force_bound, double reference_dt);

// The radius the search prefers so that the NMPC's safe ellipsoid `safe` (m^2, body (+)
// reachable set of one stage, nmpc_prediction) fits the corridor when centred on the path:
// search_check_radius with corridor_radius + the ellipsoid's largest semi-axis, rounded
// up to 5 cm (fewer checker rebuilds), at most max_radius. 0 when `safe` is not a finite
// positive semi-definite shape; never below base_radius otherwise.
double tube_check_radius(const Eigen::Matrix3d& safe, double base_radius, double max_radius,
                         const SearchOptions& o, double corridor_radius, double voxel, double force_bound,
                         double reference_dt);

// First index k >= from such that the polyline piece [points[k], points[k+1]] (or the
// single point when it is the last) is not free at `radius` when checked at points at most
// `spacing` apart along it (both ends included); -1 when all are free. spacing <= 0 checks
// the samples only.
int first_blocked_piece(const std::vector<Eigen::Vector3d>& points, const CollisionChecker& checker,
                        double radius, double spacing, size_t from = 0);

}  // namespace gust::frontend
