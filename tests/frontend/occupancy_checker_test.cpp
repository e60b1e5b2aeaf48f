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

TEST(InflatedViewChecker, GuideGridMarksWhatIsClearlyFreeAndNotTheTrunks) {
  const ForestMap m = make_map(7);
  const InflatedViewChecker fast(m.view, 0.3);
  const GuideGrid* g = fast.guide_grid();
  ASSERT_NE(g, nullptr);
  EXPECT_DOUBLE_EQ(g->cell, 0.2);
  EXPECT_DOUBLE_EQ(g->radius, 0.3);
  EXPECT_EQ(g->dims[0], 40);
  EXPECT_EQ(g->dims[2], 20);
  ASSERT_EQ(g->passable.size(), 40u * 40u * 20u);
  const auto cell_of = [&](const Eigen::Vector3d& p) {
    std::array<int, 3> c;
    for (int a = 0; a < 3; ++a) c[static_cast<size_t>(a)] = static_cast<int>(std::floor((p[a] - g->min[a]) / g->cell));
    return g->passable[static_cast<size_t>(c[0] + g->dims[0] * (c[1] + g->dims[1] * c[2]))];
  };
  // Free with the label cell's diagonal (0.087 m) to spare: its label cell is free, so its
  // guide cell is passable. A trunk's axis (inside the hollow trunk, within 0.3 m of its
  // wall) is not.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-3.6, 3.6), uz(0.0, 3.2);
  int clear = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    if (!brute_free(m, p, 0.39)) continue;
    ++clear;
    ASSERT_TRUE(cell_of(p)) << p.transpose();
  }
  EXPECT_GT(clear, 2000);
  for (const auto& t : m.trees) {
    if (t.radius < 0.3) {
      EXPECT_FALSE(cell_of({t.center.x(), t.center.y(), 1.5})) << t.center.transpose();
    }
  }
  // Off with the labels (a radius of hundreds of voxels).
  EXPECT_EQ(InflatedViewChecker(m.view, 30.0).guide_grid(), nullptr);
}

TEST(InflatedViewChecker, GuideSteersASearchOutOfAPocket) {
  // A wall of trunks between start and goal with wings toward the start: a pocket the
  // heuristic alone fills before it goes around.
  std::vector<test_worlds::Tree> trees;
  for (double y = -2.0; y <= 2.01; y += 0.3) trees.push_back({{0.5, y}, 0.2, 4.0});
  for (double x = -1.3; x < 0.5; x += 0.3) {
    trees.push_back({{x, -2.0}, 0.2, 4.0});
    trees.push_back({{x, 2.0}, 0.2, 4.0});
  }
  std::string error;
  const auto view = test_worlds::forest_view(trees, {0, 0, 1.5}, {4, 4, 2}, 0.1, true, &error);
  ASSERT_TRUE(view) << error;
  const InflatedViewChecker checker(*view, 0.3);
  SearchProblem p;
  p.start_p = {-1.0, 0.0, 1.5};
  p.goal_p = {2.5, 0.0, 1.5};
  ASSERT_TRUE(checker.is_free(p.start_p, 0.3) && checker.is_free(p.goal_p, 0.3));
  const auto run = [&](int guide_after, SearchResult* path) {
    SearchOptions o;
    o.guide_after_expansions = guide_after;
    o.time_budget_ms = 1e5;  // expansions decide, not the clock
    KinodynamicAstar astar(o);
    return astar.search(p, checker, path);
  };
  SearchResult guided_path, plain_path;
  const SearchSummary guided = run(100, &guided_path);
  const SearchSummary plain = run(0, &plain_path);
  ASSERT_EQ(guided.status, SearchStatus::kSuccess) << guided.brief();
  ASSERT_EQ(plain.status, SearchStatus::kSuccess) << plain.brief();
  EXPECT_TRUE(guided.guided);
  EXPECT_FALSE(plain.guided);
  EXPECT_GT(guided.expanded_nodes, 100);
  EXPECT_LT(2 * guided.expanded_nodes, plain.expanded_nodes) << guided.brief() << " vs " << plain.brief();
  // The guide only orders the search: the path is checked like any other.
  const OccupancyViewChecker exact(*view);
  for (double t = 0; t <= guided_path.duration(); t += 0.02)
    ASSERT_TRUE(exact.is_free(guided_path.sample(t).p, 0.24)) << t;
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
  int solved = 0, rejected = 0;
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
    rejected += s.rejected_nodes;
  }
  EXPECT_EQ(solved, 6);
  // Sub-steps are checked lazily (when a node is popped): some nodes were generated with a
  // free end and rejected later, and the paths above are still free at every sub-step.
  EXPECT_GT(rejected, 0);
}

}  // namespace
}  // namespace gust::frontend
