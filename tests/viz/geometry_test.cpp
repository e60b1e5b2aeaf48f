#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "gust/viz/geometry.hpp"

using namespace gust::viz;

namespace {
std::vector<Halfspace> box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::vector<Halfspace> h;
  for (int a = 0; a < 3; ++a) {
    h.push_back({Eigen::Vector3d::Unit(a), hi[a]});
    h.push_back({-Eigen::Vector3d::Unit(a), -lo[a]});
  }
  return h;
}
const Eigen::Vector3d kClipLo(-100, -100, -100), kClipHi(100, 100, 100);

// Every face is planar, convex and counter-clockwise seen from outside: the polygon's
// normal (Newell) points away from the centroid.
void expect_outward_faces(const PolytopeMesh& m) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& v : m.vertices) c += v;
  c /= static_cast<double>(m.vertices.size());
  for (const auto& f : m.faces) {
    ASSERT_GE(f.size(), 3u);
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), fc = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < f.size(); ++i) {
      const auto& a = m.vertices[static_cast<size_t>(f[i])];
      const auto& b = m.vertices[static_cast<size_t>(f[(i + 1) % f.size()])];
      n += a.cross(b);
      fc += a;
    }
    fc /= static_cast<double>(f.size());
    EXPECT_GT(n.dot(fc - c), 0.0);
  }
}
}  // namespace

TEST(PolytopeMesh, UnitCubeHasEightVerticesSixQuads) {
  const auto m = polytope_mesh(box({0, 0, 0}, {1, 2, 3}), kClipLo, kClipHi);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->vertices.size(), 8u);
  ASSERT_EQ(m->faces.size(), 6u);
  for (const auto& f : m->faces) EXPECT_EQ(f.size(), 4u);
  for (const auto& v : m->vertices) {
    EXPECT_TRUE(v.x() == 0 || std::abs(v.x() - 1) < 1e-12);
    EXPECT_TRUE(v.z() == 0 || std::abs(v.z() - 3) < 1e-12);
  }
  expect_outward_faces(*m);
}

TEST(PolytopeMesh, TetrahedronWithUnnormalisedAndDuplicatePlanes) {
  // x, y, z >= 0, x + y + z <= 1 (normal scaled by 5), one plane given twice.
  std::vector<Halfspace> h{{{-1, 0, 0}, 0}, {{0, -1, 0}, 0}, {{0, 0, -1}, 0}, {{5, 5, 5}, 5}, {{0, 0, -2}, 0}};
  const auto m = polytope_mesh(h, kClipLo, kClipHi);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->vertices.size(), 4u);
  EXPECT_EQ(m->faces.size(), 4u);
  for (const auto& f : m->faces) EXPECT_EQ(f.size(), 3u);
  expect_outward_faces(*m);
}

TEST(PolytopeMesh, UnboundedSetIsClippedToTheBox) {
  // Only z <= 1: the clip box closes it.
  const auto m = polytope_mesh({{{0, 0, 1}, 1}}, Eigen::Vector3d(-2, -2, -2), Eigen::Vector3d(2, 2, 2));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->vertices.size(), 8u);
  double zmax = -1e9;
  for (const auto& v : m->vertices) zmax = std::max(zmax, v.z());
  EXPECT_NEAR(zmax, 1.0, 1e-12);
}

TEST(PolytopeMesh, InfeasibleAndFlatSetsAreEmpty) {
  // x <= 0 and x >= 1.
  auto m = polytope_mesh({{{1, 0, 0}, 0}, {{-1, 0, 0}, -1}}, kClipLo, kClipHi);
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(m->empty());
  EXPECT_TRUE(m->vertices.empty());
  // x <= 0 and x >= 0: zero volume.
  m = polytope_mesh({{{1, 0, 0}, 0}, {{-1, 0, 0}, 0}}, kClipLo, kClipHi);
  ASSERT_TRUE(m.has_value());
  EXPECT_TRUE(m->empty());
}

