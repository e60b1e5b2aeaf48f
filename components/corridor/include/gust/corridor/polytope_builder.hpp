// One large obstacle-free convex polytope around a seed segment (FIRI-style separation).
//
//   1. Local box B = AABB(seed) grown by box_half_extent; obstacle points are cropped to B
//      (through a PointGrid or a linear scan). The polytope's box faces are B shrunk by the
//      inflation radius r, so a point outside B is at least r from the polytope.
//   2. Seed clearance c = distance from the seed to the nearest cropped point. c < r + 1 mm
//      is a seed in collision: no polytope (kSeedInCollision, the message names the point).
//      Seed margin m = min(seed_margin, (c - r) / 2): every halfspace keeps both seed ends,
//      hence the whole segment, at least m inside.
//   3. Start ellipsoid E0 around the seed (options.initial_ellipsoid).
//   4. Round k: separation in the metric of E_{k-1}: take the remaining point p nearest in
//      that metric; the halfspace through p whose plane is farthest from E's centre in the
//      metric while both seed ends stay on the inner side (a 2-variable min-norm problem,
//      see polytope_builder.cpp), shifted by r towards the seed (a . x <= a . p - r, |a| = 1)
//      so that p's ball of radius r is outside; if the shift would cost the seed margin the
//      normal is blended towards the seed-to-point direction, which always keeps it. Drop
//      every point whose r-ball that halfspace excludes; repeat until none remain.
//      E_k (options.metric):
//       kInertia (default): every round's polytope is reduced exactly (step 5) and measured;
//         E_k is the inertia ellipsoid of the largest polytope so far with its semi-axes
//         raised to the current inertia power. A round growing the volume by less than
//         convergence_tolerance moves to the next power; one such stall per power in a row
//         ends the loop (kConverged). The result is the largest round's polytope: any
//         number of rounds is safe and never loses volume.
//       kMvie (classic FIRI): E_k is the MVIE of (box faces + the round's halfspaces); stop
//         after max_iterations rounds or when vol(E_k) grows by less than
//         convergence_tolerance; the last round's polytope is the result.
//      Either way every candidate polytope comes from the same separation, so the seed
//      margin and the obstacle clearance hold exactly for the result.
//   5. Redundant halfspaces (not a facet) are removed exactly (ConvexPolyhedron). If more
//      than max_halfspaces remain, the whole build is redone with the box shrunk by 0.75
//      (fewer points, fewer halfspaces) up to 3 times; if still above, the polytope is kept
//      (safety over the cap) and summary.cap_exceeded is set.
// Degenerate inputs: no points -> the box (after MVIE rounds, the box faces only); a
// zero-length seed -> a point seed (contained with margin); duplicate / coplanar points
// need nothing special (a duplicate is excluded by its twin's halfspace); non-finite
// points are ignored; a non-finite seed -> kInvalidInput.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "gust/corridor/convex_polyhedron.hpp"
#include "gust/corridor/mvie.hpp"
#include "gust/corridor/point_grid.hpp"
#include "gust/corridor/polytope.hpp"
#include "gust/corridor/polytope_options.hpp"

