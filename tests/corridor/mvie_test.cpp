#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "gust/corridor/convex_polyhedron.hpp"
#include "gust/corridor/mvie.hpp"

namespace gust::corridor {
namespace {

Ellipsoid ball(const Eigen::Vector3d& c, double r) {
  Ellipsoid e;
  e.center = c;
  e.shape = r * Eigen::Matrix3d::Identity();
  return e;
}

TEST(Mvie, BoxGivesTheAxisAlignedEllipsoidOfHalfEdges) {
  HalfspaceNormals A(6, 3);
  Eigen::VectorXd b(6);
  A << 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1;
  b << 3, 1, 2, 0, 1.5, -0.5;  // x in [-1, 3], y in [0, 2], z in [0.5, 1.5]
  Ellipsoid out;
  const MvieSummary s = solve_mvie(A, b, ball({0, 1, 1}, 0.1), MvieOptions{}, &out);
  EXPECT_EQ(s.termination, MvieTermination::kConverged);
  EXPECT_TRUE(s.usable);
  EXPECT_LE(s.gap_bound, 1e-3);
  const double optimum = 4.0 / 3.0 * std::numbers::pi * 2 * 1 * 0.5;
  EXPECT_LE(out.volume(), optimum * (1 + 1e-9));
  EXPECT_GE(out.volume(), optimum * std::exp(-1e-3));
  EXPECT_NEAR((out.center - Eigen::Vector3d(1, 1, 1)).norm(), 0.0, 0.02);
  for (int i = 0; i < 6; ++i) EXPECT_LE(out.support(A.row(i).transpose()), b(i));
}

TEST(Mvie, SimplexVolumeRatioIsPiOverSixRootThree) {
  // For any tetrahedron vol(MVIE) / vol(T) = pi / (6 sqrt 3) (affine image of the regular case).
  HalfspaceNormals A(4, 3);
  Eigen::VectorXd b(4);
  A << -1, 0, 0, 0, -1, 0, 0, 0, -1, 1, 2, 0.5;
  b << 0, 0, 0, 1;
  A.row(3).normalize();
  b(3) /= Eigen::Vector3d(1, 2, 0.5).norm();
  const double tet = ConvexPolyhedron::from_halfspaces(A, b).volume();
  MvieOptions o;
  o.tolerance = 1e-5;
  Ellipsoid out;
  const MvieSummary s = solve_mvie(A, b, ball({0.05, 0.05, 0.05}, 0.01), o, &out);
  ASSERT_TRUE(s.usable);
  EXPECT_EQ(s.termination, MvieTermination::kConverged);
  EXPECT_NEAR(out.volume() / tet, std::numbers::pi / (6 * std::sqrt(3.0)), 1e-4);
}

TEST(Mvie, RandomPolytopesStayInsideAndBeatRandomInscribedEllipsoids) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const int m = 8 + trial * 2;
    HalfspaceNormals A(m, 3);
    Eigen::VectorXd b(m);
    for (int i = 0; i < m; ++i) {
      A.row(i) = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized().transpose();
      b(i) = 0.5 + std::abs(g(rng));
    }
    Ellipsoid out;
    const MvieSummary s = solve_mvie(A, b, ball({0, 0, 0}, 0.2), MvieOptions{}, &out);
    if (!ConvexPolyhedron::from_halfspaces(A, b).bounded()) continue;
    ASSERT_TRUE(s.usable) << trial;
    for (int i = 0; i < m; ++i) EXPECT_LE(out.support(A.row(i).transpose()), b(i) + 1e-12);
    // Any inscribed ellipsoid is smaller: random ones scaled to fit.
    for (int k = 0; k < 50; ++k) {
      Ellipsoid e;
      e.center = 0.2 * Eigen::Vector3d(g(rng), g(rng), g(rng));
      Eigen::Matrix3d M = Eigen::Matrix3d::Random();
      e.shape = M;
      double scale = 1e9;
      for (int i = 0; i < m; ++i) {
        const Eigen::Vector3d a = A.row(i).transpose();
        scale = std::min(scale, (b(i) - a.dot(e.center)) / (M.transpose() * a).norm());
      }
      if (scale <= 0) continue;
      e.shape *= scale;
      EXPECT_LE(e.volume(), out.volume() * std::exp(1e-3)) << trial;
    }
  }
}

TEST(Mvie, InfeasibleOrNonFiniteStartIsRejected) {
  HalfspaceNormals A(4, 3);
  Eigen::VectorXd b(4);
  A << -1, 0, 0, 0, -1, 0, 0, 0, -1, 1, 1, 1;
  b << 0, 0, 0, 1;
  Ellipsoid out;
  const Ellipsoid outside = ball({2, 2, 2}, 0.1);
  MvieSummary s = solve_mvie(A, b, outside, MvieOptions{}, &out);
  EXPECT_EQ(s.termination, MvieTermination::kInfeasibleStart);
  EXPECT_FALSE(s.usable);
  EXPECT_EQ(out.center, outside.center);
  s = solve_mvie(A, b, ball({0.1, 0.1, std::nan("")}, 0.01), MvieOptions{}, &out);
  EXPECT_EQ(s.termination, MvieTermination::kInfeasibleStart);
  s = solve_mvie(HalfspaceNormals(0, 3), Eigen::VectorXd(0), ball({0, 0, 0}, 1), MvieOptions{}, &out);
  EXPECT_FALSE(s.usable);
}

TEST(Mvie, StepLimitStillInside) {
  HalfspaceNormals A(4, 3);
  Eigen::VectorXd b(4);
  A << -1, 0, 0, 0, -1, 0, 0, 0, -1, 1, 1, 1;
  b << 0, 0, 0, 1;
  A.row(3).normalize();
  b(3) /= std::sqrt(3.0);
  MvieOptions o;
  o.max_newton_steps = 2;
  Ellipsoid out;
  const MvieSummary s = solve_mvie(A, b, ball({0.1, 0.1, 0.1}, 0.01), o, &out);
  EXPECT_EQ(s.termination, MvieTermination::kStepLimit);
  EXPECT_TRUE(s.usable);
  EXPECT_EQ(s.newton_steps, 2);
  for (int i = 0; i < 4; ++i) EXPECT_LE(out.support(A.row(i).transpose()), b(i));
}

}  // namespace
}  // namespace gust::corridor
