#include "gust/corridor/mvie.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <limits>

namespace gust::corridor {

namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// x = [d0 d1 d2 L00 L10 L11 L20 L21 L22].
constexpr int kDiag[3] = {3, 5, 8};

Vec9 pack(const Ellipsoid& e) {
  Vec9 x;
  x << e.center, e.shape(0, 0), e.shape(1, 0), e.shape(1, 1), e.shape(2, 0), e.shape(2, 1), e.shape(2, 2);
  return x;
}

Ellipsoid unpack(const Vec9& x) {
  Ellipsoid e;
  e.center = x.head<3>();
  e.shape << x(3), 0, 0, x(4), x(5), 0, x(6), x(7), x(8);
  return e;
}

// w = L^T a from the packed entries.
Eigen::Vector3d lt_times(const Vec9& x, const Eigen::Vector3d& a) {
  return {x(3) * a(0) + x(4) * a(1) + x(6) * a(2), x(5) * a(1) + x(7) * a(2), x(8) * a(2)};
}

// Barrier value at x, +inf outside the domain.
double barrier_value(const HalfspaceNormals& A, const Eigen::VectorXd& b, const Vec9& x, double t) {
  double f = 0.0;
  for (int j : kDiag) {
    if (!(x(j) > 0)) return std::numeric_limits<double>::infinity();
    f -= t * std::log(x(j));
  }
  for (int i = 0; i < A.rows(); ++i) {
    const Eigen::Vector3d a = A.row(i).transpose();
    const double s = b(i) - a.dot(x.head<3>()) - lt_times(x, a).norm();
    if (!(s > 0)) return std::numeric_limits<double>::infinity();
    f -= std::log(s);
  }
  return f;
}

}  // namespace

const char* to_string(MvieTermination t) {
  switch (t) {
    case MvieTermination::kConverged:
      return "converged";
    case MvieTermination::kStepLimit:
      return "step limit";
    case MvieTermination::kInfeasibleStart:
      return "infeasible start";
  }
  return "?";
}

MvieSummary solve_mvie(const HalfspaceNormals& A, const Eigen::VectorXd& b, const Ellipsoid& start,
                       const MvieOptions& options, Ellipsoid* out) {
  MvieSummary sum;
  *out = start;
  const int m = static_cast<int>(A.rows());
  Vec9 x = pack(start);
  if (m == 0 || b.size() != m || !x.allFinite() || !A.allFinite() || !b.allFinite()) return sum;
  // Constraints are scale-free in t only when the rows have unit norm; the gap bound m / t
  // holds for any rows.
  double t = options.initial_barrier_weight * static_cast<double>(m);
  double f = barrier_value(A, b, x, t);
  if (!std::isfinite(f)) return sum;

  const double loose_centring = options.centring_tolerance;
  Vec9 grad;
  Mat9 hess;
  bool done = false;
  while (!done) {
    ++sum.outer_rounds;
    double lambda2 = std::numeric_limits<double>::infinity();
    while (sum.newton_steps < options.max_newton_steps) {
      grad.setZero();
      hess.setZero();
      for (int j : kDiag) {
        grad(j) = -t / x(j);
        hess(j, j) = t / (x(j) * x(j));
      }
      for (int i = 0; i < m; ++i) {
        const Eigen::Vector3d a = A.row(i).transpose();
        const Eigen::Vector3d w = lt_times(x, a);
        const double n = w.norm();
        const double s = b(i) - a.dot(x.head<3>()) - n;
        const Eigen::Vector3d wh = w / n;
        Eigen::Matrix<double, 3, 6> J;
        J << a(0), a(1), 0, a(2), 0, 0,  //
            0, 0, a(1), 0, a(2), 0,      //
            0, 0, 0, 0, 0, a(2);
        const Vec6 v = J.transpose() * wh;
        Vec9 g;
        g << a, v;
        const double is = 1.0 / s;
        grad += is * g;
        hess.noalias() += (is * is) * g * g.transpose();
        const Mat6 curv = J.transpose() * J - v * v.transpose();
        hess.bottomRightCorner<6, 6>() += (is / n) * curv;
      }
      Eigen::LDLT<Mat9> ldlt(hess);
      const Vec9 step = ldlt.solve(-grad);
      if (!step.allFinite()) break;
      lambda2 = -grad.dot(step);
      // Intermediate rounds only need rough centring (long-step method); the last one
      // is centred until its gap bound is met.
      const bool last_round = (m + 2e-3) / t <= options.tolerance;
      if (lambda2 / 2 <= (last_round ? 1e-3 : loose_centring)) break;
      double alpha = 1.0;
      double f_new = barrier_value(A, b, x + step, t);
      while ((!std::isfinite(f_new) || f_new > f - 0.1 * alpha * lambda2) && alpha > 1e-10) {
        alpha *= 0.5;
        f_new = barrier_value(A, b, x + alpha * step, t);
      }
      ++sum.newton_steps;
      if (!std::isfinite(f_new) || f_new >= f) break;  // no progress possible
      x += alpha * step;
      f = f_new;
    }
    sum.gap_bound = (m + std::max(0.0, lambda2)) / t;
    if (sum.gap_bound <= options.tolerance) {
      sum.termination = MvieTermination::kConverged;
      done = true;
    } else if (sum.newton_steps >= options.max_newton_steps) {
      sum.termination = MvieTermination::kStepLimit;
      done = true;
    } else {
      t *= options.barrier_growth;
      f = barrier_value(A, b, x, t);
    }
  }
  *out = unpack(x);
  sum.usable = std::isfinite(barrier_value(A, b, x, 1.0));
  sum.log_det = std::log(x(3)) + std::log(x(5)) + std::log(x(8));
  if (!sum.usable) *out = start;
  return sum;
}

}  // namespace gust::corridor
