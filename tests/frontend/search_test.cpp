#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "forest_map.hpp"
#include "gust/frontend/geofence.hpp"
#include "gust/frontend/kinodynamic_astar.hpp"

namespace gust::frontend {
namespace {

using test_worlds::analytic_forest;
using test_worlds::random_forest;

constexpr double kTol = 1e-9;

SearchProblem problem(const Eigen::Vector3d& start, const Eigen::Vector3d& goal,
                      const Eigen::Vector3d& force = Eigen::Vector3d::Zero()) {
  SearchProblem p;
  p.start_p = start;
  p.goal_p = goal;
  p.nominal_force = force;
  p.start_a = force;  // hovering: zero input, the force acting
  return p;
}

// Exact open-loop rollout of the double integrator p'' = r(t) + force from the path's
// start state, r(t) = the path's input acceleration. Integrates each piece between
// `dt` grid points and segment joints with the exact rule for a linear acceleration
// (the pieces are at most cubic in position), so the result equals the path only when the
// path really is the motion that input produces under that force.
struct Rollout {
  std::vector<double> t;
  std::vector<Eigen::Vector3d> p, v;
};
Rollout roll_out(const SearchResult& path, const Eigen::Vector3d& force, double dt) {
  Rollout r;
  Eigen::Vector3d p = path.sample(0).p, v = path.sample(0).v;
  std::vector<double> knots;
  for (const PathSegment& s : path.segments) knots.push_back(s.t_start);
  knots.push_back(path.duration());
  for (double t = dt; t < path.duration(); t += dt) knots.push_back(t);
  std::sort(knots.begin(), knots.end());
  r.t.push_back(0);
  r.p.push_back(p);
  r.v.push_back(v);
  for (size_t k = 1; k < knots.size(); ++k) {
    const double t0 = knots[k - 1], h = knots[k] - t0;
    if (h < 1e-12) continue;
    // Input evaluated inside the piece (right-continuous at joints).
    const Eigen::Vector3d a0 = path.input_acceleration(t0 + 1e-12 * h) + force;
    const Eigen::Vector3d a1 = path.input_acceleration(knots[k] - 1e-12 * h) + force;
    p += h * v + h * h * (a0 / 3.0 + a1 / 6.0);
    v += 0.5 * h * (a0 + a1);
    r.t.push_back(knots[k]);
    r.p.push_back(p);
    r.v.push_back(v);
  }
  return r;
}

double min_clearance(const Rollout& r, const AnalyticCollisionChecker& world) {
  double c = std::numeric_limits<double>::infinity();
  for (const auto& p : r.p) c = std::min(c, world.clearance(p));
  return c;
}

void expect_limits(const SearchResult& path, const SearchOptions& o) {
  for (double t = 0; t <= path.duration(); t += 0.005) {
    const PathState s = path.sample(t);
    EXPECT_LE(s.v.cwiseAbs().maxCoeff(), o.max_vel + 1e-6) << "t " << t;
    EXPECT_LE(path.input_acceleration(t).cwiseAbs().maxCoeff(), o.max_acc + 1e-6) << "t " << t;
  }
}

void expect_continuous(const SearchResult& path) {
  for (size_t k = 1; k < path.segments.size(); ++k) {
    const PathSegment& a = path.segments[k - 1];
    const PathSegment& b = path.segments[k];
    EXPECT_NEAR(a.t_start + a.duration, b.t_start, kTol);
    const double d = a.duration;
    const Eigen::Vector3d pa = a.coeffs.col(0) + d * (a.coeffs.col(1) + d * (a.coeffs.col(2) + d * a.coeffs.col(3)));
    const Eigen::Vector3d va = a.coeffs.col(1) + d * (2 * a.coeffs.col(2) + 3 * d * a.coeffs.col(3));
    EXPECT_LT((pa - b.coeffs.col(0)).norm(), 1e-9) << "joint " << k;
    EXPECT_LT((va - b.coeffs.col(1)).norm(), 1e-9) << "joint " << k;
  }
}

TEST(KinodynamicAstar, FreeSpaceReachesTheGoalExactly) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, {5, 2, 1.5}), empty, &path);
  ASSERT_EQ(s.status, SearchStatus::kSuccess) << s.brief();
  EXPECT_TRUE(s.usable);
  EXPECT_TRUE(s.reaches_goal);
  EXPECT_FALSE(s.partial);
  EXPECT_TRUE(path.reaches_goal);
  ASSERT_FALSE(path.empty());
  EXPECT_TRUE(path.segments.back().shot);
  const PathState end = path.sample(path.duration());
  EXPECT_LT((end.p - Eigen::Vector3d(5, 2, 1.5)).norm(), 1e-9);
  EXPECT_LT(end.v.norm(), 1e-9);
  EXPECT_NEAR(s.path_duration, path.duration(), kTol);
  EXPECT_GT(s.expanded_nodes, 0);
  EXPECT_EQ(s.max_expansions, SearchOptions{}.max_expansions);
  EXPECT_GT(s.cost, 0.0);
  expect_continuous(path);
  expect_limits(path, astar.options());
  // 5.4 m at <= 2 m/s per axis: at least 2.5 s, and not absurdly slow.
  EXPECT_GT(path.duration(), 2.5);
  EXPECT_LT(path.duration(), 10.0);
}

