#include <gtest/gtest.h>

#include <cmath>

#include "gust/corridor/convex_polyhedron.hpp"
#include "gust/corridor/corridor_builder.hpp"
#include "gust/corridor/synthetic_forest.hpp"
#include "safety.hpp"

namespace gust::corridor {
namespace {

using test::at_r03;


std::vector<Eigen::Vector3d> wavy_path(double step) {
  std::vector<Eigen::Vector3d> p;
  for (double x = 2.0; x <= 28.0 + 1e-9; x += step) p.emplace_back(x, 10.0 + 3.0 * std::sin(x / 4.0), 1.5 + 0.3 * std::sin(x / 3.0));
  return p;
}

Forest lane_forest(const std::vector<Eigen::Vector3d>& lane, uint64_t seed) {
  ForestOptions fo;
  fo.seed = seed;
  fo.size = {30, 20};
  fo.target_points = 60000;
  fo.lane = lane;
  fo.lane_clearance = 1.0;
  return make_forest(fo);
}

void expect_valid_corridor(const Corridor& c, const CorridorSummary& s, const std::vector<Eigen::Vector3d>& path,
                           const std::vector<Eigen::Vector3d>& cloud, double r, double reuse_margin = 0.1) {
  ASSERT_TRUE(s.usable) << s.message;
  ASSERT_EQ(c.sample_polytope.size(), path.size());
  ASSERT_FALSE(c.polytopes.empty());
  EXPECT_EQ(s.polytopes, static_cast<int>(c.polytopes.size()));
  EXPECT_EQ(c.sample_polytope.front(), 0u);
  EXPECT_EQ(c.sample_polytope.back(), c.polytopes.size() - 1);
  for (size_t i = 0; i < path.size(); ++i) {
    ASSERT_LT(c.sample_polytope[i], c.polytopes.size());
    if (i > 0) {  // ordered along the path, no polytope skipped
      EXPECT_GE(c.sample_polytope[i], c.sample_polytope[i - 1]);
      EXPECT_LE(c.sample_polytope[i], c.sample_polytope[i - 1] + 1) << "sample " << i;
    }
    EXPECT_GE(c.polytopes[c.sample_polytope[i]].slack(path[i]), 0.0) << "sample " << i;
  }
  for (size_t k = 0; k < c.polytopes.size(); ++k) {
    const Polytope& P = c.polytopes[k];
    EXPECT_GT(P.slack(P.seed_start), 0.0);
    EXPECT_GT(P.slack(P.seed_end), 0.0);
    EXPECT_EQ(test::points_within(P, cloud, r), 0) << "polytope " << k;
    if (k + 1 < c.polytopes.size()) {
      const Polytope& Q = c.polytopes[k + 1];
      // Each next seed starts inside the previous polytope: they share a full-volume piece.
      EXPECT_GT(P.slack(Q.seed_start), 0.0) << "polytope " << k;
      // ... with the reuse margin (or half the slack of P's own start) to spare.
      EXPECT_GE(P.slack(Q.seed_start), std::min(reuse_margin, 0.5 * P.slack(P.seed_start)) - 1e-9) << k;
      HalfspaceNormals A(P.size() + Q.size(), 3);
      Eigen::VectorXd b(P.size() + Q.size());
      A << P.normals, Q.normals;
      b << P.offsets, Q.offsets;
      EXPECT_GT(ConvexPolyhedron::from_halfspaces(A, b).volume(), 1e-6) << "polytopes " << k << ", " << k + 1;
    }
  }
}

TEST(CorridorBuilder, CoversAForestLaneWithOverlappingSafePolytopes) {
  const auto path = wavy_path(0.1);
  const Forest forest = lane_forest(path, 3);
  ASSERT_GT(forest.points.size(), 50000u);
  CorridorBuilder builder{at_r03(CorridorOptions{})};
  Corridor c;
  CorridorSummary s;
  ASSERT_TRUE(builder.build(path, forest.points, &c, &s)) << s.message;
  expect_valid_corridor(c, s, path, forest.points, 0.3);
  EXPECT_EQ(s.termination, CorridorTermination::kSuccess);
  EXPECT_EQ(s.polytope_summaries.size(), c.polytopes.size());
  double length = 0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  EXPECT_NEAR(s.path_length_m, length, 1e-9);
  // Polytopes are large: far fewer than one per metre of path.
  EXPECT_LT(static_cast<double>(c.polytopes.size()), s.path_length_m);
  for (const Polytope& P : c.polytopes) EXPECT_LE(P.size(), 30);
}

TEST(CorridorBuilder, SparseSamplesAndThinReference) {
  // Samples 1.7 m apart (longer than seed_length): seeds end between samples.
  const auto dense = wavy_path(0.1);
  const Forest forest = lane_forest(dense, 4);
  const auto sparse = wavy_path(1.7);
  CorridorOptions o = at_r03(CorridorOptions{});
  o.polytope = at_r03(PolytopeOptions::firi_reference(2));
  o.reuse_margin = 0.3;
  CorridorBuilder builder(o);
  Corridor c;
  CorridorSummary s;
  ASSERT_TRUE(builder.build(sparse, forest.points, &c, &s)) << s.message;
  expect_valid_corridor(c, s, sparse, forest.points, 0.3, 0.3);
}

TEST(CorridorBuilder, SingleSampleAndRepeatedSamples) {
  const std::vector<Eigen::Vector3d> cloud = {{1, 1, 0}, {-1, 0.5, 0.2}};
  CorridorBuilder builder{at_r03(CorridorOptions{})};
  Corridor c;
  CorridorSummary s;
  std::vector<Eigen::Vector3d> one = {{0, 0, 0}};
  ASSERT_TRUE(builder.build(one, cloud, &c, &s)) << s.message;
  ASSERT_EQ(c.polytopes.size(), 1u);
  EXPECT_EQ(c.sample_polytope, std::vector<uint32_t>{0});
  EXPECT_EQ(c.polytopes[0].seed_start, c.polytopes[0].seed_end);
  expect_valid_corridor(c, s, one, cloud, 0.3);

  std::vector<Eigen::Vector3d> rep = {{0, 0, 0}, {0, 0, 0}, {0.5, 0, 0}, {0.5, 0, 0}, {0.5, 0, 0}, {2.5, -0.5, 0}};
  ASSERT_TRUE(builder.build(rep, cloud, &c, &s)) << s.message;
  expect_valid_corridor(c, s, rep, cloud, 0.3);
}

TEST(CorridorBuilder, EmptyCloudIsOneBoxPerSeedLength) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 100; ++i) line.emplace_back(0.1 * i, 0, 0);  // 10 m straight
  CorridorBuilder builder{at_r03(CorridorOptions{})};
  Corridor c;
  CorridorSummary s;
  ASSERT_TRUE(builder.build(line, std::vector<Eigen::Vector3d>{}, &c, &s)) << s.message;
  expect_valid_corridor(c, s, line, {}, 0.3);
  // Each box reaches 1.7 m past its 1 m seed (2 m half extent - r): > 2.5 m of path each.
  EXPECT_LE(c.polytopes.size(), 4u);
}

