// The NLP of the NMPC (ellipsoid tightening frozen) solved independently with IPOPT
// (C++ TNLP, explicit L1 slacks, exact Hessian, from a hover start) must match
// the fully converged SQP: objective within 1e-6 relative, constraints within 1e-6.
#include <gtest/gtest.h>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>
#include <cstdlib>
#include <map>
#include <set>
#include <vector>

#include "gust/nmpc/nmpc_solver.hpp"

namespace gust::nmpc {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// Variables: x_1..x_N (9 each), u_0..u_{N-1} (4 each), then one slack per soft row.
// Soft rows per stage k >= 1: the corridor halfspaces, then |v_i| <= vmax and
// |roll|, |pitch| <= tilt as 10 one-sided rows.
class NmpcTnlp : public Ipopt::TNLP {
 public:
  // The solver's frozen data of the NLP: tightened offsets, yaw, input and attitude
  // references (NmpcConfig::feed_forward).
  NmpcTnlp(const NmpcConfig& c, const NmpcProblem& p,
           const std::array<Eigen::Matrix<double, kMaxHalfspaces, 1>, kN + 1>& tight,
           const std::array<double, kN + 1>& yaw_ref, const std::array<Input, kN + 1>& u_ref,
           const std::array<Eigen::Vector2d, kN + 1>& att_ref)
      : c_(c), p_(p), tight_(tight), yaw_(yaw_ref), u_ref_(u_ref), att_ref_(att_ref) {
    int s = 0;
    for (int k = 1; k <= kN; ++k) {
      for (int i = 0; i < p.corridor[k].count; ++i) rows_.push_back({k, i, 0.0, s++});
      for (int i = 0; i < 3; ++i) {
        rows_.push_back({k, -1, +1.0, s++, kVel + i});
        rows_.push_back({k, -1, -1.0, s++, kVel + i});
      }
      for (int i : {kRoll, kPitch}) {
        rows_.push_back({k, -1, +1.0, s++, i});
        rows_.push_back({k, -1, -1.0, s++, i});
      }
    }
    hover_ << 0, 0, 0, hover_thrust(c.model, p.nominal_force);
    before_ = p.last_input;
    if (before_[kThrust] == 0) before_[kThrust] = hover_[kThrust];
  }
  std::array<State, kN + 1> x;
  std::array<Input, kN> u;
  double objective = 0;
  bool solved = false;
  int status_ = -1;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = kNx * kN + kNu * kN + static_cast<Index>(rows_.size());
    m = kNx * kN + static_cast<Index>(rows_.size());
    nnz_jac = kN * kNx + (kN - 1) * kNx * kNx + kN * kNx * kNu;
    for (const Row& r : rows_) nnz_jac += (r.halfspace >= 0 ? 3 : 1) + 1;
    hess_pairs();
    nnz_h = static_cast<Index>(pairs_.size());
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = -1e20;
      xu[i] = 1e20;
    }
    const double g = c_.model.gravity;
    for (int k = 0; k < kN; ++k) {
      for (int j = 0; j < 3; ++j) {
        xl[iu(k) + j] = -c_.max_euler_rate;
        xu[iu(k) + j] = c_.max_euler_rate;
      }
      xl[iu(k) + 3] = c_.min_thrust_g * g;
      xu[iu(k) + 3] = c_.max_thrust_g * g;
    }
    for (const Row& r : rows_) xl[is(r)] = 0.0;
    for (Index i = 0; i < kNx * kN; ++i) gl[i] = gu[i] = 0.0;
    for (size_t i = 0; i < rows_.size(); ++i) {
      const Row& r = rows_[i];
      gl[kNx * kN + i] = -1e20;
      gu[kNx * kN + i] = r.halfspace >= 0 ? tight_[r.k][r.halfspace]
                         : r.state >= kRoll ? c_.max_tilt
                                            : c_.max_velocity;
    }
    (void)m;
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* v, bool, Number*, Number*, Index, bool,
                          Number*) override {
    if (!init_x) return false;
    for (Index i = 0; i < n; ++i) v[i] = 0;
    for (int k = 1; k <= kN; ++k)
      for (int j = 0; j < kNx; ++j) v[ix(k) + j] = j < 3 || j == kYaw ? p_.x0[j] : 0.0;
    for (int k = 0; k < kN; ++k) v[iu(k) + 3] = hover_[kThrust];
    for (const Row& r : rows_) v[is(r)] = 0.1;
    return true;
  }
  bool eval_f(Index, const Number* v, bool, Number& f) override {
    f = cost(v, nullptr);
    return true;
  }
  bool eval_grad_f(Index n, const Number* v, bool, Number* g) override {
    for (Index i = 0; i < n; ++i) g[i] = 0;
    cost(v, g);
    return true;
  }
  bool eval_g(Index, const Number* v, bool, Index, Number* g) override {
    for (int k = 0; k < kN; ++k) {
      const State f = rk4_step(c_.model, state(v, k), input(v, k), p_.nominal_force);
      for (int j = 0; j < kNx; ++j) g[kNx * k + j] = v[ix(k + 1) + j] - f[j];
    }
    for (size_t i = 0; i < rows_.size(); ++i) {
      const Row& r = rows_[i];
      const State xs = state(v, r.k);
      const double val = r.halfspace >= 0
                             ? p_.corridor[r.k].halfspaces[r.halfspace].normal.dot(xs.head<3>())
                             : r.sign * xs[r.state];
      g[kNx * kN + i] = val - v[is(r)];
    }
    return true;
  }
  bool eval_jac_g(Index, const Number* v, bool, Index, Index, Index* irow, Index* jcol,
                  Number* values) override {
    Index e = 0;
    auto put = [&](Index r, Index c, double val) {
      if (values) values[e] = val;
      else {
        irow[e] = r;
        jcol[e] = c;
      }
      ++e;
    };
    for (int k = 0; k < kN; ++k) {
      MatA a;
      MatB b;
      if (values) rk4_step(c_.model, state(v, k), input(v, k), p_.nominal_force, &a, &b);
      for (int j = 0; j < kNx; ++j) put(kNx * k + j, ix(k + 1) + j, 1.0);
      if (k >= 1)
        for (int i = 0; i < kNx; ++i)
          for (int j = 0; j < kNx; ++j) put(kNx * k + i, ix(k) + j, values ? -a(i, j) : 0.0);
      for (int i = 0; i < kNx; ++i)
        for (int j = 0; j < kNu; ++j) put(kNx * k + i, iu(k) + j, values ? -b(i, j) : 0.0);
    }
    for (size_t i = 0; i < rows_.size(); ++i) {
      const Row& r = rows_[i];
      const Index row = kNx * kN + static_cast<Index>(i);
      if (r.halfspace >= 0) {
        const Eigen::Vector3d& n = p_.corridor[r.k].halfspaces[r.halfspace].normal;
        for (int j = 0; j < 3; ++j) put(row, ix(r.k) + j, n[j]);
      } else {
        put(row, ix(r.k) + r.state, r.sign);
      }
      put(row, is(r), -1.0);
    }
    return true;
  }
  // Exact Hessian of the Lagrangian: the cost's (constant) plus the dynamics' curvature
  // sum_i lambda_i (-d2 F_i), the latter by central differences of the exact RK4
  // Jacobians (accuracy only affects IPOPT's convergence speed, not its solution).
  bool eval_h(Index, const Number* v, bool, Number sigma, Index, const Number* lambda, bool,
              Index, Index* irow, Index* jcol, Number* values) override {
    if (!values) {
      for (size_t e = 0; e < pairs_.size(); ++e) {
        irow[e] = pairs_[e].first;
        jcol[e] = pairs_[e].second;
      }
      return true;
    }
    std::map<std::pair<Index, Index>, double> h;
    auto add = [&h](Index a, Index b, double val) {
      h[{std::max(a, b), std::min(a, b)}] += val;
    };
    const CostWeights& w = p_.path_end_in_horizon ? c_.near_goal : c_.weights;
    for (int k = 0; k < kN; ++k)
      for (int j = 0; j < kNu; ++j) {
        add(iu(k), iu(k), 0);
        add(iu(k) + j, iu(k) + j, sigma * 2 * (w.input[j] + w.rate[j]));
        if (k >= 1) {
          add(iu(k - 1) + j, iu(k - 1) + j, sigma * 2 * w.rate[j]);
          add(iu(k) + j, iu(k - 1) + j, -sigma * 2 * w.rate[j]);
        }
      }
    for (int k = 1; k <= kN; ++k) {
      const bool term = k == kN;
      const double wp = term ? w.terminal_position : w.position;
      const double wy = term ? w.terminal_yaw : w.yaw;
      const double wv = term ? (p_.path_end_in_horizon ? w.terminal_velocity : 0.0) : w.velocity;
      for (int j = 0; j < 3; ++j) {
        add(ix(k) + kPos + j, ix(k) + kPos + j, sigma * 2 * wp);
        add(ix(k) + kVel + j, ix(k) + kVel + j, sigma * 2 * wv);
      }
      add(ix(k) + kYaw, ix(k) + kYaw, sigma * 2 * wy);
      add(ix(k) + kRoll, ix(k) + kRoll, sigma * 2 * w.attitude);
      add(ix(k) + kPitch, ix(k) + kPitch, sigma * 2 * w.attitude);
    }
    for (int k = 0; k < kN; ++k) {
      const State lam = Eigen::Map<const State>(lambda + kNx * k);
      auto grad = [&](const State& xs, const Input& us) {
        MatA a;
        MatB b;
        rk4_step(c_.model, xs, us, p_.nominal_force, &a, &b);
        Eigen::Matrix<double, kNx + kNu, 1> gz;
        gz.head<kNx>() = -a.transpose() * lam;
        gz.tail<kNu>() = -b.transpose() * lam;
        return gz;
      };
      const State xs = state(v, k);
      const Input us = input(v, k);
      const double eps = 1e-5;
      const int first = k == 0 ? kNx : 0;  // x_0 is data
      for (int d = first; d < kNx + kNu; ++d) {
        State xp = xs, xm = xs;
        Input up = us, um = us;
        if (d < kNx) {
          xp[d] += eps;
          xm[d] -= eps;
        } else {
          up[d - kNx] += eps;
          um[d - kNx] -= eps;
        }
        const Eigen::Matrix<double, kNx + kNu, 1> col = (grad(xp, up) - grad(xm, um)) / (2 * eps);
        const Index jd = d < kNx ? ix(k) + d : iu(k) + d - kNx;
        for (int r = first; r < kNx + kNu; ++r) {
          const Index ir = r < kNx ? ix(k) + r : iu(k) + r - kNx;
          if (ir >= jd) add(ir, jd, 0.5 * col[r]);
          if (jd >= ir) add(jd, ir, 0.5 * col[r]);
        }
      }
    }
    for (size_t e = 0; e < pairs_.size(); ++e) {
      const auto it = h.find(pairs_[e]);
      values[e] = it == h.end() ? 0.0 : it->second;
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index, const Number* v, const Number*,
                         const Number*, Index, const Number*, const Number*, Number obj,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    status_ = static_cast<int>(status);
    solved = status == Ipopt::SUCCESS;
    objective = obj;
    for (int k = 0; k <= kN; ++k) x[k] = state(v, k);
    for (int k = 0; k < kN; ++k) u[k] = input(v, k);
  }

 private:
  struct Row {
    int k;
    int halfspace;  // >= 0: corridor row; -1: state bound row
    double sign;
    int slack;
    int state = 0;
  };
  void hess_pairs() {
    std::set<std::pair<Index, Index>> p;
    for (int k = 0; k < kN; ++k) {
      std::vector<Index> idx;
      if (k >= 1)
        for (int j = 0; j < kNx; ++j) idx.push_back(ix(k) + j);
      for (int j = 0; j < kNu; ++j) idx.push_back(iu(k) + j);
      for (Index a : idx)
        for (Index b : idx) if (a >= b) p.insert({a, b});
      if (k >= 1)
        for (int j = 0; j < kNu; ++j) p.insert({iu(k) + j, iu(k - 1) + j});
    }
    for (int j = 0; j < kNx; ++j) p.insert({ix(kN) + j, ix(kN) + j});
    pairs_.assign(p.begin(), p.end());
  }
  std::vector<std::pair<Index, Index>> pairs_;
  static Index ix(int k) { return kNx * (k - 1); }
  static Index iu(int k) { return kNx * kN + kNu * k; }
  Index is(const Row& r) const { return kNx * kN + kNu * kN + r.slack; }
  State state(const Number* v, int k) const {
    if (k == 0) return p_.x0;
    return Eigen::Map<const State>(v + ix(k));
  }
  Input input(const Number* v, int k) const { return Eigen::Map<const Input>(v + iu(k)); }
  // The NLP objective of NmpcConfig's comment, slacks explicit; adds its gradient to g.
  double cost(const Number* v, Number* g) const {
    const CostWeights& w = p_.path_end_in_horizon ? c_.near_goal : c_.weights;
    double f = 0;
    for (int k = 0; k < kN; ++k) {
      const Input uk = input(v, k);
      const Input prev = k == 0 ? before_ : input(v, k - 1);
      for (int j = 0; j < kNu; ++j) {
        const double dref = k == 0 ? 0.0 : u_ref_[k][j] - u_ref_[k - 1][j];
        const double d = uk[j] - u_ref_[k][j], r = uk[j] - prev[j] - dref;
        f += w.input[j] * d * d + w.rate[j] * r * r;
        if (g) {
          g[iu(k) + j] += 2 * w.input[j] * d + 2 * w.rate[j] * r;
          if (k >= 1) g[iu(k - 1) + j] -= 2 * w.rate[j] * r;
        }
      }
    }
    for (int k = 1; k <= kN; ++k) {
      const bool term = k == kN;
      const State xs = state(v, k);
      const double wp = term ? w.terminal_position : w.position;
      const double wy = term ? w.terminal_yaw : w.yaw;
      const double wv = term ? (p_.path_end_in_horizon ? w.terminal_velocity : 0.0) : w.velocity;
      for (int j = 0; j < 3; ++j) {
        const double dp = xs[kPos + j] - p_.reference[k].position[j];
        const double dv = xs[kVel + j] - p_.reference[k].velocity[j];
        f += wp * dp * dp + wv * dv * dv;
        if (g) {
          g[ix(k) + kPos + j] += 2 * wp * dp;
          g[ix(k) + kVel + j] += 2 * wv * dv;
        }
      }
      const double dy = xs[kYaw] - yaw_[k];
      f += wy * dy * dy;
      if (g) g[ix(k) + kYaw] += 2 * wy * dy;
      for (int j = 0; j < 2; ++j) {
        const double da = xs[kRoll + j] - att_ref_[k][j];
        f += w.attitude * da * da;
        if (g) g[ix(k) + kRoll + j] += 2 * w.attitude * da;
      }
    }
    for (const Row& r : rows_) {
      const double rho = r.halfspace >= 0 ? c_.corridor_penalty : c_.state_penalty;
      f += rho * v[is(r)];
      if (g) g[is(r)] += rho;
    }
    return f;
  }

  const NmpcConfig& c_;
  const NmpcProblem& p_;
  const std::array<Eigen::Matrix<double, kMaxHalfspaces, 1>, kN + 1>& tight_;
  const std::array<double, kN + 1>& yaw_;
  const std::array<Input, kN + 1>& u_ref_;
  const std::array<Eigen::Vector2d, kN + 1>& att_ref_;
  std::vector<Row> rows_;
  Input hover_, before_;
};

