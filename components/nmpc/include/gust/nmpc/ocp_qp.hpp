// Optimal-control QP with stage-wise structure and its primal-dual interior-point solver.
//
// Problem (x_0 given, k = 0..N; stage N has no input):
//   min  sum_k  1/2 x'Qx + u'Sx + 1/2 u'Ru + q'x + r'u
//              + sum rho_x (s_xl + s_xu) + sum rho_c s_c                 (exact L1 penalties)
//   s.t. x_{k+1} = A x_k + B u_k + b                                      k < N
//        u_lower <= u_k <= u_upper                                        hard, k < N
//        x_lower - s_xl <= x_k <= x_upper + s_xu,  s >= 0                 soft, k >= 1
//        C x_k + D u_k <= d + s_c,  s_c >= 0                              soft, rows 0..nc-1
// Infinite bounds are absent constraints. The general rows of stage 0 act on u_0 only
// (x_0 is data); those of stage N on x_N only.
//
// Solver: Mehrotra predictor-corrector interior point. Each iteration condenses the
// inequality multipliers and L1 slacks into diagonal/rank-one terms of the stage
// Hessians and solves the Newton system with one backward Riccati factorisation over
// the horizon, reused for the predictor and the corrector right-hand sides (the scheme
// of HPIPM). Every size is a template constant: no heap allocation in solve().
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <string>

namespace gust::nmpc {

inline constexpr double kInf = std::numeric_limits<double>::infinity();

template <int NX, int NU, int NC, int N>
struct OcpQp {
  static constexpr int kNx = NX, kNu = NU, kNc = NC, kHorizon = N;
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using VecC = Eigen::Matrix<double, NC, 1>;
  struct Stage {
    Eigen::Matrix<double, NX, NX> A = Eigen::Matrix<double, NX, NX>::Zero();
    Eigen::Matrix<double, NX, NU> B = Eigen::Matrix<double, NX, NU>::Zero();
    VecX b = VecX::Zero();
    Eigen::Matrix<double, NX, NX> Q = Eigen::Matrix<double, NX, NX>::Zero();
    Eigen::Matrix<double, NU, NX> S = Eigen::Matrix<double, NU, NX>::Zero();
    Eigen::Matrix<double, NU, NU> R = Eigen::Matrix<double, NU, NU>::Identity();
    VecX q = VecX::Zero();
    VecU r = VecU::Zero();
    VecU u_lower = VecU::Constant(-kInf), u_upper = VecU::Constant(kInf);
    VecX x_lower = VecX::Constant(-kInf), x_upper = VecX::Constant(kInf);
    VecX x_weight = VecX::Constant(1e3);  // rho_x per state, > 0 (0: a hard bound)
    Eigen::Matrix<double, NC, NX> C = Eigen::Matrix<double, NC, NX>::Zero();
    Eigen::Matrix<double, NC, NU> D = Eigen::Matrix<double, NC, NU>::Zero();
    VecC d = VecC::Zero();
    VecC d_weight = VecC::Constant(1e3);  // rho_c per row, > 0
    int nc = 0;                           // rows in use, <= NC
  };
  VecX x0 = VecX::Zero();
  std::array<Stage, N + 1> stage;
};

template <int NX, int NU, int NC, int N>
struct OcpQpSolution {
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using VecC = Eigen::Matrix<double, NC, 1>;
  std::array<VecX, N + 1> x;
  std::array<VecU, N + 1> u;    // u[N] unused (zero)
  std::array<VecX, N + 1> pi;   // pi[k]: multiplier of x_k = A x_{k-1} + ..., k >= 1
  // Inequality multipliers (>= 0) and the L1 slacks.
  std::array<VecU, N + 1> lam_u_lower, lam_u_upper;
  std::array<VecX, N + 1> lam_x_lower, lam_x_upper, slack_x_lower, slack_x_upper;
  std::array<VecC, N + 1> lam_c, slack_c;
  double objective = 0;  // including the L1 penalties
  void set_zero() {
    for (int k = 0; k <= N; ++k) {
      x[k].setZero(); u[k].setZero(); pi[k].setZero();
      lam_u_lower[k].setZero(); lam_u_upper[k].setZero();
      lam_x_lower[k].setZero(); lam_x_upper[k].setZero();
      slack_x_lower[k].setZero(); slack_x_upper[k].setZero();
      lam_c[k].setZero(); slack_c[k].setZero();
    }
  }
};

struct QpOptions {
  int max_iterations = 50;
  double tol_stationarity = 1e-8;   // inf-norm of the Lagrangian gradient
  double tol_equality = 1e-8;       // dynamics and inequality-slack residuals
  double tol_complementarity = 1e-8;  // mean complementarity mu
  double step_fraction = 0.995;     // fraction to the boundary
  double initial_slack = 1.0;       // lower bound of the initial constraint margins
  double initial_mu = 1.0;          // initial lam * t of the hard rows
  double soft_multiplier_fraction = 0.5;  // initial lam / rho of the soft rows
  double acceptable_factor = 100.0;  // see QpTermination::kAcceptable
};

// kAcceptable: the tolerances could not be reached (round-off at extreme barrier
// weights, or the iteration limit) but the last iterate meets them relaxed by
// QpOptions::acceptable_factor.
enum class QpTermination { kConverged, kAcceptable, kMaxIterations, kNumericalFailure };

inline const char* to_string(QpTermination t) {
  switch (t) {
    case QpTermination::kConverged: return "converged";
    case QpTermination::kAcceptable: return "acceptable";
    case QpTermination::kMaxIterations: return "max_iterations";
    case QpTermination::kNumericalFailure: return "numerical_failure";
  }
  return "?";
}

struct QpSummary {
  QpTermination termination = QpTermination::kMaxIterations;
  int iterations = 0;
  int max_iterations = 0;
  double stationarity = 0, equality = 0, complementarity = 0;  // final residuals
  bool usable() const {
    return termination == QpTermination::kConverged || termination == QpTermination::kAcceptable;
  }
};

// KKT residuals of a primal-dual point (slacks implied by the primal point).
struct QpKktResidual {
  double stationarity = 0;     // inf-norm of the Lagrangian gradient (x, u, slacks)
  double equality = 0;         // inf-norm of the dynamics defects
  double inequality = 0;       // worst hard-constraint violation
  double complementarity = 0;  // max of lambda * margin, and multiplier sign violations
  double max() const { return std::max({stationarity, equality, inequality, complementarity}); }
};

template <int NX, int NU, int NC, int N>
class OcpQpSolver {
 public:
  using Qp = OcpQp<NX, NU, NC, N>;
  using Solution = OcpQpSolution<NX, NU, NC, N>;
  static constexpr int kNz = NX + NU;
  static constexpr int kMaxRows = 2 * kNz + NC;