TEST(KinodynamicAstar, ShotEndsAtTheGoalWithTheForceIncluded) {
  const Eigen::Vector3d force(0.0, 2.0, 0.0), goal(1.8, 0.6, 1.2);
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  SearchResult path;
  // Within shot_distance: the root's shot connects directly.
  const auto s = astar.search(problem({0, 0, 1}, goal, force), empty, &path);
  ASSERT_EQ(s.status, SearchStatus::kSuccess) << s.brief();
  ASSERT_TRUE(path.segments.back().shot);
  EXPECT_EQ(path.nominal_force, force);
  EXPECT_EQ(s.nominal_force, force);
  // Rolled out with the force, the path's input lands exactly on the goal at rest.
  const Rollout r = roll_out(path, force, 0.01);
  EXPECT_LT((r.p.back() - goal).norm(), 1e-6);
  EXPECT_LT(r.v.back().norm(), 1e-6);
  // The same input without the force misses by about 1/2 b T^2 on y: the shot accounts for
  // the force (the released shot ignored it).
  const Rollout no_force = roll_out(path, Eigen::Vector3d::Zero(), 0.01);
  const double t = path.duration();
  EXPECT_NEAR((goal - no_force.p.back()).y(), 0.5 * force.y() * t * t, 1e-6);
  expect_limits(path, astar.options());
}

