// The interior-point OCP QP solver against an independent dense KKT solve: from the
// solver's answer only the active set is taken (which rows are at their bound, which
// soft rows are violated); the dense equality-constrained KKT system of that active set
// is solved directly and must (1) reproduce the primal solution and (2) certify
// optimality on its own: multipliers in range and every other row on its right side.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>
#include <vector>

#include "gust/nmpc/ocp_qp.hpp"

namespace gust::nmpc {
namespace {

template <int NX, int NU, int NC, int N>
OcpQp<NX, NU, NC, N> random_qp(std::mt19937& rng, int nc, bool infeasible_rows,
                               bool lifted = false) {
  using Qp = OcpQp<NX, NU, NC, N>;
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Qp qp;
  for (int i = 0; i < NX; ++i) qp.x0[i] = g(rng);
  for (int k = 0; k <= N; ++k) {
    auto& s = qp.stage[k];
    for (int i = 0; i < NX; ++i)
      for (int j = 0; j < NX; ++j) s.A(i, j) = (i == j ? 1.0 : 0.0) + 0.1 * g(rng);
    for (int i = 0; i < NX; ++i)
      for (int j = 0; j < NU; ++j) s.B(i, j) = 0.3 * g(rng);
    for (int i = 0; i < NX; ++i) s.b[i] = 0.1 * g(rng);
    if (lifted) {
      // The NMPC's input-rate lifting: the last NU states copy the previous input.
      s.A.template rightCols<NU>().setZero();
      s.A.template bottomRows<NU>().setZero();
      s.B.template bottomRows<NU>().setIdentity();
      s.b.template tail<NU>().setZero();
    }
    Eigen::Matrix<double, NX + NU, NX + NU> l;
    for (int i = 0; i < NX + NU; ++i)
      for (int j = 0; j < NX + NU; ++j) l(i, j) = g(rng);
    Eigen::Matrix<double, NX + NU, NX + NU> h = 0.2 * l.transpose() * l;
    h.diagonal().array() += 0.1;
    s.Q = h.template topLeftCorner<NX, NX>();
    s.S = h.template bottomLeftCorner<NU, NX>();
    s.R = h.template bottomRightCorner<NU, NU>();
    for (int i = 0; i < NX; ++i) s.q[i] = g(rng);
    for (int i = 0; i < NU; ++i) s.r[i] = g(rng);
    for (int i = 0; i < NU; ++i) {
      s.u_lower[i] = -0.3 - 0.5 * u01(rng);
      s.u_upper[i] = 0.3 + 0.5 * u01(rng);
      if (u01(rng) < 0.2) s.u_upper[i] = kInf;
    }
    for (int i = 0; i < NX; ++i) {
      if (u01(rng) < 0.5) s.x_lower[i] = -1.0 - u01(rng);
      if (u01(rng) < 0.5) s.x_upper[i] = 1.0 + u01(rng);
      s.x_weight[i] = 5.0 + 20.0 * u01(rng);
    }
    s.nc = nc;
    for (int c = 0; c < nc; ++c) {
      for (int j = 0; j < NX; ++j) s.C(c, j) = g(rng);
      for (int j = 0; j < NU; ++j) s.D(c, j) = 0.3 * g(rng);
      s.d[c] = 0.5 + u01(rng);
      s.d_weight[c] = 5.0 + 20.0 * u01(rng);
    }
    if (infeasible_rows && nc >= 2) {
      // Rows 0 and 1 contradict each other: c x <= -0.5 and -c x <= -0.5.
      s.C.row(1) = -s.C.row(0);
      s.D.row(1) = -s.D.row(0);
      s.d[0] = -0.5;
      s.d[1] = -0.5;
    }
  }
  return qp;
}

// Dense check of the active set read from `sol`. Returns the worst deviations.
template <int NX, int NU, int NC, int N>
struct DenseCheck {
  double primal_diff = 0;     // |z_dense - z_ipm|_inf
  double min_multiplier = 0;  // most negative multiplier (>= -tol expected)
  double max_over_rho = 0;    // soft multipliers above their weight
  double worst_inactive = 0;  // inactive rows' violation of their side
  int active = 0, violated = 0;
};

template <int NX, int NU, int NC, int N>
DenseCheck<NX, NU, NC, N> dense_check(const OcpQp<NX, NU, NC, N>& qp,
                                      const OcpQpSolution<NX, NU, NC, N>& sol) {
  // z = [u_0, x_1, u_1, ..., x_{N-1}, u_{N-1}, x_N]
  constexpr int nz = N * NU + N * NX;
  auto xo = [](int k) { return NU + (k - 1) * (NX + NU); };  // offset of x_k, k >= 1
  auto uo = [](int k) { return k * (NX + NU); };             // offset of u_k
  struct Row {
    Eigen::VectorXd g;
    double h;
    double lam;
    double rho;
    bool soft;
    double slack;
  };
  std::vector<Row> rows;
  auto add = [&](Eigen::VectorXd g, double h, double lam, double rho, bool soft,
                 double slack = 0) { rows.push_back({std::move(g), h, lam, rho, soft, slack}); };
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nz, nz);
  Eigen::VectorXd grad = Eigen::VectorXd::Zero(nz);
  Eigen::MatrixXd E = Eigen::MatrixXd::Zero(N * NX, nz);
  Eigen::VectorXd e = Eigen::VectorXd::Zero(N * NX);
  for (int k = 0; k <= N; ++k) {
    const auto& s = qp.stage[k];
    if (k >= 1) {
      H.block(xo(k), xo(k), NX, NX) += s.Q;
      grad.segment(xo(k), NX) += s.q;
    }
    if (k < N) {
      H.block(uo(k), uo(k), NU, NU) += s.R;
      grad.segment(uo(k), NU) += s.r;
      if (k >= 1) {
        H.block(uo(k), xo(k), NU, NX) += s.S;
        H.block(xo(k), uo(k), NX, NU) += s.S.transpose();
      } else {
        grad.segment(uo(0), NU) += s.S * qp.x0;
      }
      // x_{k+1} - A x_k - B u_k = b
      E.block(k * NX, xo(k + 1), NX, NX).setIdentity();
      E.block(k * NX, uo(k), NX, NU) = -s.B;
      e.segment(k * NX, NX) = s.b;
      if (k >= 1) E.block(k * NX, xo(k), NX, NX) = -s.A;
      else e.segment(0, NX) += s.A * qp.x0;
    }
    if (k >= 1)
      for (int j = 0; j < NX; ++j) {
        Eigen::VectorXd gv = Eigen::VectorXd::Zero(nz);
        gv[xo(k) + j] = 1.0;
        if (std::isfinite(s.x_upper[j])) add(gv, s.x_upper[j], sol.lam_x_upper[k][j], s.x_weight[j], true, sol.slack_x_upper[k][j]);
        if (std::isfinite(s.x_lower[j])) add(-gv, -s.x_lower[j], sol.lam_x_lower[k][j], s.x_weight[j], true, sol.slack_x_lower[k][j]);
      }
    if (k < N)
      for (int j = 0; j < NU; ++j) {
        Eigen::VectorXd gv = Eigen::VectorXd::Zero(nz);
        gv[uo(k) + j] = 1.0;
        if (std::isfinite(s.u_upper[j])) add(gv, s.u_upper[j], sol.lam_u_upper[k][j], 0, false);
        if (std::isfinite(s.u_lower[j])) add(-gv, -s.u_lower[j], sol.lam_u_lower[k][j], 0, false);
      }
    for (int c = 0; c < s.nc; ++c) {
      Eigen::VectorXd gv = Eigen::VectorXd::Zero(nz);
      double h = s.d[c];
      if (k >= 1) gv.segment(xo(k), NX) = s.C.row(c).transpose();
      else h -= s.C.row(c).dot(qp.x0);
      if (k < N) gv.segment(uo(k), NU) = s.D.row(c).transpose();
      add(gv, h, sol.lam_c[k][c], s.d_weight[c], true, sol.slack_c[k][c]);
    }
  }
  // Classify each row by which member of its complementarity pairs is the larger:
  // violated (slack s > rho - lam: lam = rho, a linear cost rho g'z), inactive (margin
  // h + s - g'z > lam), else active (an equality g'z = h).
  Eigen::VectorXd z_ipm(nz);
  for (int k = 0; k < N; ++k) z_ipm.segment(uo(k), NU) = sol.u[k];
  for (int k = 1; k <= N; ++k) z_ipm.segment(xo(k), NX) = sol.x[k];
  std::vector<int> active;
  std::vector<int> kind(rows.size(), 0);  // 0 inactive, 1 active, 2 violated
  DenseCheck<NX, NU, NC, N> out;
  for (size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    const double margin = r.h + r.slack - r.g.dot(z_ipm);
    if (r.soft && r.slack > r.rho - r.lam) {
      kind[i] = 2;
      grad += r.rho * r.g;
      ++out.violated;
    } else if (r.lam > margin) {
      kind[i] = 1;
      active.push_back(static_cast<int>(i));
    }
  }
  out.active = static_cast<int>(active.size());
  const int na = static_cast<int>(active.size());
  const int ne = N * NX + na;
  Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(nz + ne, nz + ne);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(nz + ne);
  kkt.topLeftCorner(nz, nz) = H;
  kkt.block(0, nz, nz, N * NX) = E.transpose();
  kkt.block(nz, 0, N * NX, nz) = E;
  rhs.head(nz) = -grad;
  rhs.segment(nz, N * NX) = e;
  for (int a = 0; a < na; ++a) {
    const Row& r = rows[active[a]];
    kkt.block(0, nz + N * NX + a, nz, 1) = r.g;
    kkt.block(nz + N * NX + a, 0, 1, nz) = r.g.transpose();
    rhs[nz + N * NX + a] = r.h;
  }
  const Eigen::VectorXd solution = kkt.fullPivLu().solve(rhs);
  const Eigen::VectorXd z = solution.head(nz);
  out.primal_diff = (z - z_ipm).lpNorm<Eigen::Infinity>();
  for (int a = 0; a < na; ++a) {
    const Row& r = rows[active[a]];
    const double mult = solution[nz + N * NX + a];
    out.min_multiplier = std::min(out.min_multiplier, mult);
    if (r.soft) out.max_over_rho = std::max(out.max_over_rho, mult - r.rho);
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const double v = rows[i].g.dot(z) - rows[i].h;
    if (kind[i] == 0) out.worst_inactive = std::max(out.worst_inactive, v);
    if (kind[i] == 2) out.worst_inactive = std::max(out.worst_inactive, -v);
  }
  return out;
}

template <int NX, int NU, int NC, int N>
void check_random_qps(int trials, int nc, bool infeasible_rows, unsigned seed,
                      bool lifted = false) {
  std::mt19937 rng(seed);
  // Tight complementarity so that weakly active rows (lam and margin both small) are
  // resolved to ~sqrt(mu) in the primal.
  QpOptions options;
  options.tol_stationarity = 1e-7;
  options.tol_complementarity = 1e-11;
  OcpQpSolver<NX, NU, NC, N> solver(options);
  OcpQpSolution<NX, NU, NC, N> sol;
  int total_active = 0, total_violated = 0;
  for (int t = 0; t < trials; ++t) {
    const auto qp = random_qp<NX, NU, NC, N>(rng, nc, infeasible_rows, lifted);
    const QpSummary summary = solver.solve(qp, &sol);
    ASSERT_TRUE(summary.usable()) << "trial " << t << ": " << to_string(summary.termination);
    EXPECT_LT(summary.iterations, 40);
    const auto check = dense_check(qp, sol);
    EXPECT_LT(check.primal_diff, 1e-5) << "trial " << t;
    EXPECT_GT(check.min_multiplier, -1e-5) << "trial " << t;
    EXPECT_LT(check.max_over_rho, 1e-6) << "trial " << t;
    EXPECT_LT(check.worst_inactive, 1e-6) << "trial " << t;
    const QpKktResidual kkt = OcpQpSolver<NX, NU, NC, N>::kkt_residual(qp, sol);
    EXPECT_LT(kkt.max(), 1e-6) << "trial " << t;
    total_active += check.active;
    total_violated += check.violated;
  }
  // The generator must exercise active bounds (and violated soft rows when asked).
  EXPECT_GT(total_active, trials);
  if (infeasible_rows) {
    EXPECT_GE(total_violated, trials);
  }
}

TEST(OcpQpSolver, SmallRandomQpsMatchDenseKkt) { check_random_qps<3, 2, 4, 5>(30, 3, false, 11); }

TEST(OcpQpSolver, SmallRandomQpsWithContradictingSoftRowsMatchDenseKkt) {
  check_random_qps<3, 2, 4, 5>(30, 4, true, 12);
}

TEST(OcpQpSolver, NmpcSizedRandomQpsMatchDenseKkt) {
  // The NMPC's sizes: 13 states (9 + previous input), 4 inputs, 16 rows, N = 20.
  check_random_qps<13, 4, 16, 20>(4, 16, true, 13);
}

TEST(OcpQpSolver, LiftedInputRateStructureMatchesDenseKkt) {
  // A = [Ad 0; 0 0], B = [Bd; I] takes the reduced Riccati path.
  check_random_qps<5, 2, 4, 6>(30, 4, true, 16, true);
  check_random_qps<13, 4, 16, 20>(3, 16, true, 17, true);
}

TEST(OcpQpSolver, UnconstrainedQpIsOneRiccatiSolve) {
  std::mt19937 rng(14);
  auto qp = random_qp<4, 2, 2, 6>(rng, 0, false);
  for (auto& s : qp.stage) {
    s.u_lower.setConstant(-kInf);
    s.u_upper.setConstant(kInf);
    s.x_lower.setConstant(-kInf);
    s.x_upper.setConstant(kInf);
  }
  OcpQpSolver<4, 2, 2, 6> solver;
  OcpQpSolution<4, 2, 2, 6> sol;
  const QpSummary summary = solver.solve(qp, &sol);
  EXPECT_EQ(summary.termination, QpTermination::kConverged);
  EXPECT_LE(summary.iterations, 1);
  EXPECT_LT(dense_check(qp, sol).primal_diff, 1e-9);
}

TEST(OcpQpSolver, NanDataIsReportedNotHidden) {
  std::mt19937 rng(15);
  auto qp = random_qp<3, 2, 4, 5>(rng, 2, false);
  qp.stage[2].q[1] = std::numeric_limits<double>::quiet_NaN();
  OcpQpSolver<3, 2, 4, 5> solver;
  OcpQpSolution<3, 2, 4, 5> sol;
  const QpSummary summary = solver.solve(qp, &sol);
  EXPECT_EQ(summary.termination, QpTermination::kNumericalFailure);
  EXPECT_FALSE(summary.usable());
}

}  // namespace
}  // namespace gust::nmpc