namespace gust::corridor {

enum class PolytopeTermination {
  kConverged,        // ellipsoid volume growth below convergence_tolerance
  kIterationLimit,   // max_iterations rounds done
  kSeedInCollision,  // an (inflated) obstacle point on or too near the seed: no polytope
  kInvalidInput      // non-finite seed
};
const char* to_string(PolytopeTermination t);

struct PolytopeSummary {
  PolytopeTermination termination = PolytopeTermination::kInvalidInput;
  std::string message;
  bool usable = false;  // *out is a valid polytope containing the seed, free of obstacles
  int iterations_requested = 0;
  int iterations_used = 0;  // separation rounds done (last attempt)
  int best_round = 0;       // the round whose polytope is the result
  int metric_switches = 0;  // kInertia: rounds that moved on to the next inertia power
  int mvie_solves = 0;
  int mvie_newton_steps = 0;
  size_t points_in_box = 0;          // cropped points of the last attempt
  int halfspaces_separating = 0;     // before redundancy removal, box faces included
  int halfspaces = 0;                // in the result
  int halfspaces_blended = 0;        // result's round: normals turned towards the seed for its margin
  int box_shrinks = 0;               // rebuilds with a smaller box to meet max_halfspaces
  bool cap_exceeded = false;         // more than max_halfspaces were needed for safety
  bool final_is_mvie = false;        // Polytope::ellipsoid is the MVIE of the result
  double seed_clearance = 0.0;       // m, seed to nearest cropped point (inf if none)
  double seed_margin = 0.0;          // m, margin every halfspace keeps from the seed
  double volume_m3 = 0.0;            // of the result
  double ellipsoid_volume_m3 = 0.0;  // of the result's inscribed ellipsoid
  double crop_us = 0.0, separation_us = 0.0, mvie_us = 0.0, reduce_us = 0.0, total_us = 0.0;
};

// Holds scratch buffers: one builder per thread.
class PolytopeBuilder {
 public:
  // Throws std::invalid_argument with options.validate()'s message on bad options.
  explicit PolytopeBuilder(const PolytopeOptions& options);

  // Points from the grid inside the local box. Returns summary.usable.
  bool build(const PointGrid& grid, const Eigen::Vector3d& seed_start, const Eigen::Vector3d& seed_end,
             Polytope* out, PolytopeSummary* summary);
  // Same from a raw cloud (cropped by a linear scan; a pre-cropped cloud costs nothing more).
  bool build(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& seed_start,
             const Eigen::Vector3d& seed_end, Polytope* out, PolytopeSummary* summary);

  const PolytopeOptions& options() const { return options_; }

 private:
  template <class Crop>
  bool build_impl(const Crop& crop, const Eigen::Vector3d& s, const Eigen::Vector3d& e, Polytope* out,
                  PolytopeSummary* summary);
  bool attempt(const Eigen::Vector3d& s, const Eigen::Vector3d& e, const Eigen::Vector3d& lo,
               const Eigen::Vector3d& hi, Polytope* out, PolytopeSummary* summary);
  // Fills normals_/offsets_; returns how many normals were blended for the seed margin.
  int separate(const Ellipsoid& metric, const Eigen::Vector3d& s, const Eigen::Vector3d& e,
               double margin);
  // separate() then A_, b_ = its halfspaces and the 6 box faces (first or last). Returns
  // the blended count.
  int separation_round(const Ellipsoid& metric, const Eigen::Vector3d& s, const Eigen::Vector3d& e,
                       double margin, bool box_first, PolytopeSummary* summary);
  void store_facets(const ConvexPolyhedron& poly, Polytope* out) const;
  // The rounds for options_.metric; `start` is E0, c the seed midpoint, bound the half edge
  // of the cube the reduction starts from. Fill out (volume, facets, an ellipsoid).
  bool mvie_rounds(const Eigen::Vector3d& s, const Eigen::Vector3d& e, double margin, const Eigen::Vector3d& c,
                   double bound, Ellipsoid start, Polytope* out, PolytopeSummary* summary);
  bool inertia_rounds(const Eigen::Vector3d& s, const Eigen::Vector3d& e, double margin, const Eigen::Vector3d& c,
                      double bound, Ellipsoid start, Polytope* out, PolytopeSummary* summary);

  PolytopeOptions options_;
  MvieOptions mvie_options_;
  // Scratch reused across builds (no allocation in steady state).
  std::vector<Eigen::Vector3d> box_points_;
  std::vector<double> rx_, ry_, rz_;  // separate(): the points not yet excluded
  std::vector<double> metric_dist_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<double> offsets_;
  HalfspaceNormals box_normals_;
  Eigen::VectorXd box_offsets_;
  HalfspaceNormals A_;  // the current round's halfspaces and box faces
  Eigen::VectorXd b_;
};

}  // namespace gust::corridor