TEST(KinodynamicAstar, LateralForceChangesThePathAndItsRolloutIsCollisionFree) {
  const Eigen::Vector3d force(0.0, 2.0, 0.0);
  const Eigen::Vector3d lo(-1.5, -6, -1), hi(10, 6, 4);
  KinodynamicAstar astar(SearchOptions{});
  int compared = 0;
  for (uint64_t seed = 1; seed <= 12; ++seed) {
    test_worlds::ForestSpec spec;
    spec.region_min = {1.0, -4.0};
    spec.region_max = {7.0, 4.0};
    spec.count = 14;
    const auto trees = random_forest(spec, seed);
    const AnalyticCollisionChecker world = analytic_forest(trees, lo, hi);
    const Eigen::Vector3d start(-0.5, 0, 1.2), goal(6.8, (seed % 3) - 1.0, 1.5);  // < 7.5 m
    SearchResult with, without;
    const auto s1 = astar.search(problem(start, goal, force), world, &with);
    const auto s0 = astar.search(problem(start, goal), world, &without);
    ASSERT_EQ(s1.status, SearchStatus::kSuccess) << "seed " << seed << ": " << s1.brief();
    ASSERT_EQ(s0.status, SearchStatus::kSuccess) << "seed " << seed << ": " << s0.brief();
    expect_limits(with, astar.options());
    expect_continuous(with);

    // The path differs: its inputs lean against the force.
    double max_gap = 0.0, mean_input_y = 0.0;
    int n = 0;
    for (double t = 0; t < std::max(with.duration(), without.duration()); t += 0.05) {
      max_gap = std::max(max_gap, (with.sample(t).p - without.sample(t).p).norm());
      if (t < with.duration()) {
        mean_input_y += with.input_acceleration(t).y();
        ++n;
      }
    }
    EXPECT_GT(max_gap, 0.1) << "seed " << seed;
    EXPECT_LT(mean_input_y / n, -0.5) << "seed " << seed << ": must push against +y";

    // Open loop with that force: the rollout is the planned path and clears every tree by
    // the guaranteed margin, inflation minus half a check step (0.3 - 0.058 m), more than
    // the vehicle's 0.22 m radius.
    const Rollout r = roll_out(with, force, 0.005);
    EXPECT_LT((r.p.back() - s1.goal_used).norm(), 1e-6) << "seed " << seed;
    for (size_t k = 0; k < r.t.size(); ++k)
      ASSERT_LT((r.p[k] - with.sample(r.t[k]).p).norm(), 1e-6) << "seed " << seed;
    EXPECT_GT(min_clearance(r, world), 0.24) << "seed " << seed;

    // The force-blind path flown under the force drifts off: more than 1 m at its end.
    const Rollout blind = roll_out(without, force, 0.005);
    EXPECT_GT((blind.p.back() - goal).norm(), 1.0) << "seed " << seed;
    ++compared;
  }
  EXPECT_EQ(compared, 12);
}

TEST(KinodynamicAstar, ForceBalanceLevelIsAnInputLevel) {
  KinodynamicAstar astar(SearchOptions{});
  const auto l = astar.input_levels_for({0.0, 2.0, -1.0});
  EXPECT_EQ(l[0], (std::vector<double>{-3.0, -1.5, 0.0, 1.5, 3.0}));
  EXPECT_EQ(l[1], (std::vector<double>{-3.0, -2.0, 0.0, 1.5, 3.0}));
  EXPECT_EQ(l[2], (std::vector<double>{-3.0, -1.5, 0.0, 1.0, 3.0}));  // 1.5 is nearest to +1
  // Beyond max_acc no input balances it: levels unchanged.
  EXPECT_EQ(astar.input_levels_for({0, 0, 4.0})[2], (std::vector<double>{-3, -1.5, 0, 1.5, 3}));
  SearchOptions off;
  off.force_balance_level = false;
  EXPECT_EQ(KinodynamicAstar(off).input_levels_for({0, 2, 0})[1],
            (std::vector<double>{-3, -1.5, 0, 1.5, 3}));
}

TEST(KinodynamicAstar, StartInCollisionFailsCleanly) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker world;
  world.add_sphere({0.2, 0, 1}, 0.2);
  SearchResult path;
  path.segments.resize(3);  // stale content must be cleared
  const auto s = astar.search(problem({0, 0, 1}, {4, 0, 1}), world, &path);
  EXPECT_EQ(s.status, SearchStatus::kStartInCollision);
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(path.empty());
  EXPECT_EQ(s.expanded_nodes, 0);
  EXPECT_NE(s.message.find("start"), std::string::npos) << s.message;
  EXPECT_NE(s.brief().find("kStartInCollision"), std::string::npos);
}

TEST(KinodynamicAstar, OccupiedGoalIsReplacedByTheNearestFreePoint) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker world;
  const Eigen::Vector3d goal(4, 0, 1);
  world.add_sphere(goal + Eigen::Vector3d(0.1, 0, 0), 0.3);
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, goal), world, &path);
  ASSERT_EQ(s.status, SearchStatus::kSuccess) << s.brief();
  EXPECT_TRUE(s.goal_substituted);
  EXPECT_TRUE(world.is_free(s.goal_used, astar.options().inflation_radius));
  EXPECT_LE((s.goal_used - goal).norm(), astar.options().goal_search_radius + 1e-9);
  // Nearest free lattice point: 0.6 m from the sphere centre (4.1, 0, 1) is needed, so
  // (-0.5, 0, 0) (exactly 0.6) is not free and (-0.5, +-0.1, 0) or (-0.5, 0, +-0.1) is.
  EXPECT_NEAR((s.goal_used - goal).norm(), std::sqrt(0.26), 1e-9);
  EXPECT_LT((path.sample(path.duration()).p - s.goal_used).norm(), 1e-9);
  EXPECT_EQ(path.goal, s.goal_used);
  EXPECT_NE(s.message.find("substitute"), std::string::npos) << s.message;
}

