// Options of the kinodynamic search (KinodynamicAstar): one plain struct with the
// documented defaults of REFERENCE.md §Front-end, loaded from the frontend YAML (node
// `search`) by SearchOptions::load. Units SI, world frame z up.
//
// Limits, and what they bound (see kinodynamic_astar.hpp for the model):
//  - max_acc bounds the INPUT acceleration r per axis, |r_i| <= max_acc, not the total
//    r + b. The vehicle's thrust has to produce r while the nominal force b acts on it
//    anyway, so r is what the NMPC (thrust / attitude limits) must achieve; the motion is
//    r + b and may exceed max_acc downwind. Bounding r + b instead would forbid drifting
//    with a strong force (|b| > max_acc would leave no feasible primitive at all) and
//    would let the search plan inputs beyond the thrust's reach upwind (|r| up to
//    max_acc + |b|). Gravity compensation is not part of r.
//  - max_vel bounds the velocity per axis, |v_i| <= max_vel (the NMPC's box bound of
//    REFERENCE.md, "|v| <= 2 m/s per axis").
#pragma once

#include <string>
#include <vector>

namespace gust {
class ConfigNode;
}

namespace gust::frontend {

struct SearchOptions {
  // m/s^2, input acceleration levels per axis; the primitives are their cartesian product
  // (5^3 = 125). Each |level| <= max_acc, at least 2 distinct. Key `input_levels`.
  std::vector<double> input_levels{-3.0, -1.5, 0.0, 1.5, 3.0};
  // Per axis, the interior level nearest to -b_i is replaced by -b_i (when |b_i| <=
  // max_acc), so one primitive per axis cancels the force exactly: with b = 2 m/s^2 and
  // the default levels no primitive could otherwise hold a velocity, and the path zigzags.
  // The extreme levels are kept (full authority against and with the force). Key
  // `force_balance_level`.
  bool force_balance_level = true;
  double tau = 0.5;  // s, duration of a primitive; key `tau`, in (0, 5]
  // The first expansion applies the start's current input (a_start - b, clipped to
  // max_acc) for tau * k / init_durations, k = 1..init_durations, so the path starts
  // continuous in acceleration. Key `init_durations`, in [1, 64].
  int init_durations = 8;
  double max_vel = 2.0;  // m/s per axis; key `max_vel`, in (0, 20]
  double max_acc = 3.0;  // m/s^2 per axis of the input r; key `max_acc`, in (0, 30]
  double time_weight = 10.0;      // rho, cost per second of flight; key `time_weight`, > 0
  double heuristic_weight = 5.0;  // lambda, f = g + lambda h; key `heuristic_weight`, >= 1
  // m, beyond this distance from the start a goal is "far": the search stops at the first
  // node popped beyond it and returns a partial path. Key `horizon`, > 0.
  double horizon = 7.5;
  // m, node hashing voxel; key `position_resolution`, in [0.01, 2].
  double position_resolution = 0.1;
  // m/s, velocity bin of the node hash (0: position only, Fast-Planner style). Nonzero
  // must be >= max_vel / 15 (5 bits per axis). Position only is the default: on the
  // forest bench 1 m/s bins expanded ~3x more nodes at p95 for no gain in success.
  // Key `velocity_resolution`.
  double velocity_resolution = 0.0;
  // Collision checks per primitive of duration tau (the shot is checked at the same time
  // step tau / collision_substeps). Key `collision_substeps`, in [1, 200].
  int collision_substeps = 15;
  // m, the body's radius: every checked point must be this far from obstacles. Default:
  // the released sim vehicle's 0.27 m, rounded up. The component raises it per map to
  // search_check_radius() (clearance.hpp) when the corridor's radius needs more (never with
  // the shipped values). Between checks the path keeps at least
  // inflation_radius - sqrt(3) max_vel tau / (2 collision_substeps) (0.242 m by default:
  // half the longest step between two checked points). Key `inflation_radius`, in [0, 5].
  double inflation_radius = 0.3;
  // m, the analytic shot to the goal is tried from expanded nodes this close to the goal.
  // Key `shot_distance`, > 0.
  double shot_distance = 3.0;
  // m, an occupied goal is replaced by the nearest free point within this distance
  // (lattice of position_resolution) on the vehicle's side of the obstacle (the half-space
  // facing the start); none there: kGoalInCollision. 0 disables. Key `goal_search_radius`,
  // in [0, 3].
  double goal_search_radius = 1.0;
  // m/s, below this horizontal speed the sampled yaw holds the previous one. Key
  // `yaw_min_speed`, >= 0.
  double yaw_min_speed = 0.2;
  // After this many expansions without reaching the goal, the heuristic adds the detour
  // that obstacles force: a breadth-first search from the goal over the checker's
  // GuideGrid (when it has one; 6-connected, up to 1.25x the start's distance + 8 cells)
  // gives each cell its path length around obstacles, and guide_weight x (that length -
  // the grid's straight-line length) x time_weight / max_vel is added to h (the open list
  // is re-keyed once). Easy searches never pay for it; hard ones (the goal behind a
  // cluster of obstacles) stop filling the pocket in front of it (on the forest bench it
  // halved the p95 of expanded nodes). Cells the breadth-first search did not reach are
  // tried last. 0 disables. Key `guide_after_expansions`, >= 0.
  int guide_after_expansions = 100;
  // Weight of the detour term (1 = the time a detour costs at max_vel). Key
  // `guide_weight`, > 0.
  double guide_weight = 4.0;
  double time_budget_ms = 50.0;  // wall time cap of one search; key `time_budget_ms`, > 0
  int max_expansions = 20000;    // cap on expanded nodes; key `max_expansions`, >= 1

  // Empty when valid, else the first offending field: "tau = -1: must be in (0, 5] s".
  std::string validate() const;

  // Reads the keys above from `node` (all optional, defaults as above); throws
  // gust::ConfigError naming the file, key, value and rule on a bad value.
  static SearchOptions load(const ConfigNode& node);
};

}  // namespace gust::frontend