TEST(CorridorBuilder, PathThroughAnObstacleFailsNamingTheSample) {
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 60; ++i) line.emplace_back(0.1 * i, 0, 0);
  const std::vector<Eigen::Vector3d> cloud = {{4.0, 0.1, 0.0}, {2, 3, 0}};
  CorridorBuilder builder{at_r03(CorridorOptions{})};
  Corridor c;
  CorridorSummary s;
  EXPECT_FALSE(builder.build(line, cloud, &c, &s));
  EXPECT_EQ(s.termination, CorridorTermination::kSeedInCollision);
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(c.polytopes.empty());
  EXPECT_TRUE(c.sample_polytope.empty());
  // The last free start is within the inflation radius (+ margins) of x = 4 - 0.29.
  ASSERT_GE(s.failed_sample, 30);
  EXPECT_LE(s.failed_sample, 40);
  EXPECT_NE(s.message.find("(4.000, 0.100, 0.000)"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("near sample"), std::string::npos) << s.message;
  EXPECT_GT(s.seed_retries, 0);
}

TEST(CorridorBuilder, BlockedPolytopeDetectionForMapChanges) {
  const auto path = wavy_path(0.1);
  const Forest forest = lane_forest(path, 5);
  CorridorBuilder builder{at_r03(CorridorOptions{})};
  Corridor c;
  CorridorSummary s;
  ASSERT_TRUE(builder.build(path, forest.points, &c, &s)) << s.message;
  EXPECT_EQ(first_blocked_polytope(c, forest.points, 0.3), -1);
  // A new obstacle on the path near sample 120 blocks the polytope that covers it.
  std::vector<Eigen::Vector3d> changed = forest.points;
  changed.push_back(path[120] + Eigen::Vector3d(0, 0.25, 0));
  const int k = first_blocked_polytope(c, changed, 0.3);
  ASSERT_GE(k, 0);
  EXPECT_LE(k, static_cast<int>(c.sample_polytope[120]));
  EXPECT_GT(c.polytopes[static_cast<size_t>(k)].slack(path[120]) + 0.3, 0.0);
  // Off a corner along the normal cone: distance t exactly, but no single halfspace has
  // a.p - b >= t, so the exact test decides.
  Corridor one;
  one.polytopes = {c.polytopes[0]};
  const Polytope& P = one.polytopes[0];
  std::vector<Eigen::Vector3d> probe = {P.seed_start};
  EXPECT_EQ(first_blocked_polytope(one, probe, 0.3), 0);
  const auto verts = ConvexPolyhedron::from_halfspaces(P.normals, P.offsets).vertices();
  ASSERT_FALSE(verts.empty());
  // The vertex whose summed face normals are most oblique to every face.
  Eigen::Vector3d corner = Eigen::Vector3d::Zero(), cone = Eigen::Vector3d::Zero();
  double best = 2.0;
  for (const Eigen::Vector3d& v : verts) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    for (int i = 0; i < P.size(); ++i)
      if (std::abs(P.normals.row(i).dot(v) - P.offsets(i)) < 1e-7) n += P.normals.row(i).transpose();
    n.normalize();
    const double worst = (P.normals * n).maxCoeff();
    if (worst < best) {
      best = worst;
      corner = v;
      cone = n;
    }
  }
  probe = {corner + 0.31 * cone};
  ASSERT_LT((P.normals * probe[0] - P.offsets).maxCoeff(), 0.3);
  EXPECT_EQ(first_blocked_polytope(one, probe, 0.3), -1);
  probe = {corner + 0.29 * cone};
  EXPECT_EQ(first_blocked_polytope(one, probe, 0.3), 0);
  probe = {Eigen::Vector3d(std::nan(""), 0, 0)};
  EXPECT_EQ(first_blocked_polytope(c, probe, 0.3), -1);

  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(obstacle_region(path, at_r03(CorridorOptions{}).polytope, &lo, &hi));
  EXPECT_NEAR(lo.x(), 2.0 - 2.0, 1e-9);
  EXPECT_NEAR(hi.x(), 28.0 + 2.0, 1e-6);
  for (const Polytope& Q : c.polytopes) {
    const ConvexPolyhedron poly = ConvexPolyhedron::from_halfspaces(Q.normals, Q.offsets);
    for (const Eigen::Vector3d& v : poly.vertices()) {
      EXPECT_TRUE((v.array() >= lo.array() - 1e-9).all() && (v.array() <= hi.array() + 1e-9).all());
    }
  }
  EXPECT_FALSE(obstacle_region({}, at_r03(CorridorOptions{}).polytope, &lo, &hi));
}