  explicit OcpQpSolver(const QpOptions& options = {}) : options_(options), ws_(new Workspace) {}
  void set_options(const QpOptions& o) { options_ = o; }
  const QpOptions& options() const { return options_; }

  // Solves qp into *sol (overwritten). No allocation. A general-row weight d_weight
  // that is not > 0 is reported as kNumericalFailure without iterating.
  QpSummary solve(const Qp& qp, Solution* sol);

  // Residuals of (sol) for qp: slacks of the soft rows are taken as max(0, violation),
  // so a primal-dual point alone (e.g. the previous SQP multipliers) can be judged.
  static QpKktResidual kkt_residual(const Qp& qp, const Solution& sol);

 private:
  using VecX = Eigen::Matrix<double, NX, 1>;
  using VecU = Eigen::Matrix<double, NU, 1>;
  using VecR = Eigen::Matrix<double, kMaxRows, 1>;
  using MatXX = Eigen::Matrix<double, NX, NX>;
  using MatUX = Eigen::Matrix<double, NU, NX>;
  using MatUU = Eigen::Matrix<double, NU, NU>;

  using VecZ = Eigen::Matrix<double, kNz, 1>;

  struct StageWork {
    // Rows: [0, nh) hard box rows, [nh, nb) soft box rows, [nb, nrow) the general rows
    // (soft). Box row i bounds variable idx[i] of z = [x; u] with sign (+1 upper, -1
    // lower). Hard rows keep s = lam2 = ds = dlam2 = 0, so the per-row updates run as
    // branch-free vector operations over the two contiguous groups.
    int nh = 0, nb = 0, nrow = 0;
    std::array<int, 2 * kNz> idx{};
    std::array<double, 2 * kNz> sign{};
    VecR h, rho;  // bound; L1 weight (0 = hard)
    VecR t, lam, s, lam2;
    VecR g;  // row values (at the point, then at the step)
    VecR r_g, r_s, w1, w2, weff, reff, rho1, rho2;
    VecR dt, dlam, ds, dlam2, dt_aff, dlam_aff, ds_aff, dlam2_aff;
    // The general rows [C D] on the columns of z holding a nonzero in some used row
    // (corridor rows act on 3 of 17): gc.col(a) is column gcols[a], rows >= nc unused.
    Eigen::Matrix<double, NC, kNz> gc;
    std::array<int, kNz> gcols{};
    int ngcols = 0;
    VecX dx, grad_x, rx;  // step, LQ gradient, stationarity residual (without pi)
    VecU du, grad_u, ru;
    VecX pi_new;
    MatXX Qt, P;  // modified Hessian; P: cost-to-go Hessian at this stage
    MatUX St, Se, K;
    MatUU Rt;
    MatUU re_chol;  // Cholesky factor of R + B'PB of the Riccati step
    VecX p;
    VecU kff;
    VecX defect;  // A x + B u + b - x_{k+1} at the current point
    // A = [Ad 0; 0 0], B = [Bd; I] with the last NU states a copy of the previous input
    // (input-rate costs): the Riccati step then works on the NX - NU dynamic states.
    bool lifted = false;
    // Every vector starts at zero: a value that no pass writes (pi_new of stage 0, rows
    // past nrow) must not be heap garbage, or solves depend on what ran before.
    StageWork() {
      for (VecR* v : {&h, &rho, &t, &lam, &s, &lam2, &g, &r_g, &r_s, &w1, &w2, &weff, &reff, &rho1,
                      &rho2, &dt, &dlam, &ds, &dlam2, &dt_aff, &dlam_aff, &ds_aff, &dlam2_aff})
        v->setZero();
      for (VecX* v : {&dx, &grad_x, &rx, &pi_new, &p, &defect}) v->setZero();
      for (VecU* v : {&du, &grad_u, &ru, &kff}) v->setZero();
      gc.setZero();
      Qt.setZero();
      P.setZero();
      St.setZero();
      Se.setZero();
      K.setZero();
      Rt.setZero();
      re_chol.setZero();
    }
    int nc() const { return nrow - nb; }
    int ns() const { return nrow - nh; }
  };
  struct Workspace {
    std::array<StageWork, N + 1> st;
  };

