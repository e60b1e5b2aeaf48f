#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "gust/corridor/convex_polyhedron.hpp"
#include "gust/corridor/point_grid.hpp"
#include "gust/corridor/polytope_builder.hpp"
#include "gust/corridor/synthetic_forest.hpp"
#include "safety.hpp"

namespace gust::corridor {
namespace {

using test::at_r03;


double seg_dist(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

// Normals unit, seed inside with the reported margin, no point within r, ellipsoid inside.
void expect_valid(const Polytope& P, const PolytopeSummary& s, const std::vector<Eigen::Vector3d>& cloud, double r) {
  ASSERT_TRUE(s.usable) << s.message;
  ASSERT_GE(P.size(), 4);
  EXPECT_EQ(P.size(), s.halfspaces);
  for (int i = 0; i < P.size(); ++i) EXPECT_NEAR(P.normals.row(i).norm(), 1.0, 1e-12);
  EXPECT_GE(P.slack(P.seed_start), s.seed_margin - 1e-9);
  EXPECT_GE(P.slack(P.seed_end), s.seed_margin - 1e-9);
  EXPECT_GT(s.seed_margin, 0.0);
  EXPECT_EQ(test::points_within(P, cloud, r), 0);
  for (int i = 0; i < P.size(); ++i) EXPECT_LE(P.ellipsoid.support(P.normals.row(i).transpose()), P.offsets(i) + 1e-9);
  EXPECT_NEAR(P.volume_m3, ConvexPolyhedron::from_halfspaces(P.normals, P.offsets).volume(), 1e-9);
  EXPECT_GT(P.volume_m3, P.ellipsoid.volume());
}

std::vector<Eigen::Vector3d> random_cloud(int n, uint64_t seed, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Eigen::Vector3d> c;
  for (int i = 0; i < n; ++i)
    c.push_back(lo + Eigen::Vector3d(u(rng), u(rng), u(rng)).cwiseProduct(hi - lo));
  return c;
}

TEST(PolytopeBuilder, RandomCloudsAreExcludedAndSeedsContained) {
  for (const auto& opt : {at_r03(PolytopeOptions{}), at_r03(PolytopeOptions::firi_reference(4))}) {
    PolytopeBuilder builder(opt);
    int built = 0;
    for (uint64_t seed = 1; seed <= 30; ++seed) {
      const auto cloud = random_cloud(400, seed, {-4, -4, -2}, {5, 4, 2});
      const Eigen::Vector3d s(0, 0, 0), e(1, 0.2, 0.1);
      double clear = 1e9;
      for (const auto& p : cloud) clear = std::min(clear, seg_dist(p, s, e));
      Polytope P;
      PolytopeSummary sum;
      const bool ok = builder.build(cloud, s, e, &P, &sum);
      if (clear < opt.inflation_radius + 1e-3) {
        EXPECT_FALSE(ok);
        EXPECT_EQ(sum.termination, PolytopeTermination::kSeedInCollision);
        continue;
      }
      ASSERT_TRUE(ok) << sum.message;
      ++built;
      EXPECT_NEAR(sum.seed_clearance, clear, 1e-12);
      expect_valid(P, sum, cloud, opt.inflation_radius);
      EXPECT_LE(P.size(), opt.max_halfspaces);
    }
    EXPECT_GE(built, 10);
  }
}

TEST(PolytopeBuilder, GridAndRawCloudGiveTheSamePolytope) {
  const auto cloud = random_cloud(3000, 9, {-10, -10, -3}, {10, 10, 3});
  const PointGrid grid(cloud, 0.5);
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  // A free seed: search a few.
  int compared = 0;
  for (int k = 0; k < 40 && compared < 5; ++k) {
    const Eigen::Vector3d s(-5 + 0.25 * k, 0.1 * k - 2, 0), e = s + Eigen::Vector3d(0.8, 0.3, 0.1);
    Polytope a, b;
    PolytopeSummary sa, sb;
    const bool oa = builder.build(grid, s, e, &a, &sa);
    const bool ob = builder.build(cloud, s, e, &b, &sb);
    ASSERT_EQ(oa, ob);
    if (!oa) continue;
    ++compared;
    EXPECT_EQ(sa.points_in_box, sb.points_in_box);
    ASSERT_EQ(a.size(), b.size());
    EXPECT_NEAR(a.volume_m3, b.volume_m3, 1e-9);  // crop order may differ; the set may not
    expect_valid(a, sa, cloud, 0.3);
  }
  EXPECT_GE(compared, 3);
}

TEST(PolytopeBuilder, NoPointsGivesTheShrunkBox) {
  PolytopeOptions o = at_r03(PolytopeOptions{});
  o.final_mvie = true;
  o.mvie_tolerance = 1e-3;
  PolytopeBuilder builder(o);
  Polytope P;
  PolytopeSummary s;
  const Eigen::Vector3d a(1, 2, 3), b(2, 2.5, 3);
  ASSERT_TRUE(builder.build(std::vector<Eigen::Vector3d>{}, a, b, &P, &s)) << s.message;
  EXPECT_EQ(P.size(), 6);
  EXPECT_TRUE(std::isinf(s.seed_clearance));
  // Box: AABB(seed) +- (2, 2, 1), shrunk by r = 0.3.
  const double vol = (1 + 4 - 0.6) * (0.5 + 4 - 0.6) * (0 + 2 - 0.6);
  EXPECT_NEAR(P.volume_m3, vol, 1e-9);
  EXPECT_EQ(s.points_in_box, 0u);
  // The MVIE of a box has the half edges as semi-axes.
  EXPECT_NEAR(P.ellipsoid.volume(), 4.0 / 3.0 * std::numbers::pi * vol / 8.0, 4.0 / 3.0 * std::numbers::pi * vol / 8.0 * 2e-3);
  EXPECT_EQ(s.termination, PolytopeTermination::kConverged);
}

TEST(PolytopeBuilder, SeedInCollisionIsAClearError) {
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  std::vector<Eigen::Vector3d> cloud = {{0.5, 0.2, 0.0}, {3, 3, 0}};
  Polytope P;
  PolytopeSummary s;
  EXPECT_FALSE(builder.build(cloud, {0, 0, 0}, {1, 0, 0}, &P, &s));
  EXPECT_EQ(s.termination, PolytopeTermination::kSeedInCollision);
  EXPECT_FALSE(s.usable);
  EXPECT_EQ(P.size(), 0);
  EXPECT_NE(s.message.find("(0.500, 0.200, 0.000)"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("0.2000 m"), std::string::npos) << s.message;
  EXPECT_NE(s.message.find("0.300"), std::string::npos) << s.message;
  // A point on the seed itself.
  cloud = {{0.5, 0.0, 0.0}};
  EXPECT_FALSE(builder.build(cloud, {0, 0, 0}, {1, 0, 0}, &P, &s));
  EXPECT_EQ(s.termination, PolytopeTermination::kSeedInCollision);
  // Just outside the inflation radius: fine, and the margin shrinks to fit.
  cloud = {{0.5, 0.305, 0.0}};
  ASSERT_TRUE(builder.build(cloud, {0, 0, 0}, {1, 0, 0}, &P, &s)) << s.message;
  EXPECT_NEAR(s.seed_margin, 0.0025, 1e-9);
  expect_valid(P, s, cloud, 0.3);
  // Near an end of the seed, off its axis: the metric-optimal plane would cut the seed
  // once shifted by r, so the normal is turned towards the seed (and the seed stays in).
  // One round (the start ellipsoid's metric), so the counted round is that one.
  cloud = {{1.2, 0.31, 0.0}, {-0.2, -0.31, 0.05}};
  PolytopeOptions one_round = at_r03(PolytopeOptions{});
  one_round.max_iterations = 1;
  PolytopeBuilder first{one_round};
  ASSERT_TRUE(first.build(cloud, {0, 0, 0}, {1, 0, 0}, &P, &s)) << s.message;
  EXPECT_GE(s.halfspaces_blended, 1);
  expect_valid(P, s, cloud, 0.3);
  ASSERT_TRUE(builder.build(cloud, {0, 0, 0}, {1, 0, 0}, &P, &s)) << s.message;
  expect_valid(P, s, cloud, 0.3);
}

TEST(PolytopeBuilder, ZeroLengthSeedIsAPointSeed) {
  const auto cloud = random_cloud(300, 4, {-3, -3, -1.5}, {3, 3, 1.5});
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  int built = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d s(-1 + 0.1 * k, 0.05 * k, 0);
    Polytope P;
    PolytopeSummary sum;
    if (!builder.build(cloud, s, s, &P, &sum)) {
      EXPECT_EQ(sum.termination, PolytopeTermination::kSeedInCollision);
      continue;
    }
    ++built;
    expect_valid(P, sum, cloud, 0.3);
  }
  EXPECT_GE(built, 3);
}

TEST(PolytopeBuilder, DuplicatePointsChangeNothing) {
  const auto cloud = random_cloud(300, 12, {-3, -3, -1.5}, {4, 3, 1.5});
  std::vector<Eigen::Vector3d> dup;
  for (const auto& p : cloud)
    for (int k = 0; k < 3; ++k) dup.push_back(p);
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  int compared = 0;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector3d s(-1 + 0.2 * k, 0.1 * k - 1, 0), e = s + Eigen::Vector3d(1, 0, 0);
    Polytope a, b;
    PolytopeSummary sa, sb;
    const bool oa = builder.build(cloud, s, e, &a, &sa);
    ASSERT_EQ(oa, builder.build(dup, s, e, &b, &sb));
    if (!oa) continue;
    ++compared;
    EXPECT_EQ(a.normals, b.normals);
    EXPECT_EQ(a.offsets, b.offsets);
    EXPECT_EQ(sb.points_in_box, 3 * sa.points_in_box);
  }
  EXPECT_GE(compared, 3);
}

TEST(PolytopeBuilder, CoplanarWallGivesOnePlaneAtTheInflationRadius) {
  // A dense wall x = 1 in front of a seed along y: the polytope reaches x = 1 - r there.
  std::vector<Eigen::Vector3d> wall;
  for (int i = -40; i <= 40; ++i)
    for (int j = -20; j <= 20; ++j) wall.emplace_back(1.0, 0.1 * i, 0.1 * j);
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  Polytope P;
  PolytopeSummary s;
  ASSERT_TRUE(builder.build(wall, {0, -0.5, 0}, {0, 0.5, 0}, &P, &s)) << s.message;
  expect_valid(P, s, wall, 0.3);
  EXPECT_LE(P.size(), 8);
  EXPECT_TRUE(P.contains({0.69, 0.0, 0.0}));
  EXPECT_FALSE(P.contains({0.71, 0.0, 0.0}));
  EXPECT_TRUE(P.contains({-1.69, 0.0, 0.0}));  // the box on the free side
}

TEST(PolytopeBuilder, NonFiniteInputs) {
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  Polytope P;
  PolytopeSummary s;
  EXPECT_FALSE(builder.build(std::vector<Eigen::Vector3d>{}, {0, std::nan(""), 0}, {1, 0, 0}, &P, &s));
  EXPECT_EQ(s.termination, PolytopeTermination::kInvalidInput);
  EXPECT_NE(s.message.find("not finite"), std::string::npos);
  std::vector<Eigen::Vector3d> cloud = {{std::nan(""), 0, 0}, {0.5, 1.0, 0}, {INFINITY, 1, 1}};
  ASSERT_TRUE(builder.build(cloud, {0, 0, 0}, {1, 0, 0}, &P, &s)) << s.message;
  EXPECT_EQ(s.points_in_box, 1u);
  const PointGrid grid(cloud, 0.5);
  EXPECT_EQ(grid.size(), 1u);
  EXPECT_EQ(grid.dropped(), 2u);
}

TEST(PolytopeBuilder, HalfspaceCapIsMetByShrinkingTheBox) {
  // Points on a sphere shell around the seed need many halfspaces.
  std::vector<Eigen::Vector3d> shell;
  std::mt19937_64 rng(2);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 600; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    shell.push_back(Eigen::Vector3d(0.5, 0, 0) + (1.0 + 0.6 * std::abs(g(rng))) * d);
  }
  PolytopeOptions o = at_r03(PolytopeOptions{});
  o.max_halfspaces = 200;
  Polytope P;
  PolytopeSummary s;
  ASSERT_TRUE(PolytopeBuilder(o).build(shell, {0, 0, 0}, {1, 0, 0}, &P, &s));
  const int uncapped = P.size();
  ASSERT_GT(uncapped, 14);
  o.max_halfspaces = 14;
  PolytopeBuilder capped(o);
  ASSERT_TRUE(capped.build(shell, {0, 0, 0}, {1, 0, 0}, &P, &s)) << s.message;
  expect_valid(P, s, shell, 0.3);
  if (s.cap_exceeded) {
    EXPECT_GT(P.size(), 14);
    EXPECT_EQ(s.box_shrinks, 3);
  } else {
    EXPECT_LE(P.size(), 14);
    EXPECT_GE(s.box_shrinks, 1);
  }
  EXPECT_LE(s.halfspaces, std::max(14, uncapped));
}

TEST(PointGrid, CropMatchesBruteForce) {
  const auto cloud = random_cloud(5000, 17, {-7, -3, 0}, {9, 5, 2});
  for (double cell : {0.05, 0.5, 3.0}) {
    const PointGrid grid(cloud, cell);
    EXPECT_EQ(grid.size(), cloud.size());
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-10.0, 10.0);
    for (int q = 0; q < 50; ++q) {
      Eigen::Vector3d a(u(rng), u(rng), u(rng)), b(u(rng), u(rng), u(rng));
      const Eigen::Vector3d lo = a.cwiseMin(b), hi = a.cwiseMax(b);
      std::vector<Eigen::Vector3d> got;
      const size_t n = grid.crop(lo, hi, &got);
      size_t want = 0;
      for (const auto& p : cloud) want += (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
      EXPECT_EQ(n, want);
      EXPECT_EQ(got.size(), want);
      for (const auto& p : got) EXPECT_TRUE((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all());
    }
  }
  // A huge extent with a tiny cell: the cell grows to bound memory.
  const PointGrid coarse({{0, 0, 0}, {1e5, 1e5, 1e3}}, 0.01);
  EXPECT_GT(coarse.cell(), 0.01);
  std::vector<Eigen::Vector3d> got;
  EXPECT_EQ(coarse.crop({-1, -1, -1}, {1, 1, 1}, &got), 1u);
}

TEST(PolytopeBuilder, FarFromTheOriginIsTheSamePolytopeTranslatedAndInsideTheBox) {
  const auto cloud = random_cloud(400, 6, {-4, -4, -2}, {5, 4, 2});
  const Eigen::Vector3d shift(5000.0, -3000.0, 250.0);
  std::vector<Eigen::Vector3d> moved;
  for (const auto& p : cloud) moved.push_back(p + shift);
  PolytopeBuilder builder{at_r03(PolytopeOptions{})};
  int compared = 0;
  for (int k = 0; k < 20 && compared < 4; ++k) {
    const Eigen::Vector3d s(-1 + 0.15 * k, 0.1 * k - 1, 0), e = s + Eigen::Vector3d(0.9, 0.3, 0);
    Polytope a, b;
    PolytopeSummary sa, sb;
    const bool ok = builder.build(cloud, s, e, &a, &sa);
    ASSERT_EQ(ok, builder.build(moved, s + shift, e + shift, &b, &sb));
    if (!ok) continue;
    ++compared;
    expect_valid(b, sb, moved, 0.3);
    EXPECT_NEAR(b.volume_m3, a.volume_m3, 1e-6 * a.volume_m3);
    EXPECT_EQ(a.size(), b.size());
    // Inside the local box shrunk by r.
    const Eigen::Vector3d lo = (s.cwiseMin(e) - Eigen::Vector3d(2, 2, 1)).array() + 0.3;
    const Eigen::Vector3d hi = (s.cwiseMax(e) + Eigen::Vector3d(2, 2, 1)).array() - 0.3;
    for (const auto& v : ConvexPolyhedron::from_halfspaces(a.normals, a.offsets).vertices())
      EXPECT_TRUE((v.array() >= lo.array() - 1e-9).all() && (v.array() <= hi.array() + 1e-9).all());
  }
  EXPECT_GE(compared, 3);
}

TEST(PolytopeBuilder, ForestSeedsDefaultVolumeAtLeastFiriFourIterations) {
  ForestOptions fo;
  fo.seed = 21;
  fo.size = {20, 20};
  fo.target_points = 40000;
  const Forest forest = make_forest(fo);
  const PointGrid grid(forest.points, 0.5);
  PolytopeBuilder fast{at_r03(PolytopeOptions{})};
  PolytopeBuilder firi{at_r03(PolytopeOptions::firi_reference(4))};
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double v_fast = 0, v_firi = 0;
  int n = 0;
  std::vector<Eigen::Vector3d> local;
  for (int k = 0; k < 200 && n < 25; ++k) {
    const Eigen::Vector3d s(3 + 14 * u(rng), 3 + 14 * u(rng), 1 + u(rng));
    const double yaw = 6.283 * u(rng);
    const Eigen::Vector3d e = s + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
    Polytope a, b;
    PolytopeSummary sa, sb;
    if (!fast.build(grid, s, e, &a, &sa)) continue;
    ASSERT_TRUE(firi.build(grid, s, e, &b, &sb)) << sb.message;
    local.clear();
    grid.crop(Eigen::Vector3d(-1, -1, -1) * 10 + s, Eigen::Vector3d(1, 1, 1) * 10 + s, &local);
    expect_valid(a, sa, local, 0.3);
    expect_valid(b, sb, local, 0.3);
    v_fast += a.volume_m3;
    v_firi += b.volume_m3;
    ++n;
  }
  ASSERT_GE(n, 20);
  EXPECT_GE(v_fast, v_firi);
}

// Inputs of gust_bench_corridor (268k- and 128k-point forests, the seeds dumped by
// --dump) on which the previous default (MVIE metric, 3 rounds, clearance start) lost 12-15 % volume
// against the 4-iteration FIRI run; per input, not on the mean.
TEST(PolytopeBuilder, FormerLosersReachFiriFourVolumePerInput) {
  struct Case {
    uint64_t forest_seed;
    size_t points;
    Eigen::Vector3d s, e;
  };
  const Case cases[] = {
      {13, 268000, {15.949163, 15.838291, 1.042080}, {16.488598, 14.997673, 0.993387}},  // was 0.857
      {13, 268000, {24.026792, 25.372923, 1.303668}, {23.482765, 26.208646, 1.228821}},  // was 0.849
      {13, 268000, {35.397129, 12.438932, 1.704378}, {35.887617, 13.294474, 1.538637}},  // was 0.879
      {13, 268000, {11.102957, 2.780505, 1.221119}, {11.806469, 3.475362, 1.370262}},    // was 0.861
      {12, 128000, {13.312584, 14.171689, 1.735606}, {12.546768, 13.559634, 1.538341}},  // was 0.878
  };
  PolytopeBuilder fast{at_r03(PolytopeOptions{})};
  PolytopeBuilder firi{at_r03(PolytopeOptions::firi_reference(4))};
  PolytopeOptions old_default = at_r03(PolytopeOptions{});
  old_default.metric = SeparationMetric::kMvie;
  old_default.max_iterations = 3;
  old_default.convergence_tolerance = 0.02;
  old_default.initial_ellipsoid = InitialEllipsoid::kClearance;
  PolytopeBuilder old{old_default};
  uint64_t built_seed = 0;
  std::vector<Eigen::Vector3d> cloud;
  std::unique_ptr<PointGrid> grid;
  std::vector<Eigen::Vector3d> local;
  for (const Case& c : cases) {
    if (c.forest_seed != built_seed) {
      ForestOptions fo;
      fo.seed = c.forest_seed;
      fo.target_points = c.points;
      cloud = make_forest(fo).points;
      grid = std::make_unique<PointGrid>(cloud, 0.5);
      built_seed = c.forest_seed;
    }
    Polytope a, b, o;
    PolytopeSummary sa, sb, so;
    ASSERT_TRUE(fast.build(*grid, c.s, c.e, &a, &sa)) << sa.message;
    ASSERT_TRUE(firi.build(*grid, c.s, c.e, &b, &sb)) << sb.message;
    ASSERT_TRUE(old.build(*grid, c.s, c.e, &o, &so)) << so.message;
    local.clear();
    grid->crop(c.s.cwiseMin(c.e) - Eigen::Vector3d(3, 3, 2), c.s.cwiseMax(c.e) + Eigen::Vector3d(3, 3, 2), &local);
    expect_valid(a, sa, local, 0.3);
    EXPECT_GE(a.volume_m3, b.volume_m3) << "seed " << c.s.transpose() << " -> " << c.e.transpose();
    EXPECT_LT(o.volume_m3, 0.9 * b.volume_m3) << "no longer a former loser: " << c.s.transpose();
    EXPECT_GE(sa.best_round, 1);
    EXPECT_LE(sa.best_round, sa.iterations_used);
  }
}

// Inertia metric: every round's polytope is measured and the largest kept, and the rounds
// of a shorter run are a prefix of a longer one, so volume never drops with max_iterations.
TEST(PolytopeBuilder, InertiaRoundsNeverLoseVolume) {
  ForestOptions fo;
  fo.seed = 5;
  fo.size = {20, 20};
  fo.target_points = 40000;
  const Forest forest = make_forest(fo);
  const PointGrid grid(forest.points, 0.5);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int checked = 0, grew = 0;
  std::vector<Eigen::Vector3d> local;
  for (int k = 0; k < 100 && checked < 8; ++k) {
    const Eigen::Vector3d s(3 + 14 * u(rng), 3 + 14 * u(rng), 1 + u(rng));
    const double yaw = 6.283 * u(rng);
    const Eigen::Vector3d e = s + Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0.1);
    double previous = 0.0;
    bool ok = true;
    for (int rounds = 1; rounds <= 8 && ok; ++rounds) {
      PolytopeOptions o = at_r03(PolytopeOptions{});
      o.max_iterations = rounds;
      o.convergence_tolerance = 0.0;
      PolytopeBuilder builder(o);
      Polytope P;
      PolytopeSummary sum;
      ok = builder.build(grid, s, e, &P, &sum);
      if (!ok) break;
      EXPECT_GE(P.volume_m3, previous) << "rounds " << rounds;
      EXPECT_LE(sum.best_round, rounds);
      grew += P.volume_m3 > previous * 1.001 && rounds > 1 ? 1 : 0;
      previous = P.volume_m3;
      if (rounds == 8) {
        local.clear();
        grid.crop(s.cwiseMin(e) - Eigen::Vector3d(3, 3, 2), s.cwiseMax(e) + Eigen::Vector3d(3, 3, 2), &local);
        expect_valid(P, sum, local, 0.3);
      }
    }
    checked += ok ? 1 : 0;
  }
  EXPECT_GE(checked, 8);
  EXPECT_GT(grew, 8);  // later rounds do add volume
}

}  // namespace
}  // namespace gust::corridor
