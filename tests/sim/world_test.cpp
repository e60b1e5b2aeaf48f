#include <gtest/gtest.h>

#include <random>

#include "gust/core/math.hpp"
#include "gust/sim/scenario.hpp"
#include "gust/sim/world.hpp"

namespace gust::sim {
namespace {

WorldSpec simple_spec() {
  WorldSpec s;
  s.ground = true;
  s.boxes.push_back({Eigen::Vector3d(5, 0, 1), Eigen::Vector3d(0.5, 1, 1), 0.0});        // x 4.5..5.5
  s.boxes.push_back({Eigen::Vector3d(-5, 0, 1), Eigen::Vector3d(1, 0.1, 1), M_PI / 4});   // rotated wall
  s.cylinders.push_back({Eigen::Vector2d(0, 5), 0.5, 0.0, 3.0});
  return s;
}

TEST(World, SignedDistanceToBoxesCylindersAndGround) {
  const World w(simple_spec());
  EXPECT_NEAR(w.distance({3.5, 0, 1}), 1.0, 1e-12);     // in front of the box face
  EXPECT_NEAR(w.distance({5, 0, 0.2}), -0.2, 1e-12);    // inside, 0.2 above the box bottom
  EXPECT_NEAR(w.distance({5.5 + 0.6, 1 + 0.8, 1.5}), 1.0, 1e-12);  // from the vertical edge
  EXPECT_NEAR(w.distance({0, 5, 1.5}), -0.5, 1e-12);    // cylinder axis
  EXPECT_NEAR(w.distance({0, 3.5, 1.0}), 1.0, 1e-12);   // cylinder side
  EXPECT_NEAR(w.distance({0, 5, 3.8}), 0.8, 1e-12);     // above the cylinder top
  EXPECT_NEAR(w.distance({0, 0, 0.7}), 0.7, 1e-12);     // ground
  // Rotated wall: along its normal (-sin 45, cos 45) at 0.6 from the centre.
  const Eigen::Vector2d n(-std::sqrt(0.5), std::sqrt(0.5));
  const Eigen::Vector2d p = Eigen::Vector2d(-5, 0) + 0.6 * n;
  EXPECT_NEAR(w.distance({p.x(), p.y(), 1.0}), 0.5, 1e-12);
  EXPECT_TRUE(w.occupied({5, 0.5, 1.5}));
  EXPECT_FALSE(w.occupied({2, 2, 1}));
  EXPECT_TRUE(w.occupied({2, 2, -0.1}));
  ASSERT_EQ(w.obstacles().size(), 3u);
  EXPECT_EQ(w.obstacles()[2].kind, World::Kind::kCylinder);
  EXPECT_EQ(w.obstacles()[0].aabb_min, Eigen::Vector3d(4.5, -1, 0));
}

TEST(World, RaycastHitsTheFirstSurface) {
  const World w(simple_spec());
  auto hit = w.raycast({0, 0, 1}, {1, 0, 0}, 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(*hit, 4.5, 1e-12);
  EXPECT_FALSE(w.raycast({0, 0, 1}, {1, 0, 0}, 4.0));  // beyond max range
  hit = w.raycast({0, 0, 1}, {0, 1, 0}, 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(*hit, 4.5, 1e-12);  // cylinder side
  hit = w.raycast({0, 5, 4}, {0, 0, -1}, 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(*hit, 1.0, 1e-12);  // cylinder top
  const Eigen::Vector3d down = Eigen::Vector3d(1, 0, -1).normalized();
  hit = w.raycast({0, 0, 2}, down, 10.0);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(*hit, 2.0 * std::sqrt(2.0), 1e-12);  // ground
  hit = w.raycast({5, 0, 1}, {1, 0, 0}, 10.0);      // from inside the box
  ASSERT_TRUE(hit);
  EXPECT_EQ(*hit, 0.0);
  EXPECT_FALSE(w.raycast({0, 0, 1}, {0, 0, 1}, 100.0));  // up: nothing
}

// Brute force: the minimum signed distance over many surface points of the ellipsoid.
double brute_force_gap(const World& w, const Eigen::Vector3d& p, const Eigen::Matrix3d& R, double r, double h) {
  double best = std::numeric_limits<double>::infinity();
  const int n = 120;
  for (int i = 0; i <= n; ++i) {
    const double th = M_PI * i / n;
    for (int j = 0; j < 2 * n; ++j) {
      const double ph = M_PI * j / n;
      const Eigen::Vector3d u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      best = std::min(best, w.distance(p + R * Eigen::Vector3d(r * u.x(), r * u.y(), h * u.z())));
    }
  }
  return best;
}

TEST(World, EllipsoidClearanceIsConservativeAndTight) {
  const World w(simple_spec());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-7, 7), uz(0.2, 3.5), ua(-0.6, 0.6);
  int checked = 0;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    const Eigen::Matrix3d R = euler_to_rotation({ua(rng), ua(rng), 3 * ua(rng)});
    const Clearance c = w.clearance_ellipsoid(p, R, 0.22, 0.13);
    const double truth = brute_force_gap(w, p, R, 0.22, 0.13);
    if (truth > 0) {
      EXPECT_LE(c.distance, truth + 1e-9) << p.transpose();  // never optimistic
      EXPECT_GE(c.distance, truth - 0.01) << p.transpose();  // and tight (sampling ~5 mm)
      ++checked;
    } else if (truth < -0.01) {
      EXPECT_LE(c.distance, 0.0) << p.transpose();
    }
  }
  EXPECT_GT(checked, 30);
  // Exact cases: level ellipsoid 1 m in front of the box face, and over the ground.
  EXPECT_NEAR(w.clearance_ellipsoid({3.5, 0, 1}, Eigen::Matrix3d::Identity(), 0.22, 0.13).distance, 0.78, 1e-3);
  const Clearance g = w.clearance_ellipsoid({0, -2, 1.0}, Eigen::Matrix3d::Identity(), 0.22, 0.13);
  EXPECT_EQ(g.obstacle, kGroundIndex);
  EXPECT_NEAR(g.distance, 0.87, 1e-12);
  // Rolled 90 deg the ground sees r instead of h.
  EXPECT_NEAR(w.clearance_ellipsoid({0, -2, 1.0}, rot_x(M_PI / 2), 0.22, 0.13).distance, 0.78, 1e-12);
}

TEST(World, RenderMatchesPerPixelRaycastInAForest) {
  const Scenario s = load_scenario_file(std::string(GUST_SOURCE_DIR) + "/config/scenarios/forest_wind.yaml");
  WorldSpec spec = s.world;
  spec.boxes.push_back({Eigen::Vector3d(8, 1, 0.5), Eigen::Vector3d(0.4, 0.3, 0.5), 0.7});
  const World w(spec);
  DepthCameraModel cam;
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Matrix3d>> poses = {
      {{2, 0, 1.2}, Eigen::Matrix3d::Identity()},
      {{7, 0.5, 1.5}, euler_to_rotation({0.2, 0.3, 0.4})},
      {{8, 2.5, 1.0}, euler_to_rotation({0.0, 0.1, -1.4})},  // close to the box
      {{12, -3, 2.0}, euler_to_rotation({-0.1, -0.2, 2.5})},
  };
  for (const auto& [p, R] : poses) {
    std::vector<float> ranges;
    w.render_ranges(cam, p, R, &ranges);
    int hits = 0;
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const auto ref = w.raycast(p, R * cam.ray(u, v), cam.range_max);
        const float got = ranges[static_cast<size_t>(v) * cam.width + u];
        if (ref) {
          ASSERT_NEAR(got, *ref, 1e-4) << "pixel " << u << "," << v;
          ++hits;
        } else {
          ASSERT_TRUE(std::isinf(got)) << "pixel " << u << "," << v;
        }
      }
    }
    EXPECT_GT(hits, 1000);
  }
  // Points are the ranges along the sensor-frame rays.
  const auto pts = w.render_depth(cam, {2, 0, 1.2}, Eigen::Matrix3d::Identity());
  for (const auto& q : pts) {
    EXPECT_GT(q.x(), 0.0f);
    EXPECT_LE(q.norm(), cam.range_max + 1e-4);
    EXPECT_GE(q.norm(), cam.range_min - 1e-4);
  }
}

TEST(World, CameraRaysFollowTheDocumentedFrame) {
  DepthCameraModel cam;
  // Top-left pixel looks left (+y) and up (+z); bottom-right right and down.
  const Eigen::Vector3d tl = cam.ray(0, 0), br = cam.ray(cam.width - 1, cam.height - 1);
  EXPECT_GT(tl.y(), 0);
  EXPECT_GT(tl.z(), 0);
  EXPECT_LT(br.y(), 0);
  EXPECT_LT(br.z(), 0);
  // Edge pixels are half a pixel inside the horizontal field of view.
  const Eigen::Vector3d left = cam.ray(0, cam.height / 2);
  EXPECT_NEAR(std::atan2(left.y(), left.x()), 0.5 * cam.fov_h_deg * M_PI / 180.0, 0.01);
}

}  // namespace
}  // namespace gust::sim
