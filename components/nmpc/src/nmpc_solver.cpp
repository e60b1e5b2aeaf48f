#include "gust/nmpc/nmpc_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>

#include "gust/core/math.hpp"

namespace gust::nmpc {

namespace {
using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}
double thread_cpu_ms() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}
using VecC = Eigen::Matrix<double, kMaxHalfspaces, 1>;
}  // namespace

const char* to_string(NmpcTermination t) {
  switch (t) {
    case NmpcTermination::kRtiStep: return "rti_step";
    case NmpcTermination::kConverged: return "converged";
    case NmpcTermination::kMaxIterations: return "max_iterations";
    case NmpcTermination::kQpFailed: return "qp_failed";
    case NmpcTermination::kInvalidInput: return "invalid_input";
  }
  return "?";
}

struct NmpcSolver::Work {
  bool initialized = false;
  std::array<State, kN + 1> x;
  std::array<Input, kN + 1> u;  // u[kN] = u[kN-1] (attitude of the last stage's FRS)
  std::array<MatA, kN> a;
  std::array<MatB, kN> b;
  std::array<State, kN> f;  // RK4 image of (x_k, u_k)
  SafeEllipsoids ell;
  std::array<VecC, kN + 1> tight_b;
  std::array<double, kN + 1> tube_share;  // of the reachable-set margin kept per stage (tighten)
  std::array<double, kN + 1> yaw_ref;
  std::array<Input, kN + 1> u_ref;              // input cost origin (feed_forward)
  std::array<Eigen::Vector2d, kN + 1> att_ref;  // roll, pitch references
  Input u_hover;
  Input u_before;  // u_{-1}
  // The QP solved last (qp, with its solution sol) and the one built at the new point to
  // check the KKT residual (check); converged mode swaps them to solve the check next.
  NmpcQp qp_a, qp_b;
  NmpcQp* qp = &qp_a;
  NmpcQp* check = &qp_b;
  NmpcQpSolution sol;
  NmpcQpSolution dual;  // multipliers of the last QP with a zero primal step (KKT check)
};

NmpcSolver::NmpcSolver(const NmpcConfig& config)
    : config_(config), frs_(config.frs, config.model), qp_solver_(config.qp), w_(new Work) {
  w_->tube_share.fill(1.0);
  if (const auto bad = config.validate())
    throw std::invalid_argument("NmpcConfig: key '" + bad->key + "': " + bad->message);
}

NmpcSolver::~NmpcSolver() = default;

void NmpcSolver::reset() { w_->initialized = false; }
const NmpcQp& NmpcSolver::last_qp() const { return *w_->qp; }
const NmpcQpSolution& NmpcSolver::last_qp_solution() const { return w_->sol; }
const std::array<VecC, kN + 1>& NmpcSolver::tightened_offsets() const { return w_->tight_b; }
const std::array<double, kN + 1>& NmpcSolver::yaw_reference() const { return w_->yaw_ref; }
const std::array<Input, kN + 1>& NmpcSolver::input_reference() const { return w_->u_ref; }
const std::array<Eigen::Vector2d, kN + 1>& NmpcSolver::attitude_reference() const { return w_->att_ref; }
const SafeEllipsoids& NmpcSolver::ellipsoids() const { return w_->ell; }

const CostWeights& NmpcSolver::weights(const NmpcProblem& p) const {
  return p.path_end_in_horizon ? config_.near_goal : config_.weights;
}

bool NmpcSolver::valid(const NmpcProblem& p) const {
  if (!p.x0.allFinite() || !p.last_input.allFinite() || !p.nominal_force.allFinite()) return false;
  if (!p.disturbance_bound.allFinite()) return false;
  for (int k = 0; k <= kN; ++k) {
    const ReferenceStage& r = p.reference[k];
    if (!r.position.allFinite() || !r.velocity.allFinite() || !r.acceleration.allFinite() ||
        !std::isfinite(r.yaw))
      return false;
    const StagePolytope& c = p.corridor[k];
    if (c.count < 0 || c.count > kMaxHalfspaces) return false;
    for (int i = 0; i < c.count; ++i)
      if (!c.halfspaces[i].normal.allFinite() || !std::isfinite(c.halfspaces[i].offset))
        return false;
  }
  return true;
}