TEST(NmpcIpopt, ConvergedSqpMatchesIpoptOnTheSameNlp) {
  NmpcConfig config;
  config.weights.attitude = 3.0;  // every cost term on, the attitude one too
  // KKT inf-norm; with corridor multipliers at the L1 weight (2000) the QP's round-off
  // floor of the NLP residual is ~5e-8.
  config.sqp_tolerance = 1e-7;
  // Violated rows put multipliers ~2000 on the dynamics, whose curvature the Gauss-Newton
  // Hessian leaves out: the SQP converges linearly and slowly here.
  config.sqp_max_iterations = 400;
  NmpcSolver solver(config);
  NmpcProblem p;
  p.x0.segment<3>(kPos) << 0, 0, 1;
  p.x0.segment<3>(kVel) << 0.8, -0.2, 0.1;
  p.x0[kYaw] = 0.3;
  p.last_input << 0.1, -0.1, 0.0, 9.5;
  p.nominal_force << 0.5, -0.8, 0.1;
  for (int k = 0; k <= kN; ++k) {
    // The reference leaves the tightened corridor on y (a softened, violated row) while
    // another halfspace is active.
    p.reference[k].position << 0.07 * k, 0.03 * k, 1.0 + 0.01 * k;
    p.reference[k].velocity << 1.4, 0.6, 0.2;
    p.reference[k].acceleration << 0.4 * std::sin(0.3 * k), -0.5, 0.2;  // the feed-forward
    p.reference[k].yaw = 0.4;
    StagePolytope& c = p.corridor[k];
    c.count = 5;
    c.halfspaces[0] = {Eigen::Vector3d(0, 1, 0), 0.6};
    c.halfspaces[1] = {Eigen::Vector3d(0, -1, 0), 0.6};
    c.halfspaces[2] = {Eigen::Vector3d(1, 1, 0).normalized(), 1.2};
    c.halfspaces[3] = {Eigen::Vector3d(0, 0, 1), 1.8};
    c.halfspaces[4] = {Eigen::Vector3d(0, 0, -1), -0.4};
    // Stages 8..10 are infeasible (y >= 0.9 and y <= 0.6): softened, violated.
    if (k >= 8 && k <= 10) c.halfspaces[1] = {Eigen::Vector3d(0, -1, 0), -0.9};
  }
  NmpcPrediction pred;
  const NmpcSummary s = solver.solve_converged(p, &pred);
  ASSERT_EQ(s.termination, NmpcTermination::kConverged) << s.message << " kkt " << s.kkt_residual << " it " << s.sqp_iterations;

  Ipopt::SmartPtr<NmpcTnlp> nlp =
      new NmpcTnlp(config, p, solver.tightened_offsets(), solver.yaw_reference(), solver.input_reference(),
                   solver.attitude_reference());
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", 1e-11);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-10);
  app->Options()->SetIntegerValue("max_iter", 3000);
  // IPOPT relaxes bounds by 1e-8 by default: with ~300 slacks of weight 2000 that alone
  // would shift the objective by 6e-3.
  app->Options()->SetNumericValue("bound_relax_factor", 0.0);
  app->Options()->SetIntegerValue("print_level", std::getenv("IPOPT_PRINT") ? 5 : 0);
  app->Options()->SetStringValue("sb", "yes");
  ASSERT_EQ(app->Initialize(), Ipopt::Solve_Succeeded);
  app->OptimizeTNLP(nlp);
  ASSERT_TRUE(nlp->solved) << "IPOPT status " << nlp->status_;

  std::array<Input, kN> u;
  for (int k = 0; k < kN; ++k) u[k] = pred.u[k];
  const double j_sqp = solver.objective(p, pred.x, u);
  EXPECT_NEAR(j_sqp, s.objective, 1e-12 * std::abs(j_sqp));
  EXPECT_LT(std::abs(j_sqp - nlp->objective) / std::abs(nlp->objective), 1e-6)
      << "SQP " << j_sqp << " IPOPT " << nlp->objective;
  // Constraints: dynamics gaps, input bounds, and the same worst corridor violation.
  double worst_ipopt = 0, worst_sqp = 0;
  for (int k = 1; k <= kN; ++k)
    for (int i = 0; i < p.corridor[k].count; ++i) {
      const Halfspace& h = p.corridor[k].halfspaces[i];
      const double b = solver.tightened_offsets()[k][i];
      worst_ipopt = std::max(worst_ipopt, h.normal.dot(nlp->x[k].head<3>()) - b);
      worst_sqp = std::max(worst_sqp, h.normal.dot(pred.x[k].head<3>()) - b);
    }
  EXPECT_GT(worst_sqp, 1e-3);  // the softened case is exercised
  EXPECT_NEAR(worst_sqp, worst_ipopt, 1e-6);
  EXPECT_LT(s.defect, 1e-6);
  double du = 0;
  for (int k = 0; k < kN; ++k) du = std::max(du, (pred.u[k] - nlp->u[k]).lpNorm<Eigen::Infinity>());
  EXPECT_LT(du, 1e-4);
}

}  // namespace
}  // namespace gust::nmpc
