#include <gtest/gtest.h>

#include <cmath>

#include "gust/frontend/kinodynamic_astar.hpp"
#include "gust/frontend/search_result.hpp"

namespace gust::frontend {
namespace {

// Two constant-acceleration segments of 0.5 s and a cubic of 0.7 s, joined continuously.
SearchResult three_segments() {
  SearchResult r;
  r.start_time = 1'000'000'000;
  r.nominal_force = {0, 1, 0};
  r.start_yaw = 0.3;
  Eigen::Vector3d p(0, 0, 1), v(0, 0, 0);
  double t = 0;
  for (const Eigen::Vector3d& a : {Eigen::Vector3d(2, 0, 0), Eigen::Vector3d(0, 1, 0)}) {
    PathSegment s;
    s.t_start = t;
    s.duration = 0.5;
    s.coeffs.col(0) = p;
    s.coeffs.col(1) = v;
    s.coeffs.col(2) = 0.5 * a;
    r.segments.push_back(s);
    p += 0.5 * v + 0.125 * a;
    v += 0.5 * a;
    t += 0.5;
  }
  PathSegment shot;
  shot.t_start = t;
  shot.duration = 0.7;
  shot.coeffs.col(0) = p;
  shot.coeffs.col(1) = v;
  shot.coeffs.col(2) = Eigen::Vector3d(-1, 0.2, 0);
  shot.coeffs.col(3) = Eigen::Vector3d(0.3, -0.1, 0.05);
  shot.shot = true;
  r.segments.push_back(shot);
  r.reaches_goal = true;
  return r;
}

TEST(SearchResult, UniformSamplesHaveNoDuplicatesAtJoints) {
  const SearchResult r = three_segments();
  EXPECT_NEAR(r.duration(), 1.7, 1e-12);
  // 0.1 s divides the joints at 0.5 and 1.0: the released code emitted those twice.
  const SampledPath s = r.sample_uniform(0.1);
  ASSERT_EQ(s.points.size(), 18u);  // 0, 0.1, ..., 1.7
  EXPECT_EQ(s.start_time, r.start_time);
  EXPECT_EQ(s.dt, 0.1);
  EXPECT_EQ(s.nominal_force, r.nominal_force);
  EXPECT_TRUE(s.reaches_goal);
  for (size_t k = 0; k < s.points.size(); ++k) {
    EXPECT_NEAR(s.points[k].t, 0.1 * static_cast<double>(k), 1e-12);
    EXPECT_EQ(s.points[k].stamp, r.start_time + from_sec(s.points[k].t));
    if (k > 0) {
      EXPECT_GT(s.points[k].stamp, s.points[k - 1].stamp);
      EXPECT_GT((s.points[k].p - s.points[k - 1].p).norm(), 1e-6) << k;  // never repeated
    }
  }
  EXPECT_NEAR(s.points.back().t, r.duration(), 1e-9);
  EXPECT_LT((s.points.back().p - r.sample(r.duration()).p).norm(), 1e-12);
}

TEST(SearchResult, SampleIsContinuousAcrossJointsAndExtrapolatesAtRest) {
  const SearchResult r = three_segments();
  for (double joint : {0.5, 1.0}) {
    const PathState before = r.sample(joint - 1e-9), after = r.sample(joint + 1e-9);
    EXPECT_LT((before.p - after.p).norm(), 1e-7);
    EXPECT_LT((before.v - after.v).norm(), 1e-7);
  }
  // Constant acceleration on the first segment: a = 2 c2.
  EXPECT_LT((r.sample(0.2).a - Eigen::Vector3d(2, 0, 0)).norm(), 1e-12);
  EXPECT_LT((r.input_acceleration(0.2) - Eigen::Vector3d(2, -1, 0)).norm(), 1e-12);
  // Before the start: the start; after the end: constant velocity, zero acceleration.
  EXPECT_EQ(r.sample(-1.0).p, r.sample(0.0).p);
  const PathState end = r.sample(r.duration());
  const PathState later = r.sample(r.duration() + 0.5);
  EXPECT_LT((later.p - (end.p + 0.5 * end.v)).norm(), 1e-12);
  EXPECT_EQ(later.a, Eigen::Vector3d::Zero());
}

TEST(SearchResult, UniformSamplesCoverAnEndBetweenGridPoints) {
  const SearchResult r = three_segments();
  const SampledPath s = r.sample_uniform(0.3);  // 1.7 / 0.3 = 5.67: six steps
  ASSERT_EQ(s.points.size(), 7u);
  EXPECT_NEAR(s.points.back().t, 1.8, 1e-12);
  EXPECT_TRUE(r.sample_uniform(0.0).points.empty());
  EXPECT_TRUE(r.sample_uniform(-1.0).points.empty());
  EXPECT_TRUE(r.sample_uniform(std::nan("")).points.empty());
  EXPECT_TRUE(SearchResult{}.sample_uniform(0.1).points.empty());
}

TEST(SearchResult, YawFollowsTheHorizontalVelocityAndHoldsWhenSlow) {
  const SearchResult r = three_segments();
  const SampledPath s = r.sample_uniform(0.05);
  // t = 0: at rest, the start yaw is held.
  EXPECT_DOUBLE_EQ(s.points[0].yaw, 0.3);
  for (const PathPoint& q : s.points) {
    const PathState st = r.sample(q.t);
    if (st.v.head<2>().norm() > r.yaw_min_speed) {
      EXPECT_NEAR(q.yaw, std::atan2(st.v.y(), st.v.x()), 1e-12) << q.t;
    }
  }
  // Moving along +x after 0.2 s at 2 m/s^2 (0.4 m/s): yaw 0.
  EXPECT_NEAR(s.points[4].yaw, 0.0, 1e-12);
}

TEST(SearchResult, SearchOutputSamplesFromThePlanStart) {
  KinodynamicAstar astar(SearchOptions{});
  AnalyticCollisionChecker empty;
  SearchProblem p;
  p.start_p = {1, 2, 1};
  p.goal_p = {4, 3, 1.5};
  p.start_time = 5'000'000'000;
  p.start_yaw = -1.0;
  p.nominal_force = {0.5, 0, 0};
  p.start_a = p.nominal_force;
  SearchResult r;
  ASSERT_TRUE(astar.search(p, empty, &r).usable);
  const SampledPath s = r.sample_uniform(0.05);
  ASSERT_GE(s.points.size(), 2u);
  EXPECT_EQ(s.points.front().stamp, p.start_time);
  EXPECT_EQ(s.points.front().p, p.start_p);
  EXPECT_DOUBLE_EQ(s.points.front().yaw, -1.0);
  EXPECT_EQ(s.nominal_force, p.nominal_force);
  EXPECT_LT((s.points.back().p - p.goal_p).norm(), 1e-6);
}

}  // namespace
}  // namespace gust::frontend
