// The force-resilient NMPC: multiple-shooting SQP with real-time iteration.
//
// Each control cycle (solve_rti): shift the last solution by one stage (warm start),
// put the measured state at stage 0, linearise the RK4 model along the guess, propagate
// the FRS safe ellipsoids along it (LQR gains on that linearisation), tighten every
// stage's corridor halfspaces by ||Q_k^{1/2} a||, and take one full Gauss-Newton SQP step
// by solving one structured QP (OcpQpSolver: interior point + Riccati). The cost is
// linear least squares, so its Gauss-Newton Hessian is exact; the dynamics' curvature
// is left out. The input-rate cost needs u_{k-1}: the QP state is [x; u_prev] (13).
//
// solve_converged() freezes the ellipsoids at the guess and iterates SQP steps to
// NmpcConfig::sqp_tolerance: the same NLP an outside solver (IPOPT in the tests) sees.
//
// Inputs, units: x0 the measured state [p, v, roll, pitch, yaw]; last_input the input
// applied during the previous cycle (u_{-1} of the rate cost); nominal_force b_ext
// (m/s^2, world); reference p, v, yaw per stage (yaw is unwrapped along the horizon
// from the measured yaw) and acceleration (the feed-forward); per stage up to
// kMaxHalfspaces halfspaces a.p <= b (a need not be unit length). Stage 0 is the measured
// state: its halfspaces are ignored.
#pragma once

#include <array>
#include <memory>

#include "gust/nmpc/frs.hpp"
#include "gust/nmpc/model.hpp"
#include "gust/nmpc/nmpc_config.hpp"
#include "gust/nmpc/ocp_qp.hpp"

namespace gust::nmpc {

inline constexpr int kMaxHalfspaces = 32;
// m: the tightened polytope keeps the interior point that sets a stage's tube share this
// far inside every face (NmpcSolver::tighten).
inline constexpr double kTubeShareMargin = 0.01;
// Subgradient steps (5 cm, shrinking by 15 % each) that move that point away from the
// face that limits it.
inline constexpr int kTubeShareIterations = 30;
inline constexpr int kQpNx = kNx + kNu;  // QP state: [x; u_prev]
using NmpcQp = OcpQp<kQpNx, kNu, kMaxHalfspaces, kN>;
using NmpcQpSolution = OcpQpSolution<kQpNx, kNu, kMaxHalfspaces, kN>;
using NmpcQpSolver = OcpQpSolver<kQpNx, kNu, kMaxHalfspaces, kN>;

struct Halfspace {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX();  // a (world)
  double offset = 0;                                  // b, m: a.p <= b
};

struct StagePolytope {
  std::array<Halfspace, kMaxHalfspaces> halfspaces;
  int count = 0;  // 0 = unconstrained stage
};

struct ReferenceStage {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  // m/s^2, world: total (input + nominal force), excluding gravity, as PathSample's; the
  // feed-forward of NmpcConfig::feed_forward.
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();
  double yaw = 0;                                      // rad
};

struct NmpcProblem {
  State x0 = State::Zero();
  Input last_input = Input::Zero();  // u_{-1}; thrust 0 means "hover thrust"
  Eigen::Vector3d nominal_force = Eigen::Vector3d::Zero();
  // m/s^2 per world axis, >= 0: the FRS disturbance box |w_i| <= bound_i of this solve;
  // negative on any axis: frs.disturbance_bound on every axis (the configured constant).
  Eigen::Vector3d disturbance_bound = Eigen::Vector3d::Constant(-1.0);
  std::array<ReferenceStage, kN + 1> reference;
  std::array<StagePolytope, kN + 1> corridor;
  bool path_end_in_horizon = false;  // near the goal: near_goal weights + terminal velocity
};

struct NmpcPrediction {
  std::array<State, kN + 1> x;
  std::array<Input, kN> u;
  std::array<Mat3, kN + 1> safe_ellipsoid;  // Q_k, m^2 ({p : (p - p_k)' Q_k^-1 (p - p_k) <= 1})
  std::array<double, kN + 1> violation;     // m, worst tightened halfspace violation per stage
};

enum class NmpcTermination {
  kRtiStep,         // one real-time iteration taken (solve_rti)
  kConverged,       // KKT residual below sqp_tolerance (solve_converged)
  kMaxIterations,   // solve_converged hit sqp_max_iterations
  kQpFailed,        // the QP was not solved: prediction is the shifted previous one
  kInvalidInput     // non-finite state/force/reference or a bad halfspace count
};
const char* to_string(NmpcTermination t);

struct NmpcSummary {
  NmpcTermination termination = NmpcTermination::kInvalidInput;
  const char* message = "";
  bool usable = false;  // QP solved and max_violation <= usable_violation
  int sqp_iterations = 0;
  int sqp_max_iterations = 0;
  int qp_iterations = 0;       // all QPs of this call
  int qp_iterations_last = 0;  // the last QP
  // Converged mode: SQP steps shortened by the merit line search (NmpcSolver::solve_converged),
  // and those where no tried step lowered the merit (the full step was then taken).
  int short_steps = 0, merit_failures = 0;
  QpTermination qp_termination = QpTermination::kMaxIterations;
  double kkt_residual = 0;   // NLP KKT inf-norm at the returned point (QP multipliers)
  double defect = 0;         // inf-norm of the multiple-shooting gaps at the returned point
  double max_violation = 0;  // m, worst tightened corridor violation (stages 1..N)
  // Smallest share of the reachable-set margin kept on a stage (1: the full safe ellipsoid
  // everywhere; NmpcConfig::scale_tube_to_corridor), and how many stages kept less.
  double min_tube_share = 1.0;
  int reduced_tube_stages = 0;
  double max_state_violation = 0;  // worst |v| / tilt bound violation
  double objective = 0;      // NLP objective incl. L1 penalties
  double frs_ms = 0, qp_ms = 0, rti_ms = 0, total_ms = 0;  // rti_ms: linearise + QP + update
  // Thread CPU time of the whole call (unlike the wall times above, robust to preemption
  // on a shared machine).
  double cpu_ms = 0;
};

class NmpcSolver {
 public:
  // Throws std::invalid_argument when config.validate() fails.
  explicit NmpcSolver(const NmpcConfig& config);
  ~NmpcSolver();
  NmpcSolver(const NmpcSolver&) = delete;
  NmpcSolver& operator=(const NmpcSolver&) = delete;

