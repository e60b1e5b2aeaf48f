// Property test of the one clearance rule (gust/frontend/clearance.hpp): over many random
// maps (boxes, cylinders, voxel clouds through the real mapping pipeline) and random
// start / goal / force, every path the front-end's search returns gets a corridor from the
// corridor library's own check (CorridorBuilder: no seed segment within
// polytope.inflation_radius + 1 mm of an occupied voxel centre). The control shows the
// test has teeth: with the check radius equal to the corridor's (the rule before issue 16)
// and coarse sub-steps, some paths are refused.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <random>
#include <string>

#include "forest_map.hpp"
#include "gust/corridor/corridor_builder.hpp"
#include "gust/frontend/clearance.hpp"
#include "gust/frontend/kinodynamic_astar.hpp"
#include "gust/frontend/occupancy_checker.hpp"
#include "gust/mapping/occupancy_view.hpp"

namespace gust::frontend {
namespace {

const Eigen::Vector3d kCenter{0.0, 0.0, 1.5};
const Eigen::Vector3d kHalf{4.0, 4.0, 2.0};
constexpr double kVoxel = 0.1;
constexpr double kReferenceDt = 0.05;

// Surface points of random boxes and vertical cylinders plus clouds of random voxels,
// scanned once from the window centre into a MapBuilder and parsed back.
mapping::OccupancyView random_map(uint64_t seed, const mapping::OccupancyPolicy& policy) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(-3.5, 3.5), uz(0.0, 3.0), u01(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  const auto box_surface = [&](const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
    constexpr double s = 0.04;
    for (double x = lo.x(); x <= hi.x(); x += s)
      for (double y = lo.y(); y <= hi.y(); y += s)
        for (double z = lo.z(); z <= hi.z(); z += s) {
          const bool face = x - lo.x() < s || hi.x() - x < s || y - lo.y() < s || hi.y() - y < s ||
                            z - lo.z() < s || hi.z() - z < s;
          if (face) pts.emplace_back(x, y, z);
        }
  };
  const int boxes = 2 + static_cast<int>(rng() % 4), cylinders = 3 + static_cast<int>(rng() % 6),
            clouds = 2 + static_cast<int>(rng() % 5);
  for (int i = 0; i < boxes; ++i) {
    const Eigen::Vector3d c(ux(rng), ux(rng), uz(rng));
    const Eigen::Vector3d h(0.1 + 0.6 * u01(rng), 0.1 + 0.6 * u01(rng), 0.1 + 1.0 * u01(rng));
    box_surface(c - h, c + h);
  }
  for (int i = 0; i < cylinders; ++i) {
    const double x = ux(rng), y = ux(rng), r = 0.08 + 0.3 * u01(rng);
    const int na = std::max(8, static_cast<int>(2.0 * M_PI * r / 0.04));
    for (double z = 0.0; z < 3.5; z += 0.04)
      for (int a = 0; a < na; ++a)
        pts.emplace_back(x + r * std::cos(2 * M_PI * a / na), y + r * std::sin(2 * M_PI * a / na), z);
  }
  for (int i = 0; i < clouds; ++i) {
    const Eigen::Vector3d c(ux(rng), ux(rng), uz(rng));
    std::normal_distribution<double> n(0.0, 0.3);
    for (int k = 0; k < 40; ++k) pts.push_back(c + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  }
  std::string error;
  const auto snapshot = test_worlds::scan_snapshot(pts, kCenter, kHalf, kVoxel, &error);
  EXPECT_TRUE(snapshot) << error;
  auto view = mapping::OccupancyView::parse(*snapshot, policy, &error);
  EXPECT_TRUE(view) << error;
  return std::move(*view);
}

// The search variants: the shipped options and coarse sub-steps (where the sub-step
// sampling matters).
std::vector<SearchOptions> variants() {
  std::vector<SearchOptions> out(4);
  out[1].collision_substeps = 3;
  out[2].collision_substeps = 2;
  out[2].tau = 1.0;
  out[3].collision_substeps = 3;
  out[3].max_vel = 3.0;
  for (SearchOptions& o : out) o.time_budget_ms = 1e6;  // bounded by max_expansions only: deterministic
  return out;
}

struct Outcome {
  int paths = 0;
  int refused = 0;   // corridor seed in collision
  std::string first_refusal;
};

// Runs the random problems; `rule` true: the search checks at search_check_radius(),
// false: at the corridor's own radius (equal radii). Frontend and corridor read the map
// with the same `policy`.
Outcome run(bool rule, int maps, const mapping::OccupancyPolicy& policy = {}) {
  const corridor::CorridorOptions corridor_options;  // the corridor's shipped defaults
  const double rc = corridor_options.polytope.inflation_radius;
  corridor::CorridorBuilder corridor(corridor_options);
  Outcome out;
  const std::vector<SearchOptions> opts = variants();
  for (int m = 0; m < maps; ++m) {
    const mapping::OccupancyView view = random_map(1000 + static_cast<uint64_t>(m), policy);
    std::mt19937_64 rng(77 + static_cast<uint64_t>(m));
    std::uniform_real_distribution<double> ux(-3.4, 3.4), uz(0.4, 3.0), uf(-2.0, 2.0);
    for (size_t v = 0; v < opts.size(); ++v) {
      SearchOptions o = opts[v];
      const Eigen::Vector3d force(uf(rng), uf(rng), 0.5 * uf(rng));
      o.inflation_radius = rule ? search_check_radius(o, rc, kVoxel, force.cwiseAbs().maxCoeff(), kReferenceDt)
                                : rc;
      InflatedViewChecker checker(view, o.inflation_radius);
      KinodynamicAstar astar(o);
      SearchProblem p;
      p.nominal_force = force;
      p.start_a = force;
      int tries = 0;
      do {
        p.start_p = {ux(rng), ux(rng), uz(rng)};
        p.goal_p = {ux(rng), ux(rng), uz(rng)};
      } while (++tries < 100 && (!checker.is_free(p.start_p, o.inflation_radius) ||
                                 !checker.is_free(p.goal_p, o.inflation_radius) ||
                                 (p.goal_p - p.start_p).norm() < 3.0));
      SearchResult result;
      const SearchSummary s = astar.search(p, checker, &result);
      if (!s.usable) continue;
      const SampledPath sampled = result.sample_uniform(kReferenceDt);
      std::vector<Eigen::Vector3d> samples;
      for (const PathPoint& pt : sampled.points) samples.push_back(pt.p);
      Eigen::Vector3d lo, hi;
      EXPECT_TRUE(corridor::obstacle_region(samples, corridor_options.polytope, &lo, &hi));
      const std::vector<Eigen::Vector3d> obstacles = view.occupied_centers_in_box(lo, hi);
      corridor::Corridor c;
      corridor::CorridorSummary cs;
      corridor.build(samples, obstacles, &c, &cs);
      ++out.paths;
      if (cs.termination == corridor::CorridorTermination::kSeedInCollision) {
        if (out.refused++ == 0)
          out.first_refusal = "map " + std::to_string(m) + " variant " + std::to_string(v) +
                              " (substeps " + std::to_string(o.collision_substeps) + ", check radius " +
                              std::to_string(o.inflation_radius) + "): " + cs.message;
      }
    }
  }
  return out;
}

TEST(ClearanceRule, RequiredRadiusFollowsTheAnalysis) {
  // Coincident points: the cube check already keeps h/2 more from the centres.
  EXPECT_NEAR(required_check_radius(0.3, 0.1, 0.0, 0.0), 0.301 - 0.05, 1e-12);
  // Points s apart: the chord's midpoint is the closest, sqrt(R^2 - s^2/4) from a centre.
  const double r = required_check_radius(0.3, 0.1, 0.4, 0.002);
  EXPECT_NEAR(std::sqrt(std::pow(r + 0.05, 2) - 0.04) - 0.002, 0.301, 1e-12);
  EXPECT_NEAR(max_check_spacing(r, 0.3, 0.1, 0.002), 0.4, 1e-9);
  EXPECT_EQ(max_check_spacing(0.2, 0.3, 0.1, 0.0), 0.0);
  // The shipped search: sub-steps 0.115 m apart, sag < 1 cm: 0.3 m is enough.
  const SearchOptions o;
  EXPECT_NEAR(search_step_bound(o), std::sqrt(3.0) * 2.0 * 0.5 / 15, 1e-12);
  EXPECT_LT(search_sag_bound(o, 9.81, 0.05), 0.011);
  EXPECT_EQ(search_check_radius(o, 0.3, 0.1, 9.81, 0.05), 0.3);
  // Coarse sub-steps need more.
  SearchOptions coarse;
  coarse.collision_substeps = 2;
  coarse.tau = 1.0;
  EXPECT_GT(search_check_radius(coarse, 0.3, 0.1, 2.0, 0.05), 0.6);
}

TEST(ClearanceRule, TubeRadiusFitsTheSafeEllipsoidsLargestAxis) {
  const SearchOptions o;
  // An ellipsoid of semi-axes 0.5 / 0.3 / 0.2 m, rotated: the largest axis counts.
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d q = rot * Eigen::Vector3d(0.25, 0.09, 0.04).asDiagonal() * rot.transpose();
  const double need = search_check_radius(o, 0.12 + 0.5, 0.1, 9.81, 0.05);
  const double r = tube_check_radius(q, 0.3, 0.8, o, 0.12, 0.1, 9.81, 0.05);
  EXPECT_GE(r, need - 1e-12);
  EXPECT_LT(r, need + 0.05);
  EXPECT_NEAR(std::remainder(r, 0.05), 0.0, 1e-9);
  // Capped, never below the check radius, and 0 for a shape that is not one.
  EXPECT_DOUBLE_EQ(tube_check_radius(4.0 * q, 0.3, 0.8, o, 0.12, 0.1, 9.81, 0.05), 0.8);
  EXPECT_DOUBLE_EQ(tube_check_radius(Eigen::Matrix3d::Identity() * 1e-4, 0.3, 0.8, o, 0.12, 0.1, 9.81, 0.05), 0.3);
  Eigen::Matrix3d bad = q;
  bad(0, 0) = std::nan("");
  EXPECT_EQ(tube_check_radius(bad, 0.3, 0.8, o, 0.12, 0.1, 9.81, 0.05), 0.0);
  EXPECT_EQ(tube_check_radius(-q, 0.3, 0.8, o, 0.12, 0.1, 9.81, 0.05), 0.0);
}

TEST(ClearanceRule, EveryFrontEndPathGetsACorridorOnRandomMaps) {
  const Outcome o = run(/*rule=*/true, 40);
  EXPECT_GT(o.paths, 100);
  EXPECT_EQ(o.refused, 0) << o.first_refusal;
}

// The shipped map policy (frontend and corridor: an obstacle's unseen back is solid) keeps
// the rule: both see the same occupied voxels.
TEST(ClearanceRule, EveryFrontEndPathGetsACorridorWithTheShippedMapPolicy) {
  const mapping::OccupancyPolicy shipped{mapping::UnknownPolicy::kFree, mapping::UnknownPolicy::kOccupied, 0.5};
  EXPECT_GT(random_map(1000, shipped).inferred_count(), 0u);
  const Outcome o = run(/*rule=*/true, 20, shipped);
  EXPECT_GT(o.paths, 50);
  EXPECT_EQ(o.refused, 0) << o.first_refusal;
}

// Issue 16 (Table II's collision at 3 m/s²): a pillar scanned from one side holds only its
// near face in the map. A path from one side of it to the other then runs just behind that
// face, through space the real pillar's back half fills to within 0.1 m, when unknown space
// is free; with the shipped hidden_depth it keeps the check radius from the real pillar.
TEST(HiddenDepth, APathPastAPillarSeenFromOneSideKeepsClearOfItsUnseenBack) {
  const Eigen::Vector2d axis(2.0, 0.0);
  constexpr double kRadius = 0.3;
  std::vector<Eigen::Vector3d> face;  // the half facing the scan centre (0, 0, 1.5)
  for (double z = 0.0; z < 3.0; z += 0.04)
    for (int a = 0; a < 48; ++a) {
      const Eigen::Vector2d u(std::cos(2 * M_PI * a / 48), std::sin(2 * M_PI * a / 48));
      if (u.dot(kCenter.head<2>() - axis) > 0) face.emplace_back(axis.x() + kRadius * u.x(), axis.y() + kRadius * u.y(), z);
    }
  std::string error;
  const auto snapshot = test_worlds::scan_snapshot(face, kCenter, kHalf, kVoxel, &error);
  ASSERT_TRUE(snapshot) << error;
  // Clearance of the path's samples from the real pillar's surface.
  const auto clearance = [&](const mapping::OccupancyPolicy& policy, std::string* what) {
    auto view = mapping::OccupancyView::parse(*snapshot, policy, &error);
    EXPECT_TRUE(view) << error;
    const SearchOptions o;
    InflatedViewChecker checker(*view, o.inflation_radius);
    KinodynamicAstar astar(o);
    SearchProblem p;
    p.start_p = {2.4, -1.6, 1.5};
    p.goal_p = {2.4, 1.6, 1.5};
    SearchResult result;
    const SearchSummary s = astar.search(p, checker, &result);
    EXPECT_TRUE(s.reaches_goal) << s.brief();
    double worst = 1e9;
    for (const PathPoint& pt : result.sample_uniform(kReferenceDt).points)
      worst = std::min(worst, (pt.p.head<2>() - axis).norm() - kRadius);
    *what = s.brief();
    return worst;
  };
  std::string raw_search, shipped_search;
  const double raw = clearance(mapping::OccupancyPolicy{}, &raw_search);
  // The shipped frontend's policy (FrontendComponentConfig's default, checked in component_test).
  const mapping::OccupancyPolicy shipped_policy{mapping::UnknownPolicy::kFree, mapping::UnknownPolicy::kOccupied, 0.5};
  const double shipped = clearance(shipped_policy, &shipped_search);
  // The body's radius is 0.22 m: the first path's body would touch the pillar's back.
  EXPECT_LT(raw, 0.22) << "unknown free: the path runs just behind the seen face (" << raw_search << ")";
  EXPECT_GT(shipped, 0.3) << shipped_search;
  std::printf("half-seen pillar: path clearance %.3f m (unknown free), %.3f m (hidden_depth 0.5)\n", raw, shipped);
}

TEST(ClearanceRule, EqualRadiiWithCoarseSubstepsAreRefused) {
  const Outcome o = run(/*rule=*/false, 40);
  EXPECT_GT(o.paths, 100);
  EXPECT_GT(o.refused, 0) << "the control found no path the corridor refuses";
  std::printf("equal radii: %d of %d paths refused, first: %s\n", o.refused, o.paths, o.first_refusal.c_str());
}

TEST(ClearanceRule, FirstBlockedPieceChecksBetweenSamples) {
  AnalyticCollisionChecker world;
  world.add_sphere({1.0, 0.0, 0.0}, 0.2);
  const std::vector<Eigen::Vector3d> pts{{0.0, 0.3, 0.0}, {2.0, 0.3, 0.0}, {2.0, 2.0, 0.0}};
  // Both ends of the first piece are free at 0.15; its middle is 0.1 from the sphere.
  EXPECT_EQ(first_blocked_piece(pts, world, 0.15, 0.0), -1);
  EXPECT_EQ(first_blocked_piece(pts, world, 0.15, 0.1), 0);
  EXPECT_EQ(first_blocked_piece(pts, world, 0.15, 0.1, 1), -1);
  EXPECT_EQ(first_blocked_piece(pts, world, 0.05, 0.1), -1);
}

}  // namespace
}  // namespace gust::frontend