TEST(CorridorBuilder, InvalidInputsAndPolytopeLimit) {
  CorridorBuilder builder{at_r03(CorridorOptions{})};
  Corridor c;
  CorridorSummary s;
  EXPECT_FALSE(builder.build({}, std::vector<Eigen::Vector3d>{}, &c, &s));
  EXPECT_EQ(s.termination, CorridorTermination::kInvalidInput);
  EXPECT_EQ(s.message, "no path samples");
  std::vector<Eigen::Vector3d> bad = {{0, 0, 0}, {1, std::nan(""), 0}};
  EXPECT_FALSE(builder.build(bad, std::vector<Eigen::Vector3d>{}, &c, &s));
  EXPECT_EQ(s.termination, CorridorTermination::kInvalidInput);
  EXPECT_EQ(s.failed_sample, 1);
  EXPECT_NE(s.message.find("sample 1"), std::string::npos);

  CorridorOptions o = at_r03(CorridorOptions{});
  o.max_polytopes = 2;
  CorridorBuilder limited(o);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i <= 300; ++i) line.emplace_back(0.1 * i, 0, 0);  // 30 m
  EXPECT_FALSE(limited.build(line, std::vector<Eigen::Vector3d>{}, &c, &s));
  EXPECT_EQ(s.termination, CorridorTermination::kPolytopeLimit);
  EXPECT_NE(s.message.find("max_polytopes = 2"), std::string::npos) << s.message;
}

}  // namespace
}  // namespace gust::corridor