// Issue 20: a goal inside a wall moves to the wall's face toward the vehicle, never to the
// (nearer) face behind it.
TEST(KinodynamicAstar, OccupiedGoalMovesOnlyToTheVehiclesSide) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker world;
  world.add_box({3.9, -2, -1}, {4.3, 2, 3});
  const Eigen::Vector3d goal(4.25, 0, 1);  // 0.35 m behind the far face's free space, 0.65 m in front
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, goal), world, &path);
  ASSERT_EQ(s.status, SearchStatus::kSuccess) << s.brief();
  EXPECT_TRUE(s.goal_substituted);
  EXPECT_LT(s.goal_used.x(), 3.9 - 0.3 + 1e-9) << s.goal_used.transpose();
  EXPECT_NEAR((s.goal_used - goal).norm(), 0.7, 0.06);
  EXPECT_TRUE(world.is_free(s.goal_used, 0.3));
  // From behind the wall, the same goal moves to the far face.
  const auto back = astar.search(problem({8, 0, 1}, goal), world, &path);
  ASSERT_EQ(back.status, SearchStatus::kSuccess) << back.brief();
  EXPECT_GT(back.goal_used.x(), 4.3 + 0.3 - 1e-9);
}

// Issue 20: the planner never leaves the geofence, partial paths to a 1 km goal included,
// even when the force would carry it out (drifting is free).
TEST(KinodynamicAstar, PathsStayInsideTheGeofence) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  Geofence fence;
  fence.min = {-1, -0.6, 0.4};
  fence.max = {2000, 0.6, 1.6};
  const FencedChecker fenced(empty, fence);
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, {1000, 0, 1}, {0, 1.5, 0}), fenced, &path);
  ASSERT_EQ(s.status, SearchStatus::kPartial) << s.brief();
  for (double t = 0; t <= path.duration(); t += 0.005)
    ASSERT_TRUE(fence.contains(path.sample(t).p)) << t << ": " << path.sample(t).p.transpose();
  EXPECT_GT(path.sample(path.duration()).p.x(), 7.0);
  // The fence is the known region (the horizon is clipped to it); outside is blocked.
  Eigen::Vector3d lo, hi;
  ASSERT_TRUE(fenced.known_region(&lo, &hi));
  EXPECT_EQ(lo, fence.min);
  EXPECT_FALSE(fenced.is_free({0, 0.7, 1}, 0.0));
  EXPECT_EQ(fenced.quick_check({0, 0, 2}, 0.1), QuickCheck::kBlocked);
}

TEST(Geofence, ValidatesAndDescribes) {
  Geofence g;
  EXPECT_EQ(g.validate(), "");
  EXPECT_TRUE(g.contains({9999, -9999, 0}));
  EXPECT_FALSE(g.contains({1e5, 0, 0}));
  EXPECT_FALSE(g.contains({std::nan(""), 0, 0}));
  g.max = {1, -2e4, 1};
  EXPECT_EQ(g.validate(), "geofence.max = (1, -20000, 1): must be > geofence.min (-10000, -10000, -10000) on every axis");
  g = Geofence{};
  g.min = {0, std::nan(""), 0};
  EXPECT_EQ(g.validate().rfind("geofence.min = ", 0), 0u);
  EXPECT_EQ(Geofence{}.describe(), "(-10000, -10000, -10000) .. (10000, 10000, 10000)");
}

