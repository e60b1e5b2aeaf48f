#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gust/frontend/double_integrator.hpp"

namespace gust::frontend {
namespace {

TEST(DoubleIntegrator, QuarticRootsAreRoots) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-20, 20);
  int total = 0;
  for (int i = 0; i < 2000; ++i) {
    const double p = u(rng), q = u(rng), r = u(rng);
    double x[4];
    const int n = solve_depressed_quartic(p, q, r, x);
    total += n;
    for (int k = 0; k < n; ++k) {
      const double f = ((x[k] * x[k] + p) * x[k] + q) * x[k] + r;
      EXPECT_NEAR(f, 0.0, 1e-7 * (1 + std::pow(std::abs(x[k]), 4))) << p << " " << q << " " << r;
    }
  }
  EXPECT_GT(total, 1000);
  // Known roots: (x-1)(x+1)(x-2)(x+2) = x^4 - 5x^2 + 4.
  double x[4];
  ASSERT_EQ(solve_depressed_quartic(-5, 0, 4, x), 4);
  // (x-1)(x-2)(x-3)(x+6) = x^4 - 25x^2 + 60x - 36.
  ASSERT_EQ(solve_depressed_quartic(-25, 60, -36, x), 4);
  std::sort(x, x + 4);
  EXPECT_NEAR(x[0], -6, 1e-9);
  EXPECT_NEAR(x[1], 1, 1e-9);
  EXPECT_NEAR(x[2], 2, 1e-9);
  EXPECT_NEAR(x[3], 3, 1e-9);
}

TEST(DoubleIntegrator, CubicRoot) {
  // (x-1)(x-2)(x-4) = x^3 - 7x^2 + 14x - 8.
  EXPECT_NEAR(largest_cubic_root(-7, 14, -8), 4.0, 1e-12);
  EXPECT_NEAR(largest_cubic_root(0, 0, -8), 2.0, 1e-12);
}

// J(T) by numerical integration of ||p'' - b||^2 over the cubic, plus rho T.
double integrated_cost(const Eigen::Matrix<double, 3, 4>& c, const Eigen::Vector3d& b, double rho,
                       double t_end) {
  const int n = 20000;
  double j = 0;
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) * t_end / n;
    const Eigen::Vector3d a = 2.0 * c.col(2) + 6.0 * s * c.col(3);
    j += (a - b).squaredNorm() * t_end / n;
  }
  return j + rho * t_end;
}

TEST(DoubleIntegrator, CostFormulaMatchesIntegralWithForceAndOptimumIsGlobal) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> up(-6, 6), uv(-2, 2), ub(-2.5, 2.5);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p0(up(rng), up(rng), up(rng)), p1(up(rng), up(rng), up(rng));
    const Eigen::Vector3d v0(uv(rng), uv(rng), uv(rng));
    const Eigen::Vector3d v1 = (i % 2) ? Eigen::Vector3d(uv(rng), uv(rng), uv(rng))
                                       : Eigen::Vector3d::Zero();
    const Eigen::Vector3d b(ub(rng), ub(rng), ub(rng));
    const double rho = 10.0;
    const Connection best = optimal_connection(p0, v0, p1, v1, b, rho);
    const auto c = connection_cubic(p0, v0, p1, v1, best.duration);
    // Boundary conditions.
    const double t = best.duration;
    EXPECT_LT((c.col(0) + t * (c.col(1) + t * (c.col(2) + t * c.col(3))) - p1).norm(), 1e-9);
    EXPECT_LT((c.col(1) + t * (2 * c.col(2) + 3 * t * c.col(3)) - v1).norm(), 1e-9);
    // Closed form equals the integral, force included.
    EXPECT_NEAR(best.cost, integrated_cost(c, b, rho, t), 1e-5 * (1 + best.cost));
    // No duration on a fine grid is cheaper (global minimum over T).
    for (double s = 0.02; s < 30; s *= 1.02)
      ASSERT_GE(connection_cost(p0, v0, p1, v1, b, rho, s), best.cost - 1e-7 * (1 + best.cost))
          << "T=" << s << " best T=" << best.duration;
  }
}

TEST(DoubleIntegrator, ForceChangesTheOptimum) {
  const Eigen::Vector3d p0(0, 0, 0), p1(5, 0, 0), z = Eigen::Vector3d::Zero();
  const Connection none = optimal_connection(p0, z, p1, z, z, 10.0);
  const Connection head = optimal_connection(p0, z, p1, z, Eigen::Vector3d(-2, 0, 0), 10.0);
  // Holding against any force costs ||b||^2 per second: dearer, and flown faster.
  EXPECT_GT(head.cost, none.cost + 1.0);
  EXPECT_LT(head.duration, none.duration);
  // Equal states: no motion is free except the input -b held for the floor duration.
  const Connection same = optimal_connection(p0, z, p0, z, z, 10.0);
  EXPECT_NEAR(same.cost, 10.0 * kMinConnectionTime, 1e-12);
}

}  // namespace
}  // namespace gust::frontend
