#include "gust/nmpc/frs.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>

#include "gust/core/math.hpp"

namespace gust::nmpc {

namespace {
constexpr int kTaylorDegree = 10;
constexpr double kTaylorNorm = 0.5;  // ||Gamma h||_1 bound of the series
constexpr int kMaxDoublings = 30;
}  // namespace

void closed_loop_step(const MatA& gamma, double t, MatA* expm, std::array<MatA, 3>* gram) {
  const double norm = gamma.cwiseAbs().colwise().sum().maxCoeff() * t;
  int j = 0;
  if (norm > kTaylorNorm)
    j = std::min(kMaxDoublings, static_cast<int>(std::ceil(std::log2(norm / kTaylorNorm))));
  const double h = t / std::ldexp(1.0, j);
  // Scaled powers T_n = (Gamma h)^n / n!: E = sum T_n; the force columns of T_n give
  // phi_i(s h) = sum_n s^n T_n d_i, so G_i(h) = h * sum_{m,n} T_m d_i (T_n d_i)' / (m+n+1).
  const MatA gh = gamma * h;
  MatA term = MatA::Identity();
  MatA e = MatA::Identity();
  constexpr int kTerms = kTaylorDegree + 1;
  Eigen::Matrix<double, kNx, 3 * kTerms> v;  // [T_0 D, T_1 D, ...]
  v.leftCols<3>() = term.middleCols<3>(kVel);
  for (int n = 1; n <= kTaylorDegree; ++n) {
    term = (gh.lazyProduct(term) / static_cast<double>(n)).eval();  // term aliases
    e += term;
    v.middleCols<3>(3 * n) = term.middleCols<3>(kVel);
  }
  Eigen::Matrix<double, kTerms, kTerms> hilbert;
  for (int m = 0; m < kTerms; ++m)
    for (int n = 0; n < kTerms; ++n) hilbert(m, n) = h / static_cast<double>(m + n + 1);
  for (int i = 0; i < 3; ++i) {
    Eigen::Matrix<double, kNx, kTerms> vi;
    for (int n = 0; n < kTerms; ++n) vi.col(n) = v.col(3 * n + i);
    const Eigen::Matrix<double, kNx, kTerms> vc = vi.lazyProduct(hilbert);
    (*gram)[i] = vc.lazyProduct(vi.transpose());
  }
  for (int d = 0; d < j; ++d) {
    for (int i = 0; i < 3; ++i) {
      const MatA eg = e.lazyProduct((*gram)[i]);
      (*gram)[i] += eg.lazyProduct(e.transpose());
    }
    e = e.lazyProduct(e).eval();
  }
  for (int i = 0; i < 3; ++i) (*gram)[i] = 0.5 * ((*gram)[i] + (*gram)[i].transpose()).eval();
  *expm = e;
}

template <int D, std::size_t M>
Eigen::Matrix<double, D, D> minkowski_sum(const std::array<Eigen::Matrix<double, D, D>, M>& q) {
  double sum_root = 0;
  Eigen::Matrix<double, D, D> acc = Eigen::Matrix<double, D, D>::Zero();
  for (const auto& qi : q) {
    const double tr = qi.trace();
    if (!(tr > 0)) continue;
    const double root = std::sqrt(tr);
    sum_root += root;
    acc += qi / root;
  }
  return sum_root * acc;
}
template MatA minkowski_sum<kNx, 4>(const std::array<MatA, 4>&);
template MatA minkowski_sum<kNx, 3>(const std::array<MatA, 3>&);
template MatA minkowski_sum<kNx, 2>(const std::array<MatA, 2>&);

Mat3 minkowski_sum(const Mat3& a, const Mat3& b) {
  return minkowski_sum<3, 2>(std::array<Mat3, 2>{a, b});
}

FrsPropagator::FrsPropagator(const FrsOptions& options, const ModelParams& model)
    : options_(options), model_(model) {}

void FrsPropagator::compute(const std::array<State, kN + 1>& x, const std::array<Input, kN + 1>& u,
                            const std::array<MatA, kN>& a, const std::array<MatB, kN>& b,
                            SafeEllipsoids* out) const {
  compute(x, u, a, b, Eigen::Vector3d::Constant(options_.disturbance_bound), out);
}

void FrsPropagator::compute(const std::array<State, kN + 1>& x, const std::array<Input, kN + 1>& u,
                            const std::array<MatA, kN>& a, const std::array<MatB, kN>& b,
                            const Eigen::Vector3d& disturbance_bound, SafeEllipsoids* out) const {
  // Time-varying LQR on the discrete linearisation, terminal cost from a few Riccati
  // iterations at the last stage.
  const MatA qw = options_.lqr_state_weight.asDiagonal();
  const Eigen::Matrix4d rw = options_.lqr_input_weight.asDiagonal();
  MatA p = qw;
  auto riccati = [&](const MatA& ak, const MatB& bk, MatK* k) {
    const MatB pb = p.lazyProduct(bk);
    const MatA pa = p.lazyProduct(ak);
    const Eigen::Matrix4d re = rw + bk.transpose().lazyProduct(pb);
    const Eigen::LLT<Eigen::Matrix4d> llt(re);
    const MatK bpa = bk.transpose().lazyProduct(pa);
    const MatK gain = -llt.solve(bpa);
    p = qw + ak.transpose().lazyProduct(pa) + bpa.transpose().lazyProduct(gain);
    p = 0.5 * (p + p.transpose()).eval();
    if (k) *k = gain;
  };
  for (int i = 0; i < options_.terminal_iterations; ++i) riccati(a[kN - 1], b[kN - 1], nullptr);
  for (int k = kN - 1; k >= 0; --k) riccati(a[k], b[k], &out->gain[k]);

  const Eigen::Vector3d wm2 = disturbance_bound.cwiseAbs2();
  const double r0 = options_.initial_radius;
  const Eigen::Vector3d body(options_.body_radius * options_.body_radius,
                             options_.body_radius * options_.body_radius,
                             options_.body_half_height * options_.body_half_height);
  out->error_set[0] = MatA::Identity() * (r0 * r0);
  MatA accumulated = out->error_set[0];  // kAccumulator: Q0_k, kept before the map
  for (int k = 0; k < kN; ++k) {
    MatA ac;
    MatB bc;
    dynamics_jacobians(model_, x[k], u[k], &ac, &bc);
    out->gamma[k] = ac + bc * out->gain[k];
    MatA phi;
    std::array<MatA, 3> w;
    closed_loop_step(out->gamma[k], model_.ts, &phi, &w);
    for (int i = 0; i < 3; ++i) w[i] *= model_.ts * wm2[i];
    if (options_.propagation == FrsPropagation::kExact) {
      const MatA pe = phi.lazyProduct(out->error_set[k]);
      const MatA mapped = pe.lazyProduct(phi.transpose());
      out->error_set[k + 1] = minkowski_sum<kNx, 4>({mapped, w[0], w[1], w[2]});
    } else {
      // Released scheme: the disturbance sets pulled back by e^{-Gamma ts} and summed
      // before the map; only the current stage's map is applied.
      const MatA phi_inv = phi.partialPivLu().inverse();
      std::array<MatA, 3> x_i;
      for (int i = 0; i < 3; ++i) x_i[i] = phi_inv * w[i] * phi_inv.transpose();
      accumulated = minkowski_sum<kNx, 2>({accumulated, minkowski_sum<kNx, 3>(x_i)});
      out->error_set[k + 1] = phi * accumulated * phi.transpose();
    }
  }
  for (int k = 0; k <= kN; ++k) {
    out->external[k] = out->error_set[k].topLeftCorner<3, 3>();
    const Mat3 r = euler_to_rotation(x[k].segment<3>(kRoll));
    out->body[k] = r * body.asDiagonal() * r.transpose();
    out->safe[k] = minkowski_sum(out->body[k], out->external[k]);
  }
}

}  // namespace gust::nmpc