TEST(KinodynamicAstar, GoalDeepInAnObstacleFails) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker world;
  world.add_box({3, -2, -1}, {6, 2, 3});
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, {4.5, 0, 1}), world, &path);
  EXPECT_EQ(s.status, SearchStatus::kGoalInCollision);
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(path.empty());
  EXPECT_NE(s.message.find("no free point on the vehicle's side within 1 m"), std::string::npos) << s.message;
}

// A hollow box: the inside is free and unreachable from outside.
void add_hollow_box(AnalyticCollisionChecker* w, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                    double wall) {
  const Eigen::Vector3d t(wall, wall, wall);
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d l = lo - t, h = hi + t;
    h[a] = lo[a];
    w->add_box(l, h);
    l = lo - t;
    h = hi + t;
    l[a] = hi[a];
    w->add_box(l, h);
  }
}

TEST(KinodynamicAstar, UnreachableGoalExhaustsTheSmallReachableSetAndFails) {
  // The START is boxed in a 1.4 m cell: every reachable state is expanded quickly.
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker world({-10, -10, -1}, {10, 10, 5});
  add_hollow_box(&world, {-0.7, -0.7, 0.3}, {0.7, 0.7, 1.7}, 0.1);
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, {4, 0, 1}), world, &path);
  EXPECT_EQ(s.status, SearchStatus::kNoPath) << s.brief();
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(path.empty());
  EXPECT_LT(s.expanded_nodes, 5000);
  EXPECT_NE(s.message.find("every reachable state was expanded"), std::string::npos);
}

TEST(KinodynamicAstar, UnreachableGoalInABigWorldStopsAtTheExpansionCap) {
  SearchOptions o;
  o.max_expansions = 1500;
  o.time_budget_ms = 1e6;  // the cap, not the clock, must stop it
  KinodynamicAstar astar(o);
  AnalyticCollisionChecker world({-10, -10, -1}, {10, 10, 5});
  add_hollow_box(&world, {3.3, -0.7, 0.3}, {4.7, 0.7, 1.7}, 0.1);
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, {4, 0, 1}), world, &path);
  EXPECT_EQ(s.status, SearchStatus::kMaxExpansions) << s.brief();
  EXPECT_EQ(s.expanded_nodes, 1500);
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(path.empty());
  EXPECT_GT(s.collision_checks, s.expanded_nodes);
}

TEST(KinodynamicAstar, TimeBudgetStopsTheSearch) {
  SearchOptions o;
  o.time_budget_ms = 1e-6;  // exceeded by the first budget check (every 16 expansions)
  KinodynamicAstar astar(o);
  AnalyticCollisionChecker world({-10, -10, -1}, {10, 10, 5});
  add_hollow_box(&world, {3.3, -0.7, 0.3}, {4.7, 0.7, 1.7}, 0.1);
  SearchResult path;
  const auto s = astar.search(problem({0, 0, 1}, {4, 0, 1}), world, &path);
  EXPECT_EQ(s.status, SearchStatus::kTimeBudgetExceeded) << s.brief();
  EXPECT_EQ(s.expanded_nodes, 16);
  EXPECT_FALSE(s.usable);
  EXPECT_TRUE(path.empty());
  EXPECT_NE(s.message.find("time budget"), std::string::npos);
}

TEST(KinodynamicAstar, FarGoalGivesAPartialPathToTheHorizon) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  const Eigen::Vector3d start(0, 0, 1), goal(20, 5, 1);
  SearchResult path;
  const auto s = astar.search(problem(start, goal, {0, 1, 0}), empty, &path);
  ASSERT_EQ(s.status, SearchStatus::kPartial) << s.brief();
  EXPECT_TRUE(s.usable);
  EXPECT_TRUE(s.partial);
  EXPECT_TRUE(s.far_goal);
  EXPECT_FALSE(s.reaches_goal);
  EXPECT_TRUE(path.partial);
  EXPECT_FALSE(path.reaches_goal);
  EXPECT_DOUBLE_EQ(s.horizon_used, 7.5);
  const Eigen::Vector3d end = path.sample(path.duration()).p;
  EXPECT_GE((end - start).norm(), 7.5);
  EXPECT_LT((end - start).norm(), 7.5 + 2.0 * std::sqrt(3.0) * 0.5 + 1e-6);  // one primitive
  EXPECT_LT((end - goal).norm(), (start - goal).norm() - 7.0);
  for (const PathSegment& seg : path.segments) EXPECT_FALSE(seg.shot);
  expect_limits(path, astar.options());
}