void NmpcSolver::warm_start(const NmpcProblem& p) {
  Work& w = *w_;
  w.u_hover << 0, 0, 0, hover_thrust(config_.model, p.nominal_force);
  w.u_before = p.last_input;
  if (w.u_before[kThrust] == 0.0) w.u_before[kThrust] = w.u_hover[kThrust];
  if (w.initialized) {
    // Shift by one stage; the new last stage repeats the last input.
    for (int k = 0; k < kN; ++k) {
      w.x[k] = w.x[k + 1];
      w.u[k] = w.u[k + 1];
    }
    w.u[kN - 1] = w.u[kN - 2];
    w.x[kN] = rk4_step(config_.model, w.x[kN - 1], w.u[kN - 1], p.nominal_force);
  } else {
    // Hover at the measured state, level, rolled out.
    w.x[0] = p.x0;
    for (int k = 0; k < kN; ++k) {
      w.u[k] = w.u_hover;
      w.x[k + 1] = w.x[0];
      w.x[k + 1].segment<3>(kVel).setZero();
      w.x[k + 1][kRoll] = 0;
      w.x[k + 1][kPitch] = 0;
    }
    w.initialized = true;
  }
  w.u[kN] = w.u[kN - 1];
  w.x[0] = p.x0;
  // Yaw references unwrapped along the horizon, starting next to the measured yaw.
  w.yaw_ref[0] = p.x0[kYaw] + wrap_angle(p.reference[0].yaw - p.x0[kYaw]);
  for (int k = 1; k <= kN; ++k)
    w.yaw_ref[k] = w.yaw_ref[k - 1] + wrap_angle(p.reference[k].yaw - p.reference[k - 1].yaw);
  feed_forward(p);
}

void NmpcSolver::feed_forward(const NmpcProblem& p) {
  Work& w = *w_;
  if (!config_.feed_forward) {
    w.u_ref.fill(w.u_hover);
    w.att_ref.fill(Eigen::Vector2d::Zero());
    return;
  }
  const ModelParams& m = config_.model;
  const double g = m.gravity;
  const double t_lo = config_.min_thrust_g * g, t_hi = config_.max_thrust_g * g;
  const double tilt = 0.9 * config_.max_tilt, rate = 0.9 * config_.max_euler_rate;
  // The model, v' = T r3 - kd (I - r3 r3') v + b_ext - g e3, solved for T r3 at the
  // reference (a, v): one fixed-point step for the drag's r3 (the drag is small).
  for (int k = 0; k <= kN; ++k) {
    const ReferenceStage& r = p.reference[k];
    const Eigen::Vector3d f0 = r.acceleration + Eigen::Vector3d(0, 0, g) - p.nominal_force;
    Eigen::Vector3d z = f0.norm() > 1e-6 ? Eigen::Vector3d(f0.normalized()) : Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d f = f0 + m.drag * (r.velocity - z * z.dot(r.velocity));
    if (f.z() > 1e-3) z = f.normalized();
    // Body z in the heading frame: Ry(pitch) Rx(roll) e3 = [sin p cos r, -sin r, cos p cos r].
    const double cy = std::cos(w.yaw_ref[k]), sy = std::sin(w.yaw_ref[k]);
    const Eigen::Vector3d zh(cy * z.x() + sy * z.y(), -sy * z.x() + cy * z.y(), z.z());
    w.att_ref[k] = Eigen::Vector2d(std::clamp(std::asin(std::clamp(-zh.y(), -1.0, 1.0)), -tilt, tilt),
                                   std::clamp(std::atan2(zh.x(), zh.z()), -tilt, tilt));
    w.u_ref[k][kThrust] = std::clamp(f.norm(), t_lo, t_hi);
  }
  for (int k = 0; k < kN; ++k) {
    const Eigen::Vector2d d = (w.att_ref[k + 1] - w.att_ref[k]) / m.ts;
    w.u_ref[k][0] = std::clamp(d.x(), -rate, rate);
    w.u_ref[k][1] = std::clamp(d.y(), -rate, rate);
    w.u_ref[k][2] = std::clamp((w.yaw_ref[k + 1] - w.yaw_ref[k]) / m.ts, -rate, rate);
  }
  w.u_ref[kN].head<3>() = w.u_ref[kN - 1].head<3>();
}

