#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <limits>
#include <random>
#include <set>
#include <sstream>

#include "gust/mapping/map_builder.hpp"
#include "gust/mapping/occupancy_view.hpp"
#include "gust/mapping/synthetic_depth.hpp"

namespace gust::mapping {
namespace {

using synthetic::Box;

Eigen::Isometry3d pose_at(const Eigen::Vector3d& p, double yaw) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = p;
  return t;
}

// A cluttered room: floor, walls and random pillars/boxes (seeded).
std::vector<Box> clutter(uint32_t seed) {
  // The floor's faces lie mid-voxel, so rounding cannot flip a face voxel between tests.
  std::vector<Box> s{{{-8, -8, -0.65}, {8, 8, -0.55}},
                     {{7.05, -8, -1}, {7.25, 8, 3}},
                     {{-8, 6.05, -1}, {8, 6.25, 3}},
                     {{-8, -6.25, -1}, {8, -6.05, 3}}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> xy(-5, 6), sz(0.2, 0.8), h(0.5, 2.5);
  for (int i = 0; i < 14; ++i) {
    const Eigen::Vector3d c(xy(rng), xy(rng), -0.55);
    const Eigen::Vector3d e(sz(rng), sz(rng), h(rng));
    s.push_back({c - Eigen::Vector3d(e.x(), e.y(), 0), c + Eigen::Vector3d(e.x(), e.y(), e.z())});
  }
  return s;
}

struct Mapped {
  std::unique_ptr<MapBuilder> builder;
  Eigen::Vector3d vehicle;
};

Mapped map_scene(MapBuilderConfig cfg, int scans) {
  Mapped out{std::make_unique<MapBuilder>(cfg), {}};
  const auto scene = clutter(3);
  synthetic::DepthCamera cam;
  cam.width = 160;
  cam.height = 120;
  std::mt19937 rng(11);
  for (int i = 0; i < scans; ++i) {
    const double yaw = -1.2 + 2.4 * i / std::max(1, scans - 1);
    const Eigen::Vector3d p(-4.0 + 0.3 * i, 0.2 * std::sin(i), 0.8);
    const auto pose = pose_at(p, yaw);
    cam.range_noise = 0.01;
    const InsertSummary s = out.builder->insert(synthetic::render(scene, cam, pose, &rng), pose, i);
    EXPECT_TRUE(s.accepted) << s.brief();
    out.vehicle = p;
  }
  return out;
}

// Every voxel centre of the aligned box [lo, hi], x fastest (integer steps: no drift).
template <class F>
void for_each_voxel(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, double r, F&& f) {
  const Eigen::Vector3i n = ((hi - lo) / r).array().round().cast<int>();
  for (int k = 0; k < n.z(); ++k)
    for (int j = 0; j < n.y(); ++j)
      for (int i = 0; i < n.x(); ++i) f(lo + r * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
}

std::vector<uint8_t> to_bytes(const std::string& s) { return {s.begin(), s.end()}; }

OccupancyView parse_ok(const MapSnapshot& s, const OccupancyPolicy& policy = {}) {
  std::string err;
  auto v = OccupancyView::parse(s, policy, &err);
  EXPECT_TRUE(v.has_value()) << err;
  return std::move(*v);
}

TEST(OccupancyView, RoundTripAnswersLikeTheBuildersTreeForEveryWindowVoxel) {
  const Mapped m = map_scene(MapBuilderConfig{}, 12);
  const MapSnapshot snap = m.builder->serialize_window(m.vehicle);
  const OccupancyView view = parse_ok(snap);
  EXPECT_GT(view.occupied_count(), 1000u);
  EXPECT_GT(view.free_count(), 10000u);
  size_t checked = 0, mismatched = 0;
  const double r = snap.resolution;
  for_each_voxel(snap.min_bound, snap.max_bound, r, [&](const Eigen::Vector3d& q) {
        const double x = q.x(), y = q.y(), z = q.z();
        ++checked;
        mismatched += view.state({x, y, z}) != m.builder->state({x, y, z});
      });
  const Eigen::Vector3d dims = (snap.max_bound - snap.min_bound) / r;
  EXPECT_EQ(checked, static_cast<size_t>(std::round(dims.prod())));
  EXPECT_GE(checked, 120u * 120u * 60u);
  EXPECT_EQ(mismatched, 0u);
  // Outside the window: unknown, and occupied under the default policy.
  const Eigen::Vector3d out = snap.max_bound + Eigen::Vector3d(0.05, 0, 0) -
                              Eigen::Vector3d(0, 1, 1);
  EXPECT_FALSE(view.in_window(out));
  EXPECT_EQ(view.state(out), VoxelState::kUnknown);
  EXPECT_TRUE(view.is_occupied(out));
}

TEST(OccupancyView, StreamIsReadableByOctomapAndMatchesItsOwnWriter) {
  // Window large enough to hold the whole tree: OctoMap's writeBinary of the same tree
  // must give the same bytes (maximum likelihood + prune).
  MapBuilderConfig cfg;
  cfg.window_half_extent = {30, 30, 15};
  cfg.prune_outside_window = false;
  const Mapped m = map_scene(cfg, 6);
  const MapSnapshot snap = m.builder->serialize_window({0, 0, 0});
  octomap::OcTree copy(m.builder->tree());
  std::stringstream theirs;
  ASSERT_TRUE(copy.writeBinary(theirs));
  const std::string ours(snap.octomap_binary.begin(), snap.octomap_binary.end());
  EXPECT_EQ(ours.size(), theirs.str().size());
  EXPECT_TRUE(ours == theirs.str());
  EXPECT_EQ(snap.node_count, copy.size());

  // And OctoMap reads a cropped window back with the same answers as our view.
  const Mapped d = map_scene(MapBuilderConfig{}, 6);
  const MapSnapshot small = d.builder->serialize_window({-1.0, 0.3, 0.5});
  octomap::OcTree read(0.1);
  std::stringstream in(std::string(small.octomap_binary.begin(), small.octomap_binary.end()));
  ASSERT_TRUE(read.readBinary(in));
  const OccupancyView view = parse_ok(small);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(small.min_bound.x(), small.max_bound.x()),
      uy(small.min_bound.y(), small.max_bound.y()), uz(small.min_bound.z(), small.max_bound.z());
  size_t occupied = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    const octomap::OcTreeNode* n = read.search(p.x(), p.y(), p.z());
    const VoxelState theirs_state =
        !n ? VoxelState::kUnknown : (read.isNodeOccupied(n) ? VoxelState::kOccupied : VoxelState::kFree);
    ASSERT_EQ(view.state(p), theirs_state) << p.transpose();
    occupied += theirs_state == VoxelState::kOccupied;
  }
  EXPECT_GT(occupied, 20u);
}

TEST(OccupancyView, EmptyMapAndPolicies) {
  MapBuilder b(MapBuilderConfig{});
  const MapSnapshot snap = b.serialize_window({1, 2, 3});
  EXPECT_EQ(snap.node_count, 0u);
  const OccupancyView v = parse_ok(snap);
  EXPECT_EQ(v.state({1, 2, 3}), VoxelState::kUnknown);
  EXPECT_FALSE(v.is_occupied({1, 2, 3}));  // unknown in window: free by default
  EXPECT_TRUE(v.is_occupied({100, 2, 3}));  // outside: occupied by default
  OccupancyPolicy cautious{UnknownPolicy::kOccupied, UnknownPolicy::kFree};
  const OccupancyView c = parse_ok(snap, cautious);
  EXPECT_TRUE(c.is_occupied({1, 2, 3}));
  EXPECT_FALSE(c.is_occupied({100, 2, 3}));
  EXPECT_FALSE(c.is_occupied_inflated({100, 2, 3}, 0.5));
  EXPECT_TRUE(c.is_occupied_inflated({1, 2, 3}, 0.5));
  EXPECT_TRUE(v.is_occupied({std::nan(""), 0, 0}));  // non-finite: outside
  EXPECT_EQ(v.state({1e9, 0, 0}), VoxelState::kUnknown);
}

TEST(OccupancyView, CorruptBytesGiveAClearErrorNeverACrash) {
  const Mapped m = map_scene(MapBuilderConfig{}, 3);
  const MapSnapshot snap = m.builder->serialize_window(m.vehicle);
  const std::string good(snap.octomap_binary.begin(), snap.octomap_binary.end());
  const size_t data_at = good.find("data\n") + 5;
  auto error_of = [&](const std::vector<uint8_t>& bytes, double res = 0.1) {
    std::string err;
    auto v = OccupancyView::parse(bytes, res, snap.min_bound, snap.max_bound, {}, &err);
    EXPECT_FALSE(v.has_value());
    EXPECT_FALSE(err.empty());
    return err;
  };
  EXPECT_NE(error_of({}).find("not an OctoMap binary stream"), std::string::npos);
  EXPECT_NE(error_of(to_bytes("hello world")).find("not an OctoMap"), std::string::npos);
  EXPECT_NE(error_of(to_bytes(good.substr(0, data_at + (good.size() - data_at) / 2))).find("truncated"),
            std::string::npos);
  EXPECT_NE(error_of(to_bytes(good.substr(0, data_at - 6))).find("no 'data' line"), std::string::npos);
  EXPECT_NE(error_of(to_bytes(good + "x")).find("trailing bytes"), std::string::npos);
  EXPECT_NE(error_of(snap.octomap_binary, 0.2).find("resolution"), std::string::npos);
  std::string wrong_id = good;
  wrong_id.replace(wrong_id.find("id OcTree"), 9, "id ColorOcTree");
  EXPECT_NE(error_of(to_bytes(wrong_id)).find("'ColorOcTree'"), std::string::npos);
  std::string wrong_size = good;
  const size_t sp = wrong_size.find("size ");
  wrong_size.replace(sp, wrong_size.find('\n', sp) - sp, "size 12");
  EXPECT_NE(error_of(to_bytes(wrong_size)).find("node count mismatch"), std::string::npos);
  // All "inner" codes: must stop at the leaf depth, not recurse forever.
  std::string all_inner = good.substr(0, data_at) + std::string(4000, '\xff');
  const std::string e = error_of(to_bytes(all_inner));
  EXPECT_TRUE(e.find("below the leaf depth") != std::string::npos ||
              e.find("truncated") != std::string::npos) << e;
  // Bad bounds.
  std::string err;
  EXPECT_FALSE(OccupancyView::parse(snap.octomap_binary, 0.1, snap.max_bound, snap.min_bound, {}, &err));
  EXPECT_NE(err.find("max > min"), std::string::npos);
  EXPECT_FALSE(OccupancyView::parse(snap.octomap_binary, 0.1, snap.min_bound + Eigen::Vector3d(0.03, 0, 0),
                                    snap.max_bound, {}, &err));
  EXPECT_NE(err.find("not aligned"), std::string::npos);
  EXPECT_FALSE(OccupancyView::parse(snap.octomap_binary, 0.1, {-1000, -1000, -1000}, {1000, 1000, 1000}, {}, &err));
  EXPECT_NE(err.find("exceeds the limit"), std::string::npos);
  // Random byte flips in the data: parse or fail, never crash.
  std::mt19937 rng(9);
  std::uniform_int_distribution<size_t> at(data_at, good.size() - 1);
  std::uniform_int_distribution<int> byte(0, 255);
  int failed = 0;
  for (int i = 0; i < 300; ++i) {
    std::string bad = good;
    for (int k = 0; k < 3; ++k) bad[at(rng)] = static_cast<char>(byte(rng));
    failed += !OccupancyView::parse(to_bytes(bad), 0.1, snap.min_bound, snap.max_bound).has_value();
  }
  EXPECT_GT(failed, 100);
}

// Brute-force reference: distance from p to the nearest cube that the policy blocks.
double brute_distance(const OccupancyView& v, const Eigen::Vector3d& p) {
  const double r = v.resolution();
  const Eigen::Vector3d lo = v.min_bound(), hi = v.max_bound();
  double best = std::numeric_limits<double>::infinity();
  if (v.policy().outside_window == UnknownPolicy::kOccupied)
    for (int a = 0; a < 3; ++a) best = std::min({best, p[a] - lo[a], hi[a] - p[a]});
  for_each_voxel(lo, hi, r, [&](const Eigen::Vector3d& q) {
    if (!v.is_occupied(q)) return;
    const Eigen::Vector3d d = ((p - q).cwiseAbs().array() - r / 2).max(0.0);
    best = std::min(best, d.norm());
  });
  return best;
}

TEST(OccupancyView, InflatedAndDistanceQueriesMatchBruteForce) {
  MapBuilderConfig cfg;
  cfg.window_half_extent = {3, 3, 1.5};  // small window keeps the brute force quick
  const Mapped m = map_scene(cfg, 12);
  const MapSnapshot snap = m.builder->serialize_window(m.vehicle + Eigen::Vector3d(1.5, 0, 0));
  for (const OccupancyPolicy& policy :
       {OccupancyPolicy{}, OccupancyPolicy{UnknownPolicy::kOccupied, UnknownPolicy::kFree}}) {
    const OccupancyView v = parse_ok(snap, policy);
    std::mt19937 rng(21);
    std::uniform_real_distribution<double> ux(v.min_bound().x(), v.max_bound().x()),
        uy(v.min_bound().y(), v.max_bound().y()), uz(v.min_bound().z(), v.max_bound().z());
    int inflated_true = 0, inflated_false = 0;
    for (int i = 0; i < 150; ++i) {
      const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
      const double ref = brute_distance(v, p);
      EXPECT_NEAR(v.distance_to_nearest(p, 1.0), std::min(ref, 1.0), 1e-9) << p.transpose();
      for (double radius : {0.12, 0.3, 0.55}) {
        const bool got = v.is_occupied_inflated(p, radius);
        EXPECT_EQ(got, ref <= radius) << p.transpose() << " r " << radius << " ref " << ref;
        (got ? inflated_true : inflated_false)++;
      }
    }
    EXPECT_GT(inflated_true, 30);  // both outcomes exercised
    EXPECT_GT(inflated_false, 30);
  }
}

TEST(OccupancyView, BoxQueryMatchesBruteForce) {
  const Mapped m = map_scene(MapBuilderConfig{}, 12);
  const MapSnapshot snap = m.builder->serialize_window(m.vehicle);
  const OccupancyView v = parse_ok(snap);
  // The whole window returns every occupied voxel.
  EXPECT_EQ(v.occupied_centers_in_box(snap.min_bound, snap.max_bound).size(), v.occupied_count());
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 1);
  size_t total = 0;
  for (int i = 0; i < 40; ++i) {
    const Eigen::Vector3d c = m.vehicle + Eigen::Vector3d(4 * u(rng), 4 * u(rng), 1.5 * u(rng));
    const Eigen::Vector3d e(1.0 + u(rng), 1.0 + u(rng), 0.6 + 0.5 * u(rng));
    const Eigen::Vector3d lo = c - e, hi = c + e;
    const auto got = v.occupied_centers_in_box(lo, hi);
    std::vector<Eigen::Vector3d> want;
    const double r = snap.resolution;
    for_each_voxel(snap.min_bound, snap.max_bound, r, [&](const Eigen::Vector3d& q) {
      if ((q.array() >= lo.array()).all() && (q.array() <= hi.array()).all() &&
          v.state(q) == VoxelState::kOccupied)
        want.push_back(q);
    });
    ASSERT_EQ(got.size(), want.size()) << "box " << i;
    for (size_t k = 0; k < got.size(); ++k) EXPECT_NEAR((got[k] - want[k]).norm(), 0.0, 1e-9);
    total += got.size();
  }
  EXPECT_GT(total, 200u);
}

// A pillar seen from the front only: its back half is unknown. With hidden_depth the
// unknown voxels up to that depth behind an occupied voxel, away from the viewpoint (the
// window's centre), become occupied; free and occupied voxels never change, and the
// unknown air beside the pillar stays unknown.
TEST(OccupancyView, HiddenDepthMakesAnObstaclesUnseenBackSolid) {
  const std::vector<Box> scene{{{-8, -8, -0.65}, {8, 8, -0.55}}, {{2.0, -0.3, -0.6}, {2.6, 0.3, 2.0}}};
  MapBuilder builder{MapBuilderConfig{}};
  synthetic::DepthCamera cam;
  cam.width = 160;
  cam.height = 120;
  const Eigen::Vector3d at(0.0, 0.0, 0.8);
  for (int i = 0; i < 3; ++i) {
    const auto pose = pose_at(at, 0.0);
    ASSERT_TRUE(builder.insert(synthetic::render(scene, cam, pose), pose, i).accepted);
  }
  const MapSnapshot snap = builder.serialize_window(at);
  const Eigen::Vector3d viewpoint = 0.5 * (snap.min_bound + snap.max_bound);
  ASSERT_LT((viewpoint - at).norm(), 0.1) << "the window is centred on the vehicle";
  const OccupancyView raw = parse_ok(snap);
  const OccupancyPolicy policy{UnknownPolicy::kFree, UnknownPolicy::kOccupied, 0.5};
  const OccupancyView thick = parse_ok(snap, policy);
  EXPECT_DOUBLE_EQ(thick.policy().hidden_depth, 0.5);
  EXPECT_EQ(raw.inferred_count(), 0u);
  EXPECT_GT(thick.inferred_count(), 300u);
  EXPECT_EQ(thick.occupied_count(), raw.occupied_count() + thick.inferred_count());
  EXPECT_EQ(thick.free_count(), raw.free_count());

  // Every inferred voxel above the floor lies behind one of the pillar's seen voxels:
  // within the depth (+ a voxel) and within a voxel of that voxel's line of sight.
  const auto sources = raw.occupied_centers_in_box({1.5, -1.0, -0.5}, {3.5, 1.0, 2.5});
  ASSERT_GT(sources.size(), 50u);
  size_t changed = 0, checked = 0;
  const double r = snap.resolution;
  for_each_voxel(snap.min_bound, snap.max_bound, r, [&](const Eigen::Vector3d& q) {
    const VoxelState a = raw.state(q), b = thick.state(q);
    if (a != VoxelState::kUnknown) {
      ASSERT_EQ(a, b) << q.transpose();  // observed voxels keep their state
      return;
    }
    if (b == VoxelState::kUnknown) return;
    ++changed;
    if (q.z() < -0.45) return;  // below the floor: the floor's own shadow
    bool behind = false;
    for (const Eigen::Vector3d& o : sources) {
      const Eigen::Vector3d u = (o - viewpoint).normalized();
      const double along = (q - o).dot(u);
      behind = behind || (along > -r && along <= 0.5 + r && ((q - o) - along * u).norm() <= r);
    }
    ++checked;
    ASSERT_TRUE(behind) << q.transpose();
  });
  EXPECT_EQ(changed, thick.inferred_count());
  EXPECT_GT(checked, 300u);

  // Inside the pillar behind its front face: unknown raw, solid with the policy.
  for (const double x : {2.25, 2.45}) {
    EXPECT_EQ(raw.state({x, 0.0, 0.8}), VoxelState::kUnknown) << x;
    EXPECT_EQ(thick.state({x, 0.0, 0.8}), VoxelState::kOccupied) << x;
  }
  // A path point 0.7 m behind the front face is free at a 0.3 m check only without it.
  EXPECT_FALSE(raw.is_occupied_inflated({2.75, 0.0, 0.8}, 0.3));
  EXPECT_TRUE(thick.is_occupied_inflated({2.75, 0.0, 0.8}, 0.3));
  // Beyond the depth the shadow stays unknown (and free by the policy).
  EXPECT_EQ(thick.state({2.85, 0.0, 0.8}), VoxelState::kUnknown);
  // Beside the pillar, outside its shadow, the unknown air stays unknown.
  ASSERT_EQ(raw.state({2.2, 0.45, 0.8}), VoxelState::kUnknown);
  EXPECT_EQ(thick.state({2.2, 0.45, 0.8}), VoxelState::kUnknown);
  // In front of the face nothing changes.
  EXPECT_EQ(thick.state({1.5, 0.0, 0.8}), VoxelState::kFree);
  EXPECT_FALSE(thick.is_occupied_inflated({1.5, 0.0, 0.8}, 0.3));
}

// The acceptance figures on a synthetic flight: >= 95 % of the observed obstacle
// surface voxels occupied, <= 1 % of the observed free voxels occupied (ground truth from
// the scene boxes, noise-free rays).
TEST(OccupancyView, FlightMapMatchesGroundTruthSurfaceAndFreeSpace) {
  const Mapped m = map_scene(MapBuilderConfig{}, 12);
  const MapSnapshot snap = m.builder->serialize_window(m.vehicle);
  const OccupancyView v = parse_ok(snap);
  const auto scene = clutter(3);
  auto cube_hits_box = [&](const Key3& k) {
    const Eigen::Vector3d lo = key_to_coord(k, 0.1).array() - 0.05, hi = lo.array() + 0.1;
    for (const Box& b : scene)
      if ((lo.array() < b.max.array()).all() && (hi.array() > b.min.array()).all()) return true;
    return false;
  };
  std::set<Key3> surface, free_seen;
  synthetic::DepthCamera cam;
  cam.width = 80;
  cam.height = 60;
  for (int i = 0; i < 12; ++i) {
    const double yaw = -1.2 + 2.4 * i / 11.0;
    const auto pose = pose_at({-4.0 + 0.3 * i, 0.2 * std::sin(i), 0.8}, yaw);
    const auto pts = synthetic::render(scene, cam, pose);
    for (const auto& ps : pts) {
      if (!ps.allFinite() || ps.norm() > 5.5) continue;
      const Eigen::Vector3d w = pose * ps.cast<double>();
      const Key3 hk = coord_to_key(w, 10.0);
      if (v.in_window(w)) surface.insert(hk);
      const Eigen::Vector3d o = pose.translation(), d = (w - o).normalized();
      for (double t = 0.2; t < (w - o).norm() - 0.3; t += 0.05) {
        const Eigen::Vector3d q = o + t * d;
        const Key3 k = coord_to_key(q, 10.0);
        if (v.in_window(q) && !cube_hits_box(k)) free_seen.insert(k);
      }
    }
  }
  size_t surf_occ = 0, free_occ = 0;
  for (const Key3& k : surface) surf_occ += v.state(key_to_coord(k, 0.1)) == VoxelState::kOccupied;
  for (const Key3& k : free_seen) free_occ += v.state(key_to_coord(k, 0.1)) == VoxelState::kOccupied;
  ASSERT_GT(surface.size(), 1000u);
  ASSERT_GT(free_seen.size(), 20000u);
  EXPECT_GE(static_cast<double>(surf_occ) / static_cast<double>(surface.size()), 0.95);
  EXPECT_LE(static_cast<double>(free_occ) / static_cast<double>(free_seen.size()), 0.01);
}

}  // namespace
}  // namespace gust::mapping
