// Maximum-volume inscribed ellipsoid of a bounded polytope {p : A p <= b}.
//
// E = {L u + d : |u| <= 1} with L lower triangular (positive diagonal) lies in the polytope
// iff |L^T a_i| + a_i . d <= b_i for every row: convex in (L, d). The solver minimises
// -log det L = -sum log L_jj under those second-order-cone constraints with a log-barrier
// interior-point method: damped Newton steps on t * (-log det L) - sum log s_i over the 9
// unknowns (d and the 6 entries of L), t raised by `barrier_growth` per outer round until
// the duality gap bound (m + lambda^2) / t is below `tolerance` (log-det units, i.e.
// relative volume; m / t is the exact gap at a central point, the dual point being
// 1 / (t s_i)). Starting point: any ellipsoid strictly inside. About 10 Newton steps of
// O(81 m) each for a 1 % gap.
#pragma once

#include <string>

#include "gust/corridor/polytope.hpp"

namespace gust::corridor {

struct MvieOptions {
  double tolerance = 1e-3;     // bound on log det L* - log det L (0.001 = 0.1 % volume)
  double barrier_growth = 20;          // t multiplier per outer round
  int max_newton_steps = 120;          // over all rounds
  double initial_barrier_weight = 1.0;  // t0 / m
  // Newton decrement lambda^2 / 2 that ends centring in the rounds before the last (a
  // long-step method: rough centring there costs nothing in the result); the last round
  // centres to 1e-3.
  double centring_tolerance = 0.5;
};

enum class MvieTermination {
  kConverged,       // gap below tolerance
  kStepLimit,       // max_newton_steps reached; the ellipsoid is inside but not optimal
  kInfeasibleStart  // the start is not strictly inside (or the input is not finite)
};
const char* to_string(MvieTermination t);

struct MvieSummary {
  MvieTermination termination = MvieTermination::kInfeasibleStart;
  bool usable = false;  // the output ellipsoid lies strictly inside the polytope
  int newton_steps = 0;
  int outer_rounds = 0;
  double gap_bound = 0.0;  // log-det units, certified when converged
  double log_det = 0.0;    // of the output
};

// `start`: strictly inside (every b_i - support_i > 0, diagonal of shape > 0). On success
// *out is inside the polytope; on kInfeasibleStart *out = start. Never throws.
MvieSummary solve_mvie(const HalfspaceNormals& normals, const Eigen::VectorXd& offsets,
                       const Ellipsoid& start, const MvieOptions& options, Ellipsoid* out);

}  // namespace gust::corridor