void NmpcSolver::linearize(const NmpcProblem& p) {
  Work& w = *w_;
  for (int k = 0; k < kN; ++k)
    w.f[k] = rk4_step(config_.model, w.x[k], w.u[k], p.nominal_force, &w.a[k], &w.b[k]);
}

void NmpcSolver::tighten(const NmpcProblem& p) {
  Work& w = *w_;
  for (int k = 0; k <= kN; ++k) {
    const StagePolytope& c = p.corridor[k];
    w.tight_b[k].setZero();
    w.tube_share[k] = 1.0;
    VecC body_m = VecC::Zero(), tube_m = VecC::Zero();
    for (int i = 0; i < c.count; ++i) {
      const Eigen::Vector3d& a = c.halfspaces[i].normal;
      body_m[i] = std::sqrt(std::max(0.0, a.dot(w.ell.body[k] * a)));
      tube_m[i] = std::max(0.0, std::sqrt(std::max(0.0, a.dot(w.ell.safe[k] * a))) - body_m[i]);
    }
    // The share of the reachable-set margin the polytope has room for
    // (NmpcConfig::scale_tube_to_corridor) at an interior point: from the better of the
    // stage's reference and warm-start positions, steps away from the limiting face while
    // they raise the smallest room (kTubeShareIterations).
    if (config_.scale_tube_to_corridor && c.count > 0) {
      // Room for the tube at q, in shares of each face's tube margin (< 0: not even the body).
      auto share_at = [&](const Eigen::Vector3d& q, int* limiting) {
        double share = 1e9;
        for (int i = 0; i < c.count; ++i) {
          const double room = c.halfspaces[i].offset - c.halfspaces[i].normal.dot(q) - body_m[i] - kTubeShareMargin;
          const double si = tube_m[i] > 1e-9 ? room / tube_m[i] : (room < 0.0 ? room * 1e3 : 1e9);
          if (si < share) share = si, *limiting = i;
        }
        return share;
      };
      int lim = 0;
      Eigen::Vector3d q = p.reference[k].position;
      double best = share_at(q, &lim);
      const Eigen::Vector3d warm = w.x[k].segment<3>(kPos);
      int lim_warm = 0;
      if (const double sw = share_at(warm, &lim_warm); sw > best) best = sw, q = warm, lim = lim_warm;
      double step = 0.05;
      for (int it = 0; it < kTubeShareIterations && best < 1.0; ++it, step *= 0.85) {
        const Eigen::Vector3d trial = q - step * c.halfspaces[lim].normal;
        int lim_trial = 0;
        const double st = share_at(trial, &lim_trial);
        if (st > best) best = st, q = trial, lim = lim_trial;
      }
      w.tube_share[k] = std::clamp(best, 0.0, 1.0);
    }
    for (int i = 0; i < c.count; ++i)
      w.tight_b[k][i] = c.halfspaces[i].offset - body_m[i] - w.tube_share[k] * tube_m[i];
  }
}