TEST(KinodynamicAstar, GoalOutsideTheKnownRegionGivesAPartialPathToItsEdge) {
  // Goal within 7.5 m but outside the map window: partial toward it, not "goal occupied".
  KinodynamicAstar astar(SearchOptions{});
  const AnalyticCollisionChecker window({-6, -6, -2}, {6, 6, 4});
  const Eigen::Vector3d start(0, 0, 1), goal(7, 0, 1);
  SearchResult path;
  const auto s = astar.search(problem(start, goal), window, &path);
  ASSERT_EQ(s.status, SearchStatus::kPartial) << s.brief();
  EXPECT_NEAR(s.horizon_used, 6.0 - 0.3 - 0.1, 1e-9);
  const Eigen::Vector3d end = path.sample(path.duration()).p;
  EXPECT_GE(end.x(), 5.6 - 1e-9);
  EXPECT_TRUE(window.is_free(end, 0.3));
}

TEST(KinodynamicAstar, BadInputIsRejected) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  SearchResult path;
  auto p = problem({0, 0, 1}, {3, 0, 1});
  p.nominal_force.x() = std::nan("");
  auto s = astar.search(p, empty, &path);
  EXPECT_EQ(s.status, SearchStatus::kInvalidInput);
  EXPECT_TRUE(path.empty());
  p = problem({0, 0, 1}, {3, 0, 1});
  p.goal_v = {2.5, 0, 0};
  s = astar.search(p, empty, &path);
  EXPECT_EQ(s.status, SearchStatus::kInvalidInput);
  EXPECT_NE(s.message.find("max_vel"), std::string::npos) << s.message;
  SearchOptions bad;
  bad.tau = -1;
  EXPECT_THROW(KinodynamicAstar{bad}, std::invalid_argument);
}

TEST(KinodynamicAstar, PathStartsAtTheMovingStartState) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  auto p = problem({0, 0, 1}, {6, 0, 1}, {0, 1, 0});
  p.start_v = {1.0, -0.5, 0.2};
  p.start_a = {1.0, 0.5, 0.0};  // total: input (1, -0.5, 0) plus the force
  SearchResult path;
  const auto s = astar.search(p, empty, &path);
  ASSERT_EQ(s.status, SearchStatus::kSuccess) << s.brief();
  EXPECT_EQ(path.sample(0.0).p, p.start_p);
  EXPECT_LT((path.sample(0.0).v - p.start_v).norm(), 1e-12);
  EXPECT_LE(path.segments.front().duration, astar.options().tau + 1e-12);
  expect_limits(path, astar.options());
}

TEST(KinodynamicAstar, RepeatedSearchesAreIdenticalAndIndependent) {
  KinodynamicAstar astar(SearchOptions{});
  test_worlds::ForestSpec spec;
  const auto trees = random_forest(spec, 99);
  const auto world = analytic_forest(trees, {-6, -6, -1}, {6, 6, 4});
  const auto a = problem({-5.5, -5.5, 1}, {5, 4, 1.5}, {0, 2, 0});
  const auto b = problem({5.5, -5, 1}, {-4, 5, 2}, {1, 0, 0});
  SearchResult first, other, again;
  const auto s1 = astar.search(a, world, &first);
  astar.search(b, world, &other);
  const auto s2 = astar.search(a, world, &again);
  ASSERT_EQ(s1.status, s2.status);
  EXPECT_EQ(s1.expanded_nodes, s2.expanded_nodes);
  ASSERT_EQ(first.segments.size(), again.segments.size());
  for (size_t k = 0; k < first.segments.size(); ++k)
    EXPECT_EQ(first.segments[k].coeffs, again.segments[k].coeffs);
}

}  // namespace
}  // namespace gust::frontend