  // out[0, nrow) = row values of (x, u) at stage k (without the bounds).
  void row_values(int k, const VecX& x, const VecU& u, VecR* out) const;
  // (gx, gu) += G' v for the rows of stage k (v indexed like the rows).
  void add_rows_transposed(int k, const VecR& v, VecX* gx, VecU* gu) const;
  bool setup_rows(const Qp& qp, Solution* sol);  // false: a soft weight is not > 0
  bool factorize(const Qp& qp);  // false: a Riccati block lost definiteness
  static bool cholesky(const MatUU& m, MatUU* l);
  template <int C>
  static void chol_solve(const MatUU& l, Eigen::Matrix<double, NU, C>* b);
  void solve_newton(const Qp& qp);
  void row_deltas(bool affine);
  double max_step() const;
  void write_multipliers(const Qp& qp, Solution* sol) const;

  QpOptions options_;
  std::unique_ptr<Workspace> ws_;
};

// ---------------------------------------------------------------------------------------
// Implementation.

template <int NX, int NU, int NC, int N>
void OcpQpSolver<NX, NU, NC, N>::row_values(int k, const VecX& x, const VecU& u,
                                            VecR* out) const {
  const StageWork& w = ws_->st[k];
  VecZ z;
  z << x, u;
  for (int i = 0; i < w.nb; ++i) (*out)[i] = w.sign[i] * z[w.idx[i]];
  const int nc = w.nc();
  if (nc == 0) return;
  auto o = out->segment(w.nb, nc);
  if (w.ngcols == 0) {
    o.setZero();
    return;
  }
  o = w.gc.col(0).head(nc) * z[w.gcols[0]];
  for (int a = 1; a < w.ngcols; ++a) o += w.gc.col(a).head(nc) * z[w.gcols[a]];
}

template <int NX, int NU, int NC, int N>
void OcpQpSolver<NX, NU, NC, N>::add_rows_transposed(int k, const VecR& v, VecX* gx,
                                                     VecU* gu) const {
  const StageWork& w = ws_->st[k];
  for (int i = 0; i < w.nb; ++i) {
    const int j = w.idx[i];
    if (j < NX) (*gx)[j] += w.sign[i] * v[i];
    else (*gu)[j - NX] += w.sign[i] * v[i];
  }
  const int nc = w.nc();
  if (nc == 0) return;
  for (int a = 0; a < w.ngcols; ++a) {
    const double d = w.gc.col(a).head(nc).dot(v.segment(w.nb, nc));
    const int j = w.gcols[a];
    if (j < NX) (*gx)[j] += d;
    else (*gu)[j - NX] += d;
  }
}

template <int NX, int NU, int NC, int N>
bool OcpQpSolver<NX, NU, NC, N>::setup_rows(const Qp& qp, Solution* sol) {
  bool ok = true;
  for (int k = 0; k <= N; ++k) {
    StageWork& w = ws_->st[k];
    const auto& s = qp.stage[k];
    w.nb = 0;
    auto add_box = [&](int j, double sign, double bound, double rho) {
      if (!std::isfinite(bound)) return;
      w.idx[w.nb] = j;
      w.sign[w.nb] = sign;
      w.h[w.nb] = sign * bound;
      w.rho[w.nb] = rho;
      ++w.nb;
    };
    // Hard rows first: the input bounds (and state bounds given a zero weight).
    if (k < N)
      for (int j = 0; j < NU; ++j) {
        add_box(NX + j, -1.0, s.u_lower[j], 0.0);
        add_box(NX + j, 1.0, s.u_upper[j], 0.0);
      }
    if (k >= 1)
      for (int j = 0; j < NX; ++j)
        if (!(s.x_weight[j] > 0)) {
          add_box(j, -1.0, s.x_lower[j], 0.0);
          add_box(j, 1.0, s.x_upper[j], 0.0);
        }
    w.nh = w.nb;
    if (k >= 1)
      for (int j = 0; j < NX; ++j)
        if (s.x_weight[j] > 0) {
          add_box(j, -1.0, s.x_lower[j], s.x_weight[j]);
          add_box(j, 1.0, s.x_upper[j], s.x_weight[j]);
        }
    const int nc = s.nc;
    w.nrow = w.nb + nc;
    for (int c = 0; c < nc; ++c) {
      w.h[w.nb + c] = s.d[c];
      w.rho[w.nb + c] = s.d_weight[c];
      if (!(s.d_weight[c] > 0)) ok = false;
    }
    w.ngcols = 0;
    if (nc > 0) {
      for (int j = 0; j < NX; ++j)
        if (s.C.col(j).head(nc).cwiseAbs().maxCoeff() > 0) {
          w.gc.col(w.ngcols).head(nc) = s.C.col(j).head(nc);
          w.gcols[w.ngcols++] = j;
        }
      if (k < N)
        for (int j = 0; j < NU; ++j)
          if (s.D.col(j).head(nc).cwiseAbs().maxCoeff() > 0) {
            w.gc.col(w.ngcols).head(nc) = s.D.col(j).head(nc);
            w.gcols[w.ngcols++] = NX + j;
          }
    }
    w.lifted = false;
    if constexpr (NX > NU) {
      if (k < N)
        w.lifted = s.A.template rightCols<NU>().isZero(0.0) &&
                   s.A.template bottomRows<NU>().isZero(0.0) &&
                   s.B.template bottomRows<NU>().isIdentity(0.0);
    }
    // Initial point: margins and L1 slacks at least initial_slack, soft multipliers a
    // fixed fraction of their weight, hard ones lam t = initial_mu.
    row_values(k, sol->x[k], sol->u[k], &w.g);
    const double t0 = options_.initial_slack;
    const int nh = w.nh, ns = w.ns();
    auto hd = [nh](VecR& v) { return v.head(nh).array(); };
    auto sf = [nh, ns](VecR& v) { return v.segment(nh, ns).array(); };
    hd(w.s).setZero();
    hd(w.lam2).setZero();
    hd(w.ds).setZero();
    hd(w.dlam2).setZero();
    hd(w.ds_aff).setZero();
    hd(w.dlam2_aff).setZero();
    hd(w.t) = (hd(w.h) - hd(w.g)).max(t0);
    hd(w.lam) = options_.initial_mu / hd(w.t);
    sf(w.s) = (sf(w.g) - sf(w.h)).max(0.0) + t0;
    sf(w.t) = sf(w.h) + sf(w.s) - sf(w.g);
    sf(w.lam) = options_.soft_multiplier_fraction * sf(w.rho);
    sf(w.lam2) = sf(w.rho) - sf(w.lam);
  }
  return ok;
}

template <int NX, int NU, int NC, int N>
bool OcpQpSolver<NX, NU, NC, N>::cholesky(const MatUU& m, MatUU* l) {
  // m = L L', unrolled for the tiny fixed size (Eigen's LLT would go through its
  // blocked triangular solvers).
  l->setZero();
  for (int j = 0; j < NU; ++j) {
    double d = m(j, j);
    for (int k = 0; k < j; ++k) d -= (*l)(j, k) * (*l)(j, k);
    if (!(d > 0) || !std::isfinite(d)) return false;
    (*l)(j, j) = std::sqrt(d);
    for (int i = j + 1; i < NU; ++i) {
      double v = m(i, j);
      for (int k = 0; k < j; ++k) v -= (*l)(i, k) * (*l)(j, k);
      (*l)(i, j) = v / (*l)(j, j);
    }
  }
  return true;
}

template <int NX, int NU, int NC, int N>
template <int C>
void OcpQpSolver<NX, NU, NC, N>::chol_solve(const MatUU& l, Eigen::Matrix<double, NU, C>* b) {
  for (int c = 0; c < C; ++c) {
    for (int i = 0; i < NU; ++i) {  // L y = b
      double v = (*b)(i, c);
      for (int k = 0; k < i; ++k) v -= l(i, k) * (*b)(k, c);
      (*b)(i, c) = v / l(i, i);
    }
    for (int i = NU - 1; i >= 0; --i) {  // L' x = y
      double v = (*b)(i, c);
      for (int k = i + 1; k < NU; ++k) v -= l(k, i) * (*b)(k, c);
      (*b)(i, c) = v / l(i, i);
    }
  }
}

template <int NX, int NU, int NC, int N>
bool OcpQpSolver<NX, NU, NC, N>::factorize(const Qp& qp) {
  // Modified Hessians, then the backward Riccati recursion on them.
  for (int k = 0; k <= N; ++k) {
    StageWork& w = ws_->st[k];
    const auto& s = qp.stage[k];
    w.Qt = s.Q;
    w.St = s.S;
    w.Rt = s.R;
    for (int i = 0; i < w.nb; ++i) {
      const int j = w.idx[i];
      if (j < NX) w.Qt(j, j) += w.weff[i];
      else w.Rt(j - NX, j - NX) += w.weff[i];
    }
    // + G' diag(weff) G over the used columns of the general rows.
    const int nc = w.nc();
    if (nc > 0)
      for (int a = 0; a < w.ngcols; ++a) {
        const auto wg = w.gc.col(a).head(nc).array() * w.weff.segment(w.nb, nc).array();
        const int ja = w.gcols[a];
        for (int b = 0; b <= a; ++b) {
          const double v = (wg * w.gc.col(b).head(nc).array()).sum();
          const int jb = w.gcols[b];  // jb <= ja (columns in increasing order)
          if (ja < NX) {
            w.Qt(ja, jb) += v;
            if (b != a) w.Qt(jb, ja) += v;
          } else if (jb < NX) {
            w.St(ja - NX, jb) += v;
          } else {
            w.Rt(ja - NX, jb - NX) += v;
            if (b != a) w.Rt(jb - NX, ja - NX) += v;
          }
        }
      }
  }
  ws_->st[N].P = ws_->st[N].Qt;
  for (int k = N - 1; k >= 0; --k) {
    StageWork& w = ws_->st[k];
    const StageWork& nx = ws_->st[k + 1];
    const auto& s = qp.stage[k];
    if constexpr (NX > NU) {
      if (w.lifted) {
        // P = [P11 P12; P21 P22] over (dynamic states, previous input).
        constexpr int ND = NX - NU;
        const auto ad = s.A.template topLeftCorner<ND, ND>();
        const auto bd = s.B.template topRows<ND>();
        const auto p11 = nx.P.template topLeftCorner<ND, ND>();
        const auto p21 = nx.P.template bottomLeftCorner<NU, ND>();
        const Eigen::Matrix<double, ND, ND> pa = p11.lazyProduct(ad);
        const Eigen::Matrix<double, NU, ND> n1 = bd.transpose().lazyProduct(p11) + p21;
        const MatUU re = w.Rt + n1.lazyProduct(bd) +
                         bd.transpose().lazyProduct(nx.P.template topRightCorner<ND, NU>()) +
                         nx.P.template bottomRightCorner<NU, NU>();
        w.Se = w.St;
        w.Se.template leftCols<ND>() += n1.lazyProduct(ad);
        if (!cholesky(re, &w.re_chol)) return false;
        w.K = -w.Se;
        chol_solve<NX>(w.re_chol, &w.K);
        if (k > 0) {
          w.P = w.Qt;
          w.P.template topLeftCorner<ND, ND>() += ad.transpose().lazyProduct(pa);
          w.P += w.Se.transpose().lazyProduct(w.K);
          w.P = 0.5 * (w.P + w.P.transpose()).eval();
        }
        continue;
      }
    }
    const Eigen::Matrix<double, NX, NU> pb = nx.P.lazyProduct(s.B);
    const MatXX pa = nx.P.lazyProduct(s.A);
    const MatUU re = w.Rt + s.B.transpose().lazyProduct(pb);
    w.Se = w.St + s.B.transpose().lazyProduct(pa);
    if (!cholesky(re, &w.re_chol)) return false;
    w.K = -w.Se;
    chol_solve<NX>(w.re_chol, &w.K);
    if (k > 0) {
      w.P = w.Qt + s.A.transpose().lazyProduct(pa) + w.Se.transpose().lazyProduct(w.K);
      w.P = 0.5 * (w.P + w.P.transpose()).eval();
    }
  }
  return true;
}

template <int NX, int NU, int NC, int N>
void OcpQpSolver<NX, NU, NC, N>::solve_newton(const Qp& qp) {
  // LQ gradients: stationarity without the pi terms plus the condensed row terms.
  for (int k = 0; k <= N; ++k) {
    StageWork& w = ws_->st[k];
    w.grad_x = w.rx;
    w.grad_u = w.ru;
    add_rows_transposed(k, w.reff, &w.grad_x, &w.grad_u);
  }
  // Backward vector pass.
  ws_->st[N].p = ws_->st[N].grad_x;
  for (int k = N - 1; k >= 0; --k) {
    StageWork& w = ws_->st[k];
    const StageWork& nx = ws_->st[k + 1];
    const auto& s = qp.stage[k];
    const VecX ppb = nx.P.lazyProduct(w.defect) + nx.p;
    const VecU gu = w.grad_u + s.B.transpose().lazyProduct(ppb);
    w.kff = -gu;
    chol_solve<1>(w.re_chol, &w.kff);
    if (k > 0)
      w.p = w.grad_x + s.A.transpose().lazyProduct(ppb) + w.Se.transpose().lazyProduct(w.kff);
  }
  // Forward pass.
  ws_->st[0].dx.setZero();
  for (int k = 0; k < N; ++k) {
    StageWork& w = ws_->st[k];
    StageWork& nx = ws_->st[k + 1];
    const auto& s = qp.stage[k];
    w.du = w.K.lazyProduct(w.dx) + w.kff;
    nx.dx = s.A.lazyProduct(w.dx) + s.B.lazyProduct(w.du) + w.defect;
    nx.pi_new = nx.P.lazyProduct(nx.dx) + nx.p;
  }
  ws_->st[N].du.setZero();
}

template <int NX, int NU, int NC, int N>
void OcpQpSolver<NX, NU, NC, N>::row_deltas(bool affine) {
  for (int k = 0; k <= N; ++k) {
    StageWork& w = ws_->st[k];
    row_values(k, w.dx, w.du, &w.g);
    const int nh = w.nh, ns = w.ns();
    auto hd = [nh](VecR& v) { return v.head(nh).array(); };
    auto sf = [nh, ns](VecR& v) { return v.segment(nh, ns).array(); };
    hd(w.dlam) = hd(w.rho1) + hd(w.w1) * hd(w.g);
    hd(w.dt) = -hd(w.r_g) - hd(w.g);
    sf(w.ds) = (sf(w.rho1) + sf(w.rho2) - sf(w.r_s) + sf(w.w1) * sf(w.g)) / (sf(w.w1) + sf(w.w2));
    sf(w.dlam) = sf(w.rho1) + sf(w.w1) * (sf(w.g) - sf(w.ds));
    sf(w.dlam2) = sf(w.rho2) - sf(w.w2) * sf(w.ds);
    sf(w.dt) = -sf(w.r_g) - sf(w.g) + sf(w.ds);
    if (affine) {
      const int n = w.nrow;
      w.dt_aff.head(n) = w.dt.head(n);
      w.dlam_aff.head(n) = w.dlam.head(n);
      w.ds_aff.segment(nh, ns) = w.ds.segment(nh, ns);
      w.dlam2_aff.segment(nh, ns) = w.dlam2.segment(nh, ns);
    }
  }
}

template <int NX, int NU, int NC, int N>
double OcpQpSolver<NX, NU, NC, N>::max_step() const {
  // Largest step keeping every pair positive (uncapped): 1 / max(-dv / v) over v > 0.
  double m = 0;
  for (int k = 0; k <= N; ++k) {
    const StageWork& w = ws_->st[k];
    const int n = w.nrow, nh = w.nh, ns = w.ns();
    if (n == 0) continue;
    m = std::max(m, (-w.dt.head(n).array() / w.t.head(n).array()).maxCoeff());
    m = std::max(m, (-w.dlam.head(n).array() / w.lam.head(n).array()).maxCoeff());
    if (ns > 0) {
      m = std::max(m, (-w.ds.segment(nh, ns).array() / w.s.segment(nh, ns).array()).maxCoeff());
      m = std::max(m,
                   (-w.dlam2.segment(nh, ns).array() / w.lam2.segment(nh, ns).array()).maxCoeff());
    }
  }
  return m > 0 ? 1.0 / m : kInf;
}

template <int NX, int NU, int NC, int N>
void OcpQpSolver<NX, NU, NC, N>::write_multipliers(const Qp& qp, Solution* sol) const {
  sol->objective = 0;
  for (int k = 0; k <= N; ++k) {
    const StageWork& w = ws_->st[k];
    const auto& s = qp.stage[k];
    sol->lam_u_lower[k].setZero(); sol->lam_u_upper[k].setZero();
    sol->lam_x_lower[k].setZero(); sol->lam_x_upper[k].setZero();
    sol->slack_x_lower[k].setZero(); sol->slack_x_upper[k].setZero();
    sol->lam_c[k].setZero(); sol->slack_c[k].setZero();
    for (int i = 0; i < w.nb; ++i) {
      const int j = w.idx[i];
      const bool upper = w.sign[i] > 0;
      if (j < NX) {
        (upper ? sol->lam_x_upper[k] : sol->lam_x_lower[k])[j] = w.lam[i];
        (upper ? sol->slack_x_upper[k] : sol->slack_x_lower[k])[j] = w.s[i];
      } else {
        (upper ? sol->lam_u_upper[k] : sol->lam_u_lower[k])[j - NX] = w.lam[i];
      }
      sol->objective += w.rho[i] * w.s[i];
    }
    for (int c = 0; c < s.nc; ++c) {
      sol->lam_c[k][c] = w.lam[w.nb + c];
      sol->slack_c[k][c] = w.s[w.nb + c];
      sol->objective += w.rho[w.nb + c] * w.s[w.nb + c];
    }
    const auto& x = sol->x[k];
    sol->objective += 0.5 * x.dot(s.Q * x) + s.q.dot(x);
    if (k < N) {
      const auto& u = sol->u[k];
      sol->objective += 0.5 * u.dot(s.R * u) + u.dot(s.S * x) + s.r.dot(u);
    }
  }
}

template <int NX, int NU, int NC, int N>
QpSummary OcpQpSolver<NX, NU, NC, N>::solve(const Qp& qp, Solution* sol) {
  QpSummary summary;
  summary.max_iterations = options_.max_iterations;
  // Start: x_0 = x0, the rest zero (an infeasible start; the dynamics residual is
  // removed by the first full Newton step).
  sol->set_zero();
  sol->x[0] = qp.x0;
  if (!setup_rows(qp, sol)) {
    summary.termination = QpTermination::kNumericalFailure;  // a soft weight not > 0
    write_multipliers(qp, sol);
    return summary;
  }
  // Complementarity pairs: one per row, two per soft row.
  int pairs = 0;
  for (int k = 0; k <= N; ++k) pairs += ws_->st[k].nrow + ws_->st[k].ns();
  const double mtot = std::max(1, pairs);

  for (int it = 0;; ++it) {
    // Residuals at the current point.
    double res_stat = 0, res_eq = 0, mu = 0;
    for (int k = 0; k <= N; ++k) {
      StageWork& w = ws_->st[k];
      const auto& s = qp.stage[k];
      const VecX& x = sol->x[k];
      const VecU& u = sol->u[k];
      w.rx = s.Q.lazyProduct(x) + s.q;
      w.ru.setZero();
      if (k < N) {
        w.rx += s.S.transpose().lazyProduct(u);
        w.ru = s.S.lazyProduct(x) + s.R.lazyProduct(u) + s.r;
      }
      const int n = w.nrow, nh = w.nh, ns = w.ns();
      if (n > 0) {
        row_values(k, x, u, &w.g);
        w.r_g.head(n) = w.g.head(n) - w.s.head(n) + w.t.head(n) - w.h.head(n);
        res_eq = std::max(res_eq, w.r_g.head(n).cwiseAbs().maxCoeff());
        mu += w.lam.head(n).dot(w.t.head(n));
        if (ns > 0) {
          auto sf = [nh, ns](VecR& v) { return v.segment(nh, ns).array(); };
          sf(w.r_s) = sf(w.rho) - sf(w.lam) - sf(w.lam2);
          res_stat = std::max(res_stat, w.r_s.segment(nh, ns).cwiseAbs().maxCoeff());
          mu += w.lam2.segment(nh, ns).dot(w.s.segment(nh, ns));
        }
        add_rows_transposed(k, w.lam, &w.rx, &w.ru);
      }
      if (k >= 1) {
        VecX full = w.rx - sol->pi[k];
        if (k < N) full += s.A.transpose().lazyProduct(sol->pi[k + 1]);
        res_stat = std::max(res_stat, full.template lpNorm<Eigen::Infinity>());
      }
      if (k < N) {
        VecU full = w.ru + s.B.transpose().lazyProduct(sol->pi[k + 1]);
        res_stat = std::max(res_stat, full.template lpNorm<Eigen::Infinity>());
        w.defect = s.A.lazyProduct(x) + s.B.lazyProduct(u) + s.b - sol->x[k + 1];
        res_eq = std::max(res_eq, w.defect.template lpNorm<Eigen::Infinity>());
      }
    }
    mu /= mtot;
    summary.iterations = it;
    summary.stationarity = res_stat;
    summary.equality = res_eq;
    summary.complementarity = mu;
    if (!std::isfinite(res_stat) || !std::isfinite(res_eq) || !std::isfinite(mu)) {
      summary.termination = QpTermination::kNumericalFailure;
      break;
    }
    if (res_stat <= options_.tol_stationarity && res_eq <= options_.tol_equality &&
        mu <= options_.tol_complementarity) {
      summary.termination = QpTermination::kConverged;
      break;
    }
    if (it >= options_.max_iterations) {
      summary.termination = QpTermination::kMaxIterations;
      break;
    }
    // Condensed weights and the predictor right-hand side (r_C = lam t, lam2 s).
    for (int k = 0; k <= N; ++k) {
      StageWork& w = ws_->st[k];
      const int n = w.nrow, nh = w.nh, ns = w.ns();
      auto al = [n](VecR& v) { return v.head(n).array(); };
      auto hd = [nh](VecR& v) { return v.head(nh).array(); };
      auto sf = [nh, ns](VecR& v) { return v.segment(nh, ns).array(); };
      al(w.w1) = al(w.lam) / al(w.t);
      al(w.rho1) = al(w.lam) * (al(w.r_g) - al(w.t)) / al(w.t);
      hd(w.weff) = hd(w.w1);
      hd(w.reff) = hd(w.rho1);
      hd(w.w2).setZero();
      hd(w.rho2).setZero();
      sf(w.w2) = sf(w.lam2) / sf(w.s);
      sf(w.rho2) = -sf(w.lam2);
      sf(w.weff) = sf(w.w1) * sf(w.w2) / (sf(w.w1) + sf(w.w2));
      sf(w.reff) = sf(w.rho1) - sf(w.w1) * (sf(w.rho1) + sf(w.rho2) - sf(w.r_s)) /
                                    (sf(w.w1) + sf(w.w2));
    }
    if (!factorize(qp)) {
      summary.termination = QpTermination::kNumericalFailure;
      break;
    }
    solve_newton(qp);
    row_deltas(true);
    const double a_aff = std::min(1.0, max_step());
    double mu_aff = 0;
    for (int k = 0; k <= N; ++k) {
      StageWork& w = ws_->st[k];
      const int n = w.nrow, nh = w.nh, ns = w.ns();
      if (n == 0) continue;
      mu_aff += ((w.lam.head(n) + a_aff * w.dlam.head(n)).array() *
                 (w.t.head(n) + a_aff * w.dt.head(n)).array()).sum();
      if (ns > 0)
        mu_aff += ((w.lam2.segment(nh, ns) + a_aff * w.dlam2.segment(nh, ns)).array() *
                   (w.s.segment(nh, ns) + a_aff * w.ds.segment(nh, ns)).array()).sum();
    }
    mu_aff /= mtot;
    const double sigma = mu > 0 ? std::pow(std::clamp(mu_aff / mu, 0.0, 1.0), 3) : 0.0;
    const double target = sigma * mu;
    // Corrector: r_C = lam t + dlam_aff dt_aff - sigma mu.
    for (int k = 0; k <= N; ++k) {
      StageWork& w = ws_->st[k];
      const int n = w.nrow, nh = w.nh, ns = w.ns();
      auto al = [n](VecR& v) { return v.head(n).array(); };
      auto hd = [nh](VecR& v) { return v.head(nh).array(); };
      auto sf = [nh, ns](VecR& v) { return v.segment(nh, ns).array(); };
      al(w.rho1) = (al(w.lam) * (al(w.r_g) - al(w.t)) - al(w.dlam_aff) * al(w.dt_aff) + target) /
                   al(w.t);
      hd(w.reff) = hd(w.rho1);
      sf(w.rho2) = -(sf(w.lam2) * sf(w.s) + sf(w.dlam2_aff) * sf(w.ds_aff) - target) / sf(w.s);
      sf(w.reff) = sf(w.rho1) - sf(w.w1) * (sf(w.rho1) + sf(w.rho2) - sf(w.r_s)) /
                                    (sf(w.w1) + sf(w.w2));
    }
    solve_newton(qp);
    row_deltas(false);
    const double alpha = std::min(1.0, options_.step_fraction * max_step());
    // A non-finite step (lost definiteness at extreme barrier weights) leaves the last
    // iterate in place and reports the failure.
    bool finite = std::isfinite(alpha) && alpha > 0;
    for (int k = 0; k <= N && finite; ++k) {
      const StageWork& w = ws_->st[k];
      const int n = w.nrow;
      // pi_new is the step's multiplier of x_k: stage 0 has none (x_0 is fixed).
      finite = w.dx.allFinite() && w.du.allFinite() && (k == 0 || w.pi_new.allFinite()) &&
               (w.dt.head(n) + w.dlam.head(n) + w.ds.head(n) + w.dlam2.head(n)).allFinite();
    }
    if (!finite) {
      summary.termination = QpTermination::kNumericalFailure;
      break;
    }
    for (int k = 0; k <= N; ++k) {
      StageWork& w = ws_->st[k];
      if (k >= 1) {
        sol->x[k] += alpha * w.dx;
        sol->pi[k] += alpha * (w.pi_new - sol->pi[k]);
      }
      if (k < N) sol->u[k] += alpha * w.du;
      const int n = w.nrow, nh = w.nh, ns = w.ns();
      w.t.head(n) += alpha * w.dt.head(n);
      w.lam.head(n) += alpha * w.dlam.head(n);
      w.s.segment(nh, ns) += alpha * w.ds.segment(nh, ns);
      w.lam2.segment(nh, ns) += alpha * w.dlam2.segment(nh, ns);
    }
  }
  if (summary.termination == QpTermination::kNumericalFailure ||
      summary.termination == QpTermination::kMaxIterations) {
    const double f = options_.acceptable_factor;
    if (summary.stationarity <= f * options_.tol_stationarity &&
        summary.equality <= f * options_.tol_equality &&
        summary.complementarity <= f * options_.tol_complementarity)
      summary.termination = QpTermination::kAcceptable;
  }
  write_multipliers(qp, sol);
  return summary;
}

template <int NX, int NU, int NC, int N>
QpKktResidual OcpQpSolver<NX, NU, NC, N>::kkt_residual(const Qp& qp, const Solution& sol) {
  QpKktResidual r;
  auto comp = [&r](double lam, double margin, double rho) {
    // margin >= 0 where satisfied; for soft rows the slack absorbs the violation.
    r.complementarity = std::max(r.complementarity, std::abs(lam * margin));
    r.complementarity = std::max(r.complementarity, -lam);
    if (rho > 0) r.complementarity = std::max(r.complementarity, lam - rho);
  };
  for (int k = 0; k <= N; ++k) {
    const auto& s = qp.stage[k];
    const VecX& x = sol.x[k];
    const VecU u = k < N ? VecU(sol.u[k]) : VecU(VecU::Zero());
    VecX gx = s.Q * x + s.q;
    VecU gu = VecU::Zero();
    if (k < N) {
      gx.noalias() += s.S.transpose() * u;
      gu = s.S * x + s.R * u + s.r + s.B.transpose() * sol.pi[k + 1];
      gx.noalias() += s.A.transpose() * sol.pi[k + 1];
      const VecX defect = s.A * x + s.B * u + s.b - sol.x[k + 1];
      r.equality = std::max(r.equality, defect.template lpNorm<Eigen::Infinity>());
    }
    if (k >= 1) gx -= sol.pi[k];
    // A soft row g <= h + s: violated (viol > 0) means s = viol and lam = rho; satisfied
    // means s = 0 and lam * (h - g) = 0.
    auto soft = [&comp](double lam, double viol, double rho) {
      if (viol > 0) comp(rho - lam, viol, rho);
      else comp(lam, -viol, rho);
    };
    if (k >= 1)
      for (int j = 0; j < NX; ++j) {
        if (std::isfinite(s.x_upper[j])) {
          gx[j] += sol.lam_x_upper[k][j];
          soft(sol.lam_x_upper[k][j], x[j] - s.x_upper[j], s.x_weight[j]);
        }
        if (std::isfinite(s.x_lower[j])) {
          gx[j] -= sol.lam_x_lower[k][j];
          soft(sol.lam_x_lower[k][j], s.x_lower[j] - x[j], s.x_weight[j]);
        }
      }
    if (k < N)
      for (int j = 0; j < NU; ++j) {
        if (std::isfinite(s.u_upper[j])) {
          const double lam = sol.lam_u_upper[k][j];
          gu[j] += lam;
          r.inequality = std::max(r.inequality, u[j] - s.u_upper[j]);
          comp(lam, std::max(0.0, s.u_upper[j] - u[j]), 0.0);
        }
        if (std::isfinite(s.u_lower[j])) {
          const double lam = sol.lam_u_lower[k][j];
          gu[j] -= lam;
          r.inequality = std::max(r.inequality, s.u_lower[j] - u[j]);
          comp(lam, std::max(0.0, u[j] - s.u_lower[j]), 0.0);
        }
      }
    for (int c = 0; c < s.nc; ++c) {
      const double lam = sol.lam_c[k][c];
      gx.noalias() += lam * s.C.row(c).transpose();
      if (k < N) gu.noalias() += lam * s.D.row(c).transpose();
      double v = s.C.row(c).dot(x);
      if (k < N) v += s.D.row(c).dot(u);
      soft(lam, v - s.d[c], s.d_weight[c]);
    }
    if (k >= 1) r.stationarity = std::max(r.stationarity, gx.template lpNorm<Eigen::Infinity>());
    if (k < N) r.stationarity = std::max(r.stationarity, gu.template lpNorm<Eigen::Infinity>());
  }
  return r;
}

}  // namespace gust::nmpc