TEST(PolytopeMesh, BadHalfspaceIsAnError) {
  std::string error;
  EXPECT_FALSE(polytope_mesh({{{0, 0, 0}, 1}}, kClipLo, kClipHi, &error).has_value());
  EXPECT_EQ(error, "halfspace 0 has a zero or non-finite normal or offset");
  EXPECT_FALSE(polytope_mesh({{{1, 0, 0}, std::nan("")}}, kClipLo, kClipHi).has_value());
  EXPECT_FALSE(polytope_mesh(box({0, 0, 0}, {1, 1, 1}), kClipHi, kClipLo, &error).has_value());
  EXPECT_EQ(error, "clip box is empty or not finite");
}

TEST(PolytopeMesh, RotatedHexagonalPrismFacesHaveSixVertices) {
  std::vector<Halfspace> h{{{0, 0, 1}, 1}, {{0, 0, -1}, 1}};
  for (int k = 0; k < 6; ++k) {
    const double a = k * M_PI / 3 + 0.2;
    h.push_back({{std::cos(a), std::sin(a), 0}, 1});
  }
  const auto m = polytope_mesh(h, kClipLo, kClipHi);
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->vertices.size(), 12u);
  ASSERT_EQ(m->faces.size(), 8u);
  std::multiset<size_t> sizes;
  for (const auto& f : m->faces) sizes.insert(f.size());
  EXPECT_EQ(sizes.count(6), 2u);
  EXPECT_EQ(sizes.count(4), 6u);
  expect_outward_faces(*m);
}

TEST(EllipsoidShape, AxisAlignedAndRotated) {
  auto e = ellipsoid_shape({1, 2, 3}, {4, 0, 0, 9, 0, 0.25});
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->radii[0], 0.5, 1e-12);  // ascending
  EXPECT_NEAR(e->radii[1], 2.0, 1e-12);
  EXPECT_NEAR(e->radii[2], 3.0, 1e-12);
  EXPECT_EQ(e->center, Eigen::Vector3d(1, 2, 3));
  // Q = R diag(1, 4, 0.01) R^T for a 30 deg yaw: the long axis (2 m) along R e_y.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d Q = R * Eigen::Vector3d(1, 4, 0.01).asDiagonal() * R.transpose();
  e = ellipsoid_shape({0, 0, 0}, {Q(0, 0), Q(0, 1), Q(0, 2), Q(1, 1), Q(1, 2), Q(2, 2)});
  ASSERT_TRUE(e.has_value());
  EXPECT_NEAR(e->radii[2], 2.0, 1e-9);
  const Eigen::Vector3d long_axis = e->rotation * Eigen::Vector3d::UnitZ();
  EXPECT_NEAR(std::abs(long_axis.dot(R * Eigen::Vector3d::UnitY())), 1.0, 1e-9);
  // The shape reproduces Q.
  const Eigen::Matrix3d M = e->rotation.toRotationMatrix();
  const Eigen::Matrix3d back = M * e->radii.cwiseAbs2().asDiagonal() * M.transpose();
  EXPECT_LT((back - Q).norm(), 1e-9);
  EXPECT_GT(M.determinant(), 0.0);
}

TEST(EllipsoidShape, IndefiniteOrNonFiniteIsRejected) {
  EXPECT_FALSE(ellipsoid_shape({0, 0, 0}, {1, 0, 0, -1, 0, 1}).has_value());
  EXPECT_FALSE(ellipsoid_shape({0, 0, 0}, {1, 0, 0, std::nan(""), 0, 1}).has_value());
  EXPECT_FALSE(ellipsoid_shape({0, std::nan(""), 0}, {1, 0, 0, 1, 0, 1}).has_value());
  const auto flat = ellipsoid_shape({0, 0, 0}, {1, 0, 0, 1, 0, 0});  // a disc: zero radius
  ASSERT_TRUE(flat.has_value());
  EXPECT_EQ(flat->radii[0], 0.0);
}
