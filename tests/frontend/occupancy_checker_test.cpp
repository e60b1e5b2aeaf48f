#include <gtest/gtest.h>

#include <random>

#include "forest_map.hpp"
#include "gust/frontend/kinodynamic_astar.hpp"
#include "gust/frontend/occupancy_checker.hpp"

namespace gust::frontend {
namespace {

struct ForestMap {
  std::vector<test_worlds::Tree> trees;
  mapping::OccupancyView view;
  std::vector<Eigen::Vector3d> occupied;  // voxel centres
};

ForestMap make_map(uint64_t seed) {
  test_worlds::ForestSpec spec;
  spec.region_min = {-3.5, -3.5};
  spec.region_max = {3.5, 3.5};
  spec.count = 14;
  auto trees = test_worlds::random_forest(spec, seed);
  std::string error;
  auto view = test_worlds::forest_view(trees, {0, 0, 1.5}, {4, 4, 2}, 0.1, true, &error);
  if (!view) ADD_FAILURE() << error;
  auto occupied = view->occupied_centers_in_box(view->min_bound(), view->max_bound());
  return {std::move(trees), std::move(*view), std::move(occupied)};
}

// Free iff no occupied voxel cube (edge `res`, centre c) is within r of p; outside the
// window, or within r of its faces, counts as occupied (the view's default policy).
bool brute_free(const ForestMap& m, const Eigen::Vector3d& p, double r) {
  const Eigen::Vector3d lo = m.view.min_bound(), hi = m.view.max_bound();
  for (int a = 0; a < 3; ++a)
    if (p[a] - lo[a] <= r || hi[a] - p[a] <= r) return false;
  const double h = 0.5 * m.view.resolution();
  for (const Eigen::Vector3d& c : m.occupied) {
    const Eigen::Vector3d d = ((p - c).cwiseAbs().array() - h).max(0.0).matrix();
    if (d.norm() <= r) return false;
  }
  return true;
}

TEST(OccupancyViewChecker, AgreesWithBruteForceOverTheOccupiedVoxels) {
  const ForestMap m = make_map(3);
  ASSERT_GT(m.occupied.size(), 1000u);
  OccupancyViewChecker checker(m.view);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-4.2, 4.2), uz(-0.7, 3.7);
  int free = 0, blocked = 0;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    const bool f = checker.is_free(p, 0.3);
    ASSERT_EQ(f, brute_free(m, p, 0.3)) << p.transpose();
    (f ? free : blocked)++;
  }
  EXPECT_GT(free, 300);
  EXPECT_GT(blocked, 300);
  EXPECT_FALSE(checker.is_free({std::nan(""), 0, 1}, 0.3));
  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(checker.known_region(&lo, &hi));
  EXPECT_EQ(lo, m.view.min_bound());
  EXPECT_EQ(hi, m.view.max_bound());
}

TEST(InflatedViewChecker, AnswersExactlyLikeTheView) {
  for (uint64_t seed : {3, 7}) {
    const ForestMap m = make_map(seed);
    const OccupancyViewChecker exact(m.view);
    const InflatedViewChecker fast(m.view, 0.3);
    EXPECT_GT(fast.boundary_voxels(), 0u);
    EXPECT_LT(fast.boundary_voxels(), fast.voxels() / 4);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(-4.3, 4.3), uz(-0.8, 3.8);
    for (int i = 0; i < 200000; ++i) {
      const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
      ASSERT_EQ(fast.is_free(p, 0.3), exact.is_free(p, 0.3)) << p.transpose();
    }
    // Another radius: the view answers.
    for (int i = 0; i < 2000; ++i) {
      const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
      ASSERT_EQ(fast.is_free(p, 0.45), exact.is_free(p, 0.45)) << p.transpose();
    }
    // Grid points (voxel faces and corners) exactly.
    for (double x = -4.0; x <= 4.0; x += 0.1)
      for (double y = -1.0; y <= 1.0; y += 0.1)
        ASSERT_EQ(fast.is_free({x, y, 0.3}, 0.3), exact.is_free({x, y, 0.3}, 0.3)) << x << " " << y;
  }
  EXPECT_THROW(InflatedViewChecker(make_map(3).view, -1.0), std::invalid_argument);
}