void NmpcSolver::build_qp(const NmpcProblem& p, NmpcQp* qp) {
  Work& w = *w_;
  const CostWeights& wt = weights(p);
  const Input wu = 2.0 * wt.input;
  const Input wr = 2.0 * wt.rate;
  const double g = config_.model.gravity;
  Input u_lo, u_hi;
  u_lo << -config_.max_euler_rate, -config_.max_euler_rate, -config_.max_euler_rate,
      config_.min_thrust_g * g;
  u_hi << config_.max_euler_rate, config_.max_euler_rate, config_.max_euler_rate,
      config_.max_thrust_g * g;
  qp->x0.setZero();
  for (int k = 0; k <= kN; ++k) {
    NmpcQp::Stage& s = qp->stage[k];
    const State& x = w.x[k];
    s.Q.setZero();
    s.S.setZero();
    s.R.setZero();
    s.q.setZero();
    s.r.setZero();
    if (k >= 1) {
      const bool terminal = k == kN;
      const double wp = 2.0 * (terminal ? wt.terminal_position : wt.position);
      const double wy = 2.0 * (terminal ? wt.terminal_yaw : wt.yaw);
      const double wv =
          2.0 * (terminal ? (p.path_end_in_horizon ? wt.terminal_velocity : 0.0) : wt.velocity);
      const ReferenceStage& ref = p.reference[k];
      for (int i = 0; i < 3; ++i) {
        s.Q(kPos + i, kPos + i) = wp;
        s.q[kPos + i] = wp * (x[kPos + i] - ref.position[i]);
        s.Q(kVel + i, kVel + i) = wv;
        s.q[kVel + i] = wv * (x[kVel + i] - ref.velocity[i]);
      }
      s.Q(kYaw, kYaw) = wy;
      s.q[kYaw] = wy * (x[kYaw] - w.yaw_ref[k]);
      const double wa = 2.0 * wt.attitude;
      for (int i = 0; i < 2; ++i) {
        s.Q(kRoll + i, kRoll + i) = wa;
        s.q[kRoll + i] = wa * (x[kRoll + i] - w.att_ref[k][i]);
      }
    }
    // Bounds on the state deltas (soft), stages 1..N.
    s.x_lower.setConstant(-kInf);
    s.x_upper.setConstant(kInf);
    s.x_weight.setConstant(config_.state_penalty);
    if (k >= 1) {
      for (int i = 0; i < 3; ++i) {
        s.x_lower[kVel + i] = -config_.max_velocity - x[kVel + i];
        s.x_upper[kVel + i] = config_.max_velocity - x[kVel + i];
      }
      for (int i : {kRoll, kPitch}) {
        s.x_lower[i] = -config_.max_tilt - x[i];
        s.x_upper[i] = config_.max_tilt - x[i];
      }
    }
    if (k < kN) {
      const Input& u = w.u[k];
      const Input& before = k == 0 ? w.u_before : w.u[k - 1];
      const Input du = u - before - (k == 0 ? Input::Zero() : Input(w.u_ref[k] - w.u_ref[k - 1]));
      for (int j = 0; j < kNu; ++j) {
        s.R(j, j) = wu[j] + wr[j];
        s.r[j] = wu[j] * (u[j] - w.u_ref[k][j]) + wr[j] * du[j];
        // Rate cost on (u_k - u_prev): couples u with the QP state's u_prev block.
        s.Q(kNx + j, kNx + j) += wr[j];
        s.q[kNx + j] += -wr[j] * du[j];
        s.S(j, kNx + j) = -wr[j];
      }
      s.A.setZero();
      s.A.topLeftCorner<kNx, kNx>() = w.a[k];
      s.B.topRows<kNx>() = w.b[k];
      s.B.bottomRows<kNu>().setIdentity();
      s.b.head<kNx>() = w.f[k] - w.x[k + 1];
      s.b.tail<kNu>().setZero();  // u_prev of stage k+1 is u_k by construction
      s.u_lower = u_lo - u;
      s.u_upper = u_hi - u;
    }
    // Corridor rows on the position, tightened by the safe ellipsoid, stages 1..N.
    const StagePolytope& c = p.corridor[k];
    s.nc = k >= 1 ? c.count : 0;
    for (int i = 0; i < s.nc; ++i) {
      const Eigen::Vector3d& a = c.halfspaces[i].normal;
      s.C.row(i).setZero();
      s.C.row(i).head<3>() = a.transpose();
      s.D.row(i).setZero();
      s.d[i] = w.tight_b[k][i] - a.dot(x.segment<3>(kPos));
      s.d_weight[i] = config_.corridor_penalty;
    }
  }
}

void NmpcSolver::apply_step(double alpha) {
  Work& w = *w_;
  for (int k = 1; k <= kN; ++k) w.x[k] += alpha * w.sol.x[k].head<kNx>();
  for (int k = 0; k < kN; ++k) w.u[k] += alpha * w.sol.u[k];
  w.u[kN] = w.u[kN - 1];
}

double NmpcSolver::merit(const NmpcProblem& p, const std::array<State, kN + 1>& x,
                         const std::array<Input, kN + 1>& u, double nu) const {
  std::array<Input, kN> uk;
  double gaps = 0;
  for (int k = 0; k < kN; ++k) {
    uk[k] = u[k];
    gaps += (rk4_step(config_.model, x[k], u[k], p.nominal_force) - x[k + 1]).lpNorm<1>();
  }
  return objective(p, x, uk) + nu * gaps;
}

