// Covers a sampled reference path with consecutive, overlapping polytopes.
//
// The path is the polyline through the samples, parameterised by arc length u. From the
// current start u0 (0 first):
//   1. seed end u1 = u0 + seed_length (clamped to the path end), moved back to the previous
//      sample while a sample between them is farther than chord_tolerance from the chord;
//      a seed in collision is halved (up to 6 times) before the corridor fails.
//   2. polytope P_k around the chord [path(u0), path(u1)] (PolytopeBuilder).
//   3. u2 = the farthest u such that the path from u0 to u stays inside P_k with slack
//      >= m_k = min(reuse_margin, slack of path(u0) / 2) (exact: slack is linear along each
//      piece). Samples with u in (previous u2, u2] go to P_k.
//   4. the next seed starts at path(u2), which is inside P_k with slack m_k, so P_k and
//      P_{k+1} share the ball of radius min(m_k, seed margin of P_{k+1}) around path(u2).
//      Since slack is 1-Lipschitz in u, u2 - u0 >= slack(path(u0)) - m_k >= seed margin / 2.
// Every sample is thus inside its polytope (with the slack above), and the polytopes are
// ordered along the path.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gust/corridor/point_grid.hpp"
#include "gust/corridor/polytope.hpp"
#include "gust/corridor/polytope_builder.hpp"
#include "gust/corridor/polytope_options.hpp"

namespace gust::corridor {

struct Corridor {
  std::vector<Polytope> polytopes;        // consecutive ones overlap
  std::vector<uint32_t> sample_polytope;  // per path sample: index into polytopes
};

enum class CorridorTermination {
  kSuccess,
  kSeedInCollision,  // the path passes too close to an (inflated) obstacle
  kPolytopeLimit,    // more than max_polytopes needed
  kPolytopeFailed,   // a polytope could not be built (numerical failure)
  kInvalidInput      // no samples, or a non-finite sample
};
const char* to_string(CorridorTermination t);

struct CorridorSummary {
  CorridorTermination termination = CorridorTermination::kInvalidInput;
  std::string message;
  bool usable = false;
  int polytopes = 0;
  size_t samples = 0;
  int failed_sample = -1;            // sample nearest the failure point, -1 if none
  int seed_retries = 0;              // seeds halved because they were in collision
  int cap_exceeded = 0;              // polytopes above max_halfspaces
  double path_length_m = 0.0;
  double total_us = 0.0;
  double polytope_us_max = 0.0;
  std::vector<PolytopeSummary> polytope_summaries;  // one per polytope built
};

// The region whose obstacle points can shape a corridor of `samples`: AABB(samples) grown
// by box_half_extent (every local box lies inside). Query the map with it, e.g.
// OccupancyView::occupied_centers_in_box(*lo, *hi). False for no / non-finite samples.
bool obstacle_region(const std::vector<Eigen::Vector3d>& samples, const PolytopeOptions& options,
                     Eigen::Vector3d* lo, Eigen::Vector3d* hi);

// First polytope (index) that some point comes closer to than `radius` - 1e-9 m (exact:
// one halfspace with a.p - b >= radius clears a point, otherwise the distance to the
// polyhedron decides), or -1 when all points keep clear. Used to decide whether a new
// map invalidates the current corridor. Non-finite points are ignored.
int first_blocked_polytope(const Corridor& corridor, const std::vector<Eigen::Vector3d>& points,
                           double radius);

// Holds a PolytopeBuilder (scratch buffers): one builder per thread.
class CorridorBuilder {
 public:
  // Throws std::invalid_argument with options.validate()'s message on bad options.
  explicit CorridorBuilder(const CorridorOptions& options);

  bool build(const std::vector<Eigen::Vector3d>& samples, const PointGrid& grid, Corridor* out,
             CorridorSummary* summary);
  // Builds a PointGrid of cell grid_cell over `cloud` first.
  bool build(const std::vector<Eigen::Vector3d>& samples, const std::vector<Eigen::Vector3d>& cloud,
             Corridor* out, CorridorSummary* summary);

  const CorridorOptions& options() const { return options_; }

 private:
  CorridorOptions options_;
  PolytopeBuilder polytope_builder_;
};

}  // namespace gust::corridor
