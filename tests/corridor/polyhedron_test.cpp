#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gust/corridor/convex_polyhedron.hpp"

namespace gust::corridor {
namespace {

void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, HalfspaceNormals* A, Eigen::VectorXd* b) {
  A->resize(6, 3);
  b->resize(6);
  for (int k = 0; k < 3; ++k) {
    A->row(2 * k) = Eigen::Vector3d::Unit(k).transpose();
    (*b)(2 * k) = hi(k);
    A->row(2 * k + 1) = -Eigen::Vector3d::Unit(k).transpose();
    (*b)(2 * k + 1) = -lo(k);
  }
}

void append(const Eigen::Vector3d& a, double off, HalfspaceNormals* A, Eigen::VectorXd* b) {
  A->conservativeResize(A->rows() + 1, 3);
  b->conservativeResize(b->size() + 1);
  A->row(A->rows() - 1) = a.transpose();
  (*b)(b->size() - 1) = off;
}

TEST(ConvexPolyhedron, BoxVolumeVerticesAndFacets) {
  HalfspaceNormals A;
  Eigen::VectorXd b;
  box({-1, 2, 0}, {3, 3.5, 0.25}, &A, &b);
  const ConvexPolyhedron p = ConvexPolyhedron::from_halfspaces(A, b);
  EXPECT_TRUE(p.bounded());
  EXPECT_NEAR(p.volume(), 4 * 1.5 * 0.25, 1e-9);
  EXPECT_EQ(p.vertices().size(), 8u);
  for (bool f : p.facet()) EXPECT_TRUE(f);
}

TEST(ConvexPolyhedron, RedundantAndTouchingHalfspacesAreNotFacets) {
  HalfspaceNormals A;
  Eigen::VectorXd b;
  box({0, 0, 0}, {1, 1, 1}, &A, &b);
  append(Eigen::Vector3d(1, 1, 1).normalized(), 2.0, &A, &b);              // far away
  append(Eigen::Vector3d(1, 1, 1).normalized(), std::sqrt(3.0), &A, &b);  // touches a corner only
  append(Eigen::Vector3d(1, 1, 0).normalized(), 0.5 * std::sqrt(2.0), &A, &b);  // cuts half the cube
  append(Eigen::Vector3d(1, 0, 0), 0.9, &A, &b);  // cut, then made redundant by the next one
  append(Eigen::Vector3d(1, 0, 0), 0.8, &A, &b);
  const ConvexPolyhedron p = ConvexPolyhedron::from_halfspaces(A, b);
  // Remaining set: x + y <= 1 (prism with triangle base) further cut by x <= 0.8.
  const double expected = 0.5 - 0.5 * 0.2 * 0.2;
  EXPECT_NEAR(p.volume(), expected, 1e-9);
  const std::vector<bool> want = {false, true, false, true, true, true, false, false, true, false, true};
  ASSERT_EQ(p.facet().size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) EXPECT_EQ(p.facet()[i], want[i]) << "halfspace " << i;
}

TEST(ConvexPolyhedron, TetrahedronVolumeAndEmptySet) {
  HalfspaceNormals A(4, 3);
  Eigen::VectorXd b(4);
  A << -1, 0, 0, 0, -1, 0, 0, 0, -1, 1, 1, 1;
  b << 0, 0, 0, 2;
  EXPECT_NEAR(ConvexPolyhedron::from_halfspaces(A, b).volume(), 8.0 / 6.0, 1e-9);
  b(3) = -1;  // x + y + z <= -1 with x, y, z >= 0: empty
  const ConvexPolyhedron e = ConvexPolyhedron::from_halfspaces(A, b);
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(e.volume(), 0.0);
}

TEST(ConvexPolyhedron, UnboundedInputIsReported) {
  HalfspaceNormals A(1, 3);
  Eigen::VectorXd b(1);
  A << 0, 0, 1;
  b << 0;
  EXPECT_FALSE(ConvexPolyhedron::from_halfspaces(A, b, 10).bounded());
}

TEST(ConvexPolyhedron, DistanceMatchesBruteForceOnRandomPolytopes) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    HalfspaceNormals A;
    Eigen::VectorXd b;
    box({-2, -2, -2}, {2, 2, 2}, &A, &b);
    for (int i = 0; i < 12; ++i) append(Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized(), 0.8 + 0.5 * std::abs(g(rng)), &A, &b);
    const ConvexPolyhedron p = ConvexPolyhedron::from_halfspaces(A, b);
    // Brute force: dense samples of the boundary (points of faces) -> upper bound; the exact
    // distance is never above it and within the sampling resolution of it.
    std::vector<Eigen::Vector3d> surface;
    for (const auto& f : p.faces())
      for (size_t i = 1; i + 1 < f.loop.size(); ++i)
        for (int u = 0; u <= 40; ++u)
          for (int v = 0; u + v <= 40; ++v) {
            const double s = u / 40.0, t = v / 40.0;
            surface.push_back(f.loop[0] + s * (f.loop[i] - f.loop[0]) + t * (f.loop[i + 1] - f.loop[0]));
          }
    for (int q = 0; q < 40; ++q) {
      const Eigen::Vector3d x(3 * g(rng), 3 * g(rng), 3 * g(rng));
      const double d = p.distance(x);
      const bool inside = (A * x - b).maxCoeff() <= 0;
      if (inside) {
        EXPECT_EQ(d, 0.0);
        continue;
      }
      double brute = 1e9;
      for (const auto& s : surface) brute = std::min(brute, (s - x).norm());
      EXPECT_LE(d, brute + 1e-9);
      EXPECT_GE(d, brute - 0.1);  // faces are < 4 m across: samples every < 0.1 m
      EXPECT_GE(d, (A * x - b).maxCoeff() - 1e-9);  // at least the largest plane violation
    }
  }
}

}  // namespace
}  // namespace gust::corridor
