// Kinodynamic hybrid-state A* with the nominal external force (REFERENCE.md §Front-end).
//
// Model (world frame, z up, SI): state (p, v); a primitive applies a constant INPUT
// acceleration r for a duration tau while the nominal force b (mass-normalised, m/s^2,
// constant over the search) acts as well:
//   p+ = p + v tau + 1/2 (r + b) tau^2,   v+ = v + (r + b) tau.
// r is what the thrust must produce on top of gravity compensation; |r_i| <= max_acc per
// axis (the NMPC can achieve r, not r + b), |v_i| <= max_vel per axis (see
// search_options.hpp). Edge cost: integral ||r||^2 dt + rho tau = (||r||^2 + rho) tau, so
// holding a course against the force costs ||b||^2 per second and drifting with it is
// free: the force is part of the cost through the effort it demands.
//
// Search: f = g + heuristic_weight * h, h the closed-form minimum of the same cost for the
// unconstrained double integrator under b (double_integrator.hpp). Nodes are hashed on
// position_resolution voxels and velocity_resolution bins; a child in its parent's cell,
// or in a closed cell, or no cheaper than the open node of its cell, is dropped before its
// collision check. Every primitive is checked at collision_substeps points per tau (its
// velocity is linear in time, so checking the end velocity is exact), lazily: a child's
// end point when it is generated, the rest when it is popped (most children are never
// expanded); one found in collision then frees its cell for other parents. Only checked
// primitives are expanded, so the path is checked at every sub-step.
//
// Termination:
//  - from each expanded node within shot_distance of the goal, an analytic shot (the
//    cost-optimal cubic to the goal position and velocity, force included: its input is
//    p'' - b) is tried; it is accepted when that input respects max_acc, its velocity
//    max_vel (both checked exactly on the polynomial) and it is collision-free at the
//    substep spacing. The path then ends exactly at the goal;
//  - the horizon is `horizon`, clipped to the checker's known region (the map window,
//    shrunk by inflation_radius + position_resolution) along the start-goal ray, but not
//    below min(horizon, 1 m). A goal beyond it is "far": the first node popped at least
//    that far from the start and closer to the goal than the start ends the search with
//    a partial path (usable, flagged kPartial);
//  - failures: start in collision, goal in collision with no free point on the vehicle's
//    side within goal_search_radius (an occupied goal is otherwise replaced by the nearest
//    free lattice point in the half-space facing the start, (q - goal) . (start - goal) > 0,
//    and reported: never by a point behind the obstacle), open list exhausted (no path),
//    time budget or max expansions.
// Clearance: every primitive is checked at points at most search_step_bound() apart
// (clearance.hpp), also from a start faster than max_vel (such primitives get more
// sub-steps), so the front-end's radius rule against the corridor holds.
// Geofence: the component searches through a FencedChecker (geofence.hpp): nothing outside
// the fence is free, and the horizon is clipped to it.
//    Failures return an empty path and say why in the summary; nothing throws.
// The first expansion applies the start's current input a_start - b for init_durations
// fractions of tau (so an acceleration-continuous start is available) and the regular
// primitives too (continuing alone can drift a vehicle under a strong force into a
// state it cannot escape); the cost picks among them.
//
// Not thread-safe: an instance owns reusable scratch (node pool, hash table, heap) so a
// search allocates nothing once warm. Use one instance per thread.
#pragma once

#include <Eigen/Core>
#include <array>
#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

#include "gust/core/time.hpp"
#include "gust/frontend/collision_checker.hpp"
#include "gust/frontend/search_options.hpp"
#include "gust/frontend/search_result.hpp"