double NmpcSolver::objective(const NmpcProblem& p, const std::array<State, kN + 1>& x,
                             const std::array<Input, kN>& u) const {
  const Work& w = *w_;
  const CostWeights& wt = weights(p);
  const Input hover(0, 0, 0, hover_thrust(config_.model, p.nominal_force));
  Input before = p.last_input;
  if (before[kThrust] == 0.0) before[kThrust] = hover[kThrust];
  double j = 0;
  for (int k = 0; k < kN; ++k) {
    const Input prev = k == 0 ? before : u[k - 1];
    const Input dref = k == 0 ? Input::Zero() : Input(w.u_ref[k] - w.u_ref[k - 1]);
    j += (wt.input.array() * (u[k] - w.u_ref[k]).array().square()).sum();
    j += (wt.rate.array() * (u[k] - prev - dref).array().square()).sum();
  }
  for (int k = 1; k <= kN; ++k) {
    const bool terminal = k == kN;
    const ReferenceStage& ref = p.reference[k];
    j += (terminal ? wt.terminal_position : wt.position) *
         (x[k].segment<3>(kPos) - ref.position).squaredNorm();
    j += (terminal ? wt.terminal_yaw : wt.yaw) * std::pow(x[k][kYaw] - w.yaw_ref[k], 2);
    j += wt.attitude * (x[k].segment<2>(kRoll) - w.att_ref[k]).squaredNorm();
    const double wv = terminal ? (p.path_end_in_horizon ? wt.terminal_velocity : 0.0) : wt.velocity;
    j += wv * (x[k].segment<3>(kVel) - ref.velocity).squaredNorm();
    for (int i = 0; i < 3; ++i)
      j += config_.state_penalty * std::max(0.0, std::abs(x[k][kVel + i]) - config_.max_velocity);
    for (int i : {kRoll, kPitch})
      j += config_.state_penalty * std::max(0.0, std::abs(x[k][i]) - config_.max_tilt);
    const StagePolytope& c = p.corridor[k];
    for (int i = 0; i < c.count; ++i)
      j += config_.corridor_penalty *
           std::max(0.0, c.halfspaces[i].normal.dot(x[k].segment<3>(kPos)) - w.tight_b[k][i]);
  }
  return j;
}

void NmpcSolver::finish(const NmpcProblem& p, NmpcSummary* s, NmpcPrediction* out) {
  Work& w = *w_;
  s->max_violation = 0;
  s->max_state_violation = 0;
  s->min_tube_share = 1.0;
  s->reduced_tube_stages = 0;
  for (int k = 1; k <= kN; ++k)
    if (w.tube_share[k] < 1.0) {
      s->min_tube_share = std::min(s->min_tube_share, w.tube_share[k]);
      ++s->reduced_tube_stages;
    }
  s->defect = 0;
  for (int k = 0; k < kN; ++k)
    s->defect = std::max(s->defect, (w.f[k] - w.x[k + 1]).lpNorm<Eigen::Infinity>());
  for (int k = 0; k <= kN; ++k) {
    double v = 0;
    if (k >= 1) {
      const StagePolytope& c = p.corridor[k];
      for (int i = 0; i < c.count; ++i)
        v = std::max(v, c.halfspaces[i].normal.dot(w.x[k].segment<3>(kPos)) - w.tight_b[k][i]);
      for (int i = 0; i < 3; ++i)
        s->max_state_violation = std::max(
            s->max_state_violation, std::abs(w.x[k][kVel + i]) - config_.max_velocity);
      for (int i : {kRoll, kPitch})
        s->max_state_violation =
            std::max(s->max_state_violation, std::abs(w.x[k][i]) - config_.max_tilt);
    }
    s->max_violation = std::max(s->max_violation, v);
    if (out) {
      out->x[k] = w.x[k];
      if (k < kN) out->u[k] = w.u[k];
      out->safe_ellipsoid[k] = w.ell.safe[k];
      out->violation[k] = v;
    }
  }
  s->max_state_violation = std::max(0.0, s->max_state_violation);
  std::array<Input, kN> u;
  for (int k = 0; k < kN; ++k) u[k] = w.u[k];
  s->objective = objective(p, w.x, u);
}

namespace {
// The previous QP's multipliers with a zero primal step: judged on the QP built at the
// new point, its KKT residual is the NLP's.
void as_dual_point(const NmpcQpSolution& sol, NmpcQpSolution* dual) {
  *dual = sol;
  for (int k = 0; k <= kN; ++k) {
    dual->x[k].setZero();
    dual->u[k].setZero();
  }
}
}  // namespace