  // One control cycle. No heap allocation.
  NmpcSummary solve_rti(const NmpcProblem& problem, NmpcPrediction* prediction);
  // SQP to convergence from the same warm start (ellipsoids frozen at the guess).
  NmpcSummary solve_converged(const NmpcProblem& problem, NmpcPrediction* prediction);
  // Forget the warm start (next call starts from hover at the measured state).
  void reset();

  const NmpcConfig& config() const { return config_; }
  // The last QP solved and its solution (for dumps and outside solvers): the QP of the
  // step taken, not the one rebuilt after it for the KKT check.
  const NmpcQp& last_qp() const;
  const NmpcQpSolution& last_qp_solution() const;
  // The NLP of the last call, with the ellipsoid tightening frozen: per stage the
  // tightened offsets b - ||Q^{1/2} a|| and the unwrapped yaw references.
  const std::array<Eigen::Matrix<double, kMaxHalfspaces, 1>, kN + 1>& tightened_offsets() const;
  const std::array<double, kN + 1>& yaw_reference() const;
  // The input reference u_ref,k of the last call's cost (NmpcConfig::feed_forward):
  // [roll rate, pitch rate, yaw rate, thrust] that fly the reference exactly.
  const std::array<Input, kN + 1>& input_reference() const;
  // The roll / pitch references of the last call's attitude cost (rad).
  const std::array<Eigen::Vector2d, kN + 1>& attitude_reference() const;
  const SafeEllipsoids& ellipsoids() const;
  // The l1 merit of the converged SQP at the iterate: objective() (its soft constraints
  // are exact l1 penalties already) + nu * sum_k |f(x_k, u_k) - x_{k+1}|_1.
  double merit(const NmpcProblem& p, const std::array<State, kN + 1>& x, const std::array<Input, kN + 1>& u,
               double nu) const;
  // NLP objective (incl. L1 penalties at the implied slacks) of a trajectory for
  // `problem` with the frozen tightening of the last call.
  double objective(const NmpcProblem& problem, const std::array<State, kN + 1>& x,
                   const std::array<Input, kN>& u) const;

 private:
  struct Work;
  bool valid(const NmpcProblem& p) const;
  void warm_start(const NmpcProblem& p);
  void feed_forward(const NmpcProblem& p);
  void linearize(const NmpcProblem& p);
  void tighten(const NmpcProblem& p);
  void build_qp(const NmpcProblem& p, NmpcQp* qp);
  void apply_step(double alpha);
  void take_merit_step(const NmpcProblem& p, NmpcSummary* s);  // converged mode, see the .cpp
  void finish(const NmpcProblem& p, NmpcSummary* s, NmpcPrediction* out);
  const CostWeights& weights(const NmpcProblem& p) const;

  NmpcConfig config_;
  FrsPropagator frs_;
  NmpcQpSolver qp_solver_;
  std::unique_ptr<Work> w_;
};

}  // namespace gust::nmpc