namespace gust::frontend {

struct SearchProblem {
  Eigen::Vector3d start_p = Eigen::Vector3d::Zero();  // m, world
  Eigen::Vector3d start_v = Eigen::Vector3d::Zero();  // m/s, world
  // m/s^2, world, the current TOTAL acceleration (input + force), excluding gravity.
  Eigen::Vector3d start_a = Eigen::Vector3d::Zero();
  double start_yaw = 0.0;                                // rad, held until the path has a heading
  Eigen::Vector3d goal_p = Eigen::Vector3d::Zero();     // m, world
  Eigen::Vector3d goal_v = Eigen::Vector3d::Zero();     // m/s, |goal_v_i| <= max_vel
  Eigen::Vector3d nominal_force = Eigen::Vector3d::Zero();  // b, m/s^2, world, mass-normalised
  TimeNs start_time = 0;  // ns, bus time of the start state (stamps the path)
};

enum class SearchStatus : uint8_t {
  kSuccess = 0,         // path to the goal (or its free substitute)
  kPartial,             // far goal: path to the horizon toward it
  kInvalidInput,        // non-finite input, or goal velocity beyond max_vel
  kStartInCollision,    // the start is not free at inflation_radius
  kGoalInCollision,     // goal occupied and no free point within goal_search_radius
  kNoPath,              // open list exhausted
  kTimeBudgetExceeded,  // time_budget_ms elapsed
  kMaxExpansions,       // max_expansions nodes expanded
};
const char* to_string(SearchStatus s);

// What one search did (Ceres-style). Timings are wall time (steady_clock): the only clock
// the search reads, for its time budget.
struct SearchSummary {
  SearchStatus status = SearchStatus::kNoPath;
  std::string message;         // one line, says why
  bool usable = false;         // kSuccess or kPartial: the result holds a path
  bool reaches_goal = false;   // kSuccess
  bool partial = false;        // kPartial
  bool goal_substituted = false;
  Eigen::Vector3d goal_used = Eigen::Vector3d::Zero();  // m, the goal searched for
  Eigen::Vector3d nominal_force = Eigen::Vector3d::Zero();  // m/s^2, b used
  bool far_goal = false;        // the goal lay beyond horizon_used
  double horizon_used = 0.0;    // m, the horizon after clipping to the known region
  int expanded_nodes = 0;
  int max_expansions = 0;      // requested cap (SearchOptions::max_expansions)
  int generated_nodes = 0;     // nodes created or improved
  int rejected_nodes = 0;      // popped, then found in collision between their end points
  bool guided = false;          // the obstacle-aware heuristic term was switched on
  int64_t collision_checks = 0;  // points checked (CollisionChecker::quick_check calls)
  double time_budget_ms = 0.0;   // requested cap
  int64_t search_time_us = 0;  // wall time of search(), steady_clock
  double path_duration = 0.0;  // s
  double cost = 0.0;           // integral ||r||^2 dt + rho T of the returned path
  std::string brief() const;   // "kSuccess: ... (expanded 120, 850 us, 6.2 s, cost 80.1)"
};

class KinodynamicAstar {
 public:
  // Throws std::invalid_argument with SearchOptions::validate()'s message when invalid.
  explicit KinodynamicAstar(const SearchOptions& options);

  // Input acceleration levels per axis used for `nominal_force` (the configured levels,
  // with the force-balance level substituted when enabled).
  std::array<std::vector<double>, 3> input_levels_for(const Eigen::Vector3d& nominal_force) const;

  // Fills *out (cleared first; empty unless usable) and returns what happened.
  SearchSummary search(const SearchProblem& problem, const CollisionChecker& checker,
                       SearchResult* out);

  const SearchOptions& options() const { return options_; }

 private:
  struct Node {
    Eigen::Vector3d p, v;
    Eigen::Vector3d input;  // r of the primitive from the parent
    double duration;        // s, of that primitive
    double g, f;
    double h_time;  // s, duration of the heuristic's connection (seeds the shot)
    uint64_t key;
    int32_t parent;
    bool closed;
    bool verified;  // the primitive from the parent was checked at every sub-step
  };
  struct HeapEntry {
    double f;
    int32_t node;
  };
  struct Primitive {
    Eigen::Vector3d input;
    double duration;
    double effort;  // ||r||^2 duration
  };