namespace {
constexpr int kMeritHalvings = 6;  // the shortest step tried is 1/64
constexpr double kNegligibleStep = 1e-10;  // inf-norm of an SQP step that changes nothing
Eigen::Vector3d disturbance_bound(const NmpcProblem& p, double configured) {
  return p.disturbance_bound.minCoeff() < 0 ? Eigen::Vector3d::Constant(configured) : p.disturbance_bound;
}
}  // namespace

NmpcSummary NmpcSolver::solve_rti(const NmpcProblem& p, NmpcPrediction* prediction) {
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_ms();
  NmpcSummary s;
  s.sqp_max_iterations = 1;
  if (!valid(p)) {
    s.termination = NmpcTermination::kInvalidInput;
    s.message = "non-finite state, input, force, reference or halfspace, or bad halfspace count";
    return s;
  }
  warm_start(p);
  const auto t_lin = Clock::now();
  linearize(p);
  const double lin_ms = ms_since(t_lin);
  const auto t_frs = Clock::now();
  frs_.compute(w_->x, w_->u, w_->a, w_->b, disturbance_bound(p, config_.frs.disturbance_bound), &w_->ell);
  tighten(p);
  s.frs_ms = ms_since(t_frs);
  const auto t_rti = Clock::now();
  build_qp(p, w_->qp);
  qp_solver_.set_options(config_.qp);
  const auto t_qp = Clock::now();
  const QpSummary qs = qp_solver_.solve(*w_->qp, &w_->sol);
  s.qp_ms = ms_since(t_qp);
  s.qp_iterations = s.qp_iterations_last = qs.iterations;
  s.qp_termination = qs.termination;
  if (!qs.usable()) {
    s.termination = NmpcTermination::kQpFailed;
    s.message = "QP not solved: prediction is the shifted previous solution";
  } else {
    apply_step(1.0);
    s.sqp_iterations = 1;
    s.termination = NmpcTermination::kRtiStep;
    s.message = "one real-time iteration";
  }
  s.rti_ms = ms_since(t_rti) + lin_ms;
  // KKT residual at the new point (its linearisation also fills the gaps for finish()),
  // judged on a QP of its own: last_qp() stays the QP that was solved.
  linearize(p);
  build_qp(p, w_->check);
  as_dual_point(w_->sol, &w_->dual);
  s.kkt_residual = NmpcQpSolver::kkt_residual(*w_->check, w_->dual).max();
  finish(p, &s, prediction);
  s.usable = qs.usable() && s.max_violation <= config_.usable_violation;
  s.total_ms = ms_since(t0);
  s.cpu_ms = thread_cpu_ms() - cpu0;
  return s;
}

// The SQP step from the last QP solution, shortened by backtracking on the l1 merit: a
// full Gauss-Newton step on the nonlinear dynamics can overshoot (gust_bench_nmpc: 156
// steps shortened over its 1000 problems). nu above the largest dynamics multiplier
// makes the merit exact; the first halving that does not raise it is taken; when none of
// kMeritHalvings does, the full step (the plain SQP). Of the bench's 1.7 % unconverged
// problems before, most were the QP accuracy floor (solve_converged); the rest (cold
// starts, linear Gauss-Newton convergence) are not solved by this.
void NmpcSolver::take_merit_step(const NmpcProblem& p, NmpcSummary* s) {
  Work& w = *w_;
  double step = 0;
  for (int k = 0; k <= kN; ++k)
    step = std::max({step, w.sol.x[k].head<kNx>().lpNorm<Eigen::Infinity>(), w.sol.u[k].lpNorm<Eigen::Infinity>()});
  if (step < kNegligibleStep) {  // at the solution to round-off: no search
    apply_step(1.0);
    return;
  }
  double nu = 1.0;
  for (int k = 1; k <= kN; ++k) nu = std::max(nu, 2.0 * w.sol.pi[k].head<kNx>().lpNorm<Eigen::Infinity>());
  const std::array<State, kN + 1> x_old = w.x;
  const std::array<Input, kN + 1> u_old = w.u;
  const double phi0 = merit(p, x_old, u_old, nu);
  const double accept = phi0 + 1e-10 * std::max(1.0, std::abs(phi0));  // near the solution changes are round-off
  double alpha = 1.0;
  for (int ls = 0; ls <= kMeritHalvings; ++ls, alpha *= 0.5) {
    apply_step(alpha);
    if (merit(p, w.x, w.u, nu) <= accept) {
      if (ls > 0) ++s->short_steps;
      return;
    }
    w.x = x_old;
    w.u = u_old;
  }
  ++s->merit_failures;
  apply_step(1.0);
}