TEST(InflatedViewChecker, FollowsAConservativeUnknownPolicy) {
  // Unknown inside the window occupied (the hollow trunks become solid); outside free.
  test_worlds::ForestSpec spec;
  spec.region_min = {-3.5, -3.5};
  spec.region_max = {3.5, 3.5};
  spec.count = 14;
  const auto trees = test_worlds::random_forest(spec, 8);
  mapping::OccupancyPolicy policy;
  policy.unknown_in_window = mapping::UnknownPolicy::kOccupied;
  policy.outside_window = mapping::UnknownPolicy::kFree;
  std::string error;
  const auto view = test_worlds::forest_view(trees, {0, 0, 1.5}, {4, 4, 2}, 0.1, true, &error, policy);
  ASSERT_TRUE(view) << error;
  const OccupancyViewChecker exact(*view);
  const InflatedViewChecker fast(*view, 0.3);
  Eigen::Vector3d lo, hi;
  EXPECT_FALSE(fast.known_region(&lo, &hi));
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> ux(-4.5, 4.5), uz(-1.0, 4.0);
  int free = 0;
  for (int i = 0; i < 50000; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    const bool f = fast.is_free(p, 0.3);
    ASSERT_EQ(f, exact.is_free(p, 0.3)) << p.transpose();
    free += f;
  }
  EXPECT_GT(free, 1000);  // the scanned shell and outside the window
}

TEST(OccupancyViewChecker, KnownRegionIsTheWindow) {
  const ForestMap m = make_map(3);
  OccupancyViewChecker checker(m.view);
  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(checker.known_region(&lo, &hi));
  EXPECT_EQ(lo, m.view.min_bound());
  EXPECT_EQ(hi, m.view.max_bound());
}

TEST(OccupancyViewChecker, MapIsAtLeastAsConservativeAsTheTrees) {
  const ForestMap m = make_map(4);
  OccupancyViewChecker checker(m.view);
  const AnalyticCollisionChecker truth =
      test_worlds::analytic_forest(m.trees, m.view.min_bound(), m.view.max_bound());
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> ux(-3.5, 3.5), uz(0.2, 3.0);
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    // Free on the map (outside the hollow trunks) implies free in truth, up to the 0.03 m
    // the surface samples may lie from the true surface.
    bool inside_trunk = false;
    for (const auto& t : m.trees)
      if ((p.head<2>() - t.center).norm() < t.radius) inside_trunk = true;
    if (!inside_trunk && checker.is_free(p, 0.3)) {
      ASSERT_TRUE(truth.is_free(p, 0.27)) << p.transpose();
    }
  }
}

TEST(OccupancyViewChecker, SearchOnARealMapIsCollisionFree) {
  KinodynamicAstar astar(SearchOptions{});
  int solved = 0;
  for (uint64_t seed = 10; seed < 16; ++seed) {
    const ForestMap m = make_map(seed);
    InflatedViewChecker checker(m.view, astar.options().inflation_radius);
    SearchProblem p;
    p.start_p = {-3.0, -2.5, 1.0};
    p.goal_p = {2.8, 1.8, 1.5};  // 7.2 m: within the horizon
    p.nominal_force = {0, 2, 0};
    p.start_a = p.nominal_force;
    // Nudge start and goal off the trees (the forest is random).
    for (Eigen::Vector3d* q : {&p.start_p, &p.goal_p})
      for (int k = 0; k < 20 && !checker.is_free(*q, 0.3); ++k) q->y() += 0.1;
    ASSERT_TRUE(checker.is_free(p.start_p, 0.3) && checker.is_free(p.goal_p, 0.3)) << seed;
    SearchResult path;
    const SearchSummary s = astar.search(p, checker, &path);
    ASSERT_EQ(s.status, SearchStatus::kSuccess) << "seed " << seed << ": " << s.brief();
    // Between checks (1/30 s apart) the path keeps inflation - half a step: >= 0.242 m.
    for (double t = 0; t <= path.duration(); t += 0.01)
      ASSERT_TRUE(brute_free(m, path.sample(t).p, 0.24)) << "seed " << seed << " t " << t;
    ++solved;
  }
  EXPECT_EQ(solved, 6);
}

}  // namespace
}  // namespace gust::frontend