  // Hash of (position voxel, velocity bin) relative to the search origin; false when out
  // of the key's range.
  bool key_of(const Eigen::Vector3d& p, const Eigen::Vector3d& v, uint64_t* key) const;
  int32_t find(uint64_t key) const;
  void insert(uint64_t key, int32_t node);
  void grow_table();
  void reset_scratch();
  bool primitive_free(const Eigen::Vector3d& p, const Eigen::Vector3d& v,
                      const Eigen::Vector3d& a, double duration, const CollisionChecker& checker);
  // Points of one primitive or shot are checked in two passes: quick_check on each (false
  // on the first blocked point), then is_free on the points it was unsure of (unsure_).
  bool point_quick(const Eigen::Vector3d& p, const CollisionChecker& checker) {
    ++collision_checks_;
    const QuickCheck q = checker.quick_check(p, options_.inflation_radius);
    if (q == QuickCheck::kUnsure) unsure_.push_back(p);
    return q != QuickCheck::kBlocked;
  }
  bool unsure_free(const CollisionChecker& checker) const {
    for (const Eigen::Vector3d& p : unsure_)
      if (!checker.is_free(p, options_.inflation_radius)) return false;
    return true;
  }
  void build_primitives(const Eigen::Vector3d& nominal_force);
  // Horizon clipped to the checker's known region along start -> goal.
  double effective_horizon(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                           const CollisionChecker& checker) const;
  // Tries the shot from node; on success fills shot_coeffs_/shot_duration_/shot_cost_.
  bool try_shot(const Node& node, const CollisionChecker& checker);
  // Expands node with `prims`; returns how many children were created or improved.
  int expand(int32_t index, const std::vector<Primitive>& prims, const CollisionChecker& checker);
  double heuristic(const Eigen::Vector3d& p, const Eigen::Vector3d& v, double* time) const;
  // Detour cost of p on the guide (0 when off or outside the grid).
  double guide_penalty(const Eigen::Vector3d& p) const;
  // Breadth-first search from the goal over checker.guide_grid(), then re-keys the open
  // list; false (nothing changed) without a usable grid.
  bool activate_guide(const CollisionChecker& checker);
  void build_path(int32_t terminal, bool with_shot, SearchResult* out) const;

  SearchOptions options_;
  std::vector<Primitive> primitives_;
  std::vector<Eigen::Vector3d> goal_offsets_;  // lattice offsets sorted by length

  // Per-search state.
  Eigen::Vector3d origin_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
  double inv_pos_res_ = 10.0;
  double inv_vel_res_ = 0.0;
  Eigen::Matrix<double, 3, 4> shot_coeffs_ = Eigen::Matrix<double, 3, 4>::Zero();
  double shot_duration_ = 0.0;
  double shot_cost_ = 0.0;
  int64_t collision_checks_ = 0;

  // Scratch reused across searches.
  std::vector<Node> nodes_;
  std::vector<HeapEntry> heap_;
  std::vector<uint64_t> table_keys_;
  std::vector<int32_t> table_nodes_;
  std::vector<uint32_t> table_gen_;  // slot used iff == generation_ (O(1) clear)
  uint32_t generation_ = 0;
  size_t table_size_ = 0;
  std::vector<Primitive> init_primitives_;
  std::vector<Eigen::Vector3d> unsure_;
  // Guide (per search).
  const GuideGrid* guide_ = nullptr;  // non-null while the guide term is on
  std::array<int, 3> guide_goal_{0, 0, 0};
  double guide_scale_ = 0.0;          // cost per metre of detour
  std::vector<uint16_t> guide_steps_;  // cells from the goal cell, kGuideUnreached if none
  std::vector<int32_t> guide_queue_;
  static constexpr uint16_t kGuideUnreached = 0xFFFF;
};

}  // namespace gust::frontend