NmpcSummary NmpcSolver::solve_converged(const NmpcProblem& p, NmpcPrediction* prediction) {
  const auto t0 = Clock::now();
  const double cpu0 = thread_cpu_ms();
  NmpcSummary s;
  s.sqp_max_iterations = config_.sqp_max_iterations;
  if (!valid(p)) {
    s.termination = NmpcTermination::kInvalidInput;
    s.message = "non-finite state, input, force, reference or halfspace, or bad halfspace count";
    return s;
  }
  warm_start(p);
  linearize(p);
  const auto t_frs = Clock::now();
  frs_.compute(w_->x, w_->u, w_->a, w_->b, disturbance_bound(p, config_.frs.disturbance_bound), &w_->ell);
  tighten(p);
  s.frs_ms = ms_since(t_frs);
  // Inexact SQP: the first QP (from the shifted warm start, far from the solution) is
  // solved to the RTI tolerance, the next ones to 1e-4 of the KKT residual at their
  // linearisation point, floored at sqp_tolerance / 100 (the QP stops on the mean
  // complementarity, the NLP check takes the worst row). On gust_bench_nmpc this
  // converges more often, with fewer QP iterations, than every QP at 1e-8.
  QpOptions qo = config_.qp;
  double qtol_min = std::max(1e-11, 0.01 * config_.sqp_tolerance);
  const double qtol_max = std::max(qtol_min, config_.qp.tol_stationarity);
  qo.max_iterations = std::max(qo.max_iterations, 60);
  double kkt = kInf;
  build_qp(p, w_->qp);
  s.termination = NmpcTermination::kMaxIterations;
  s.message = "SQP iteration limit";
  bool qp_ok = true;
  for (int it = 0; it < config_.sqp_max_iterations; ++it) {
    const double qtol = it == 0 ? qtol_max : std::clamp(1e-4 * kkt, qtol_min, qtol_max);
    qo.tol_stationarity = qo.tol_equality = qo.tol_complementarity = qtol;
    qp_solver_.set_options(qo);
    const auto t_qp = Clock::now();
    const QpSummary qs = qp_solver_.solve(*w_->qp, &w_->sol);
    s.qp_ms += ms_since(t_qp);
    s.qp_iterations += qs.iterations;
    s.qp_iterations_last = qs.iterations;
    s.qp_termination = qs.termination;
    if (!qs.usable()) {
      qp_ok = false;
      s.termination = NmpcTermination::kQpFailed;
      s.message = "QP not solved";
      break;
    }
    take_merit_step(p, &s);
    s.sqp_iterations = it + 1;
    linearize(p);
    build_qp(p, w_->check);
    as_dual_point(w_->sol, &w_->dual);
    s.kkt_residual = NmpcQpSolver::kkt_residual(*w_->check, w_->dual).max();
    // A residual that no longer falls is the QP's own accuracy (it stops on the mean
    // complementarity, the check takes the worst row): solve the next QPs tighter.
    if (s.kkt_residual > 0.5 * kkt) qtol_min = std::max(1e-13, 0.01 * qtol_min);
    kkt = s.kkt_residual;
    if (s.kkt_residual <= config_.sqp_tolerance) {
      s.termination = NmpcTermination::kConverged;
      s.message = "KKT residual below sqp_tolerance";
      break;
    }
    if (it + 1 < config_.sqp_max_iterations) std::swap(w_->qp, w_->check);  // the next QP to solve
  }
  qp_solver_.set_options(config_.qp);
  finish(p, &s, prediction);
  s.usable = qp_ok && s.max_violation <= config_.usable_violation;
  s.total_ms = ms_since(t0);
  s.rti_ms = s.total_ms - s.frs_ms;
  s.cpu_ms = thread_cpu_ms() - cpu0;
  return s;
}

}  // namespace gust::nmpc
