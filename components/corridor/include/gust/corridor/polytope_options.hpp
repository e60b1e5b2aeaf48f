// Options of PolytopeBuilder and CorridorBuilder: plain structs with documented defaults,
// loaded from the corridor YAML (config/corridor.yaml) through gust::ConfigNode.
//
//   polytope:                       # PolytopeOptions::load(root.child("polytope"))
//     box_half_extent: [2, 2, 1]    # m
//     inflation_radius: 0.12        # m
//     max_halfspaces: 30
//     metric: inertia               # or "mvie" (classic FIRI)
//     inertia_powers: [0.75, 0.5, 1.0]
//     max_iterations: 16
//     convergence_tolerance: 0.01
//     seed_margin: 0.02             # m
//     mvie_tolerance: 0.01
//     initial_ellipsoid: thin       # or "clearance"
//     final_mvie: false
//   seed_length: 1.0                # CorridorOptions::load(root)
//   reuse_margin: 0.1
//   chord_tolerance: 0.05
//   max_polytopes: 200
//   grid_cell: 0.5
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace gust {
class ConfigNode;
}

namespace gust::corridor {

// Metric of the first separation round.
//  kClearance: the largest ellipsoid of revolution around the seed segment that keeps the
//    inflation radius from every point (semi-axes L/2 + rho, rho, rho with rho = 0.9 x
//    (clearance - radius)). A good first ellipsoid saves MVIE iterations.
//  kThin: a thin ellipsoid along the seed (rho = min(0.05 m, half the free clearance)), the
//    classic FIRI start; used by the 4-iteration reference run, and the default: with the
//    inertia metric it costs ~10 % more rounds than kClearance but its worst input is far
//    better (bench: worst volume ratio to FIRI-4 0.997 against 0.977).
enum class InitialEllipsoid { kClearance, kThin };

// The ellipsoid whose metric steers each separation round after the first.
//  kInertia: the inertia ellipsoid (centroid; semi-axes sqrt(5 x covariance)) of the
//    largest polytope found so far, its semi-axes raised to the current power of
//    inertia_powers. A round costs one separation and one exact reduction, no MVIE solve;
//    every round's polytope is measured and the largest is the result, so more rounds never
//    lose volume. The inertia ellipsoid follows the polytope's extent (the MVIE is pinned by
//    its narrowest part), and a power < 1 rounds it, which places the halfspaces of far
//    points less obliquely; cycling the power on a stall leaves a poor fixed point.
//  kMvie: classic FIRI, the maximum-volume inscribed ellipsoid of the last polytope.
enum class SeparationMetric { kInertia, kMvie };

struct PolytopeOptions {
  // m, half extents (x, y, z, world axes) of the local box: obstacle points are cropped to
  // AABB(seed) grown by this, and the polytope lies inside that box shrunk by
  // inflation_radius (so the vehicle body stays where obstacles were looked at).
  // Key `box_half_extent`, each in [inflation_radius + 0.05, 50].
  Eigen::Vector3d box_half_extent{2.0, 2.0, 1.0};
  // m: every obstacle point keeps at least this Euclidean distance from the polytope. The
  // NMPC keeps the body ellipsoid grown by the disturbance's reachable set inside the
  // polytope, so this is NOT the body radius (counting the body here too left no room in
  // 1 m forest gaps): it covers what obstacle points miss of the obstacles, half a voxel's
  // diagonal (0.087 m at 0.1 m) plus 3 sigma of the depth noise (0.03 m), rounded up.
  // Key `inflation_radius`, in [0, 5].
  double inflation_radius = 0.12;
  // Cap on halfspaces of the result, local-box faces included. Key `max_halfspaces`,
  // in [6, 200]. Exceeded only when safety needs it (summary.cap_exceeded).
  int max_halfspaces = 30;
  // Key `metric`: "inertia" | "mvie".
  SeparationMetric metric = SeparationMetric::kInertia;
  // kInertia: powers applied in turn to the inertia ellipsoid's semi-axes; the next one is
  // taken when a round does not grow the volume. Key `inertia_powers`, 1 to 8 values, each
  // in [0, 2].
  std::vector<double> inertia_powers{0.75, 0.5, 1.0};
  // Separation rounds (kMvie: each but the last followed by an MVIE). Key
  // `max_iterations`, in [1, 50].
  int max_iterations = 16;
  // kMvie: stop when the MVIE volume grows by less than this fraction. kInertia: a round
  // that grows the polytope volume by less than this fraction is a stall; stop after one
  // stall per power in a row. Key `convergence_tolerance`, in [0, 1).
  double convergence_tolerance = 0.01;
  // m, every halfspace keeps the seed segment at least min(seed_margin, half the free
  // clearance) inside. Key `seed_margin`, in [0.001, 1] (> 0: the MVIE needs an interior).
  double seed_margin = 0.02;
  // Optimality gap of the MVIE in log-det units (0.01 = 1 % volume; the ellipsoid only
  // steers the next separation, so a tight gap buys no polytope volume). Key
  // `mvie_tolerance`, in [1e-6, 0.1].
  double mvie_tolerance = 1e-2;
  // Key `initial_ellipsoid`: "clearance" | "thin".
  InitialEllipsoid initial_ellipsoid = InitialEllipsoid::kThin;
  // true: solve the MVIE of the final polytope for Polytope::ellipsoid even when the
  // iteration limit stopped the loop (else the last ellipsoid is shrunk to fit: exactly
  // inscribed, not maximal). Key `final_mvie`.
  bool final_mvie = false;

  // Empty when valid, else "field = value: rule" for the first bad field.
  std::string validate() const;
  // Reads the keys above (all optional); throws gust::ConfigError naming the file, key,
  // value and rule on a bad value or a failed validate().
  static PolytopeOptions load(const ConfigNode& node);
  // The reference configuration the bench and tests compare with: classic FIRI (kMvie),
  // `iterations` rounds, thin start, no early stop, tight MVIE, final MVIE solved.
  static PolytopeOptions firi_reference(int iterations = 4);
};

struct CorridorOptions {
  PolytopeOptions polytope;  // child node `polytope`
  // m, longest path length one seed segment covers. Key `seed_length`, in [0.05, 10].
  double seed_length = 1.0;
  // m, a path sample stays on the current polytope while it is at least this far inside
  // every halfspace (capped at half the slack of the polytope's start point); the next
  // polytope starts there, so consecutive polytopes share a ball of about this radius.
  // Key `reuse_margin`, in [0.01, 2].
  double reuse_margin = 0.1;
  // m, samples between the seed's ends may deviate this much from the chord. Key
  // `chord_tolerance`, in [0, 1].
  double chord_tolerance = 0.05;
  // Safety bound on the polytope count of one corridor. Key `max_polytopes`, in [1, 10000].
  int max_polytopes = 200;
  // m, cell of the PointGrid built once per corridor. Key `grid_cell`, in [0.05, 10].
  double grid_cell = 0.5;

  std::string validate() const;  // includes polytope.validate(), prefixed "polytope."
  static CorridorOptions load(const ConfigNode& node);
};

}  // namespace gust::corridor
