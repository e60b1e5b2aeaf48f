// gust/msgs/validate.hpp: the shared plausibility checks (issue 20).
#include "gust/msgs/validate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "gust/msgs/messages.hpp"

namespace gust::msgs {
namespace {

msg::Odometry good_odometry() {
  msg::Odometry o;
  o.position(to_msg(Eigen::Vector3d(1, 2, 3)));
  o.velocity(to_msg(Eigen::Vector3d(1, 0, 0)));
  o.orientation(to_msg(Eigen::Quaterniond::Identity()));
  return o;
}

TEST(Validate, Odometry) {
  EXPECT_EQ(check_odometry(good_odometry()), "");
  msg::Odometry o = good_odometry();
  o.orientation().w(1.3);
  EXPECT_EQ(check_odometry(o), "orientation: |q| = 1.3, must be 1 +- 0.01");
  o = good_odometry();
  o.velocity().x(std::nan(""));
  EXPECT_EQ(check_odometry(o), "non-finite position, velocity or angular_velocity");
  o = good_odometry();
  o.velocity().y(300);
  EXPECT_NE(check_odometry(o).find("speed 300"), std::string::npos) << check_odometry(o);
  o = good_odometry();
  o.position().z(-2e4);
  EXPECT_NE(check_odometry(o).find("beyond +-10000 m"), std::string::npos);
  o = good_odometry();
  o.angular_velocity().z(100);
  EXPECT_NE(check_odometry(o).find("angular_velocity"), std::string::npos);
  o = good_odometry();
  o.position_sigma().x(-1);
  EXPECT_EQ(check_odometry(o), "negative or non-finite sigma");
}

msg::ExternalForce force(const Eigen::Vector3d& f, double sigma, TimeNs t) {
  msg::ExternalForce m;
  m.header(make_header(t, 0, "world"));
  m.force(to_msg(f));
  m.sigma(to_msg(Eigen::Vector3d::Constant(sigma)));
  m.nominal_force(to_msg(f));
  m.nominal_valid(true);
  m.valid(true);
  return m;
}

TEST(Validate, ExternalForceEnvelope) {
  EXPECT_DOUBLE_EQ(envelope_from_thrust(2.0 * 9.81), 9.81);
  EXPECT_EQ(check_external_force(force({0, 2, 0}, 0.1, 0), 9.81), "");
  EXPECT_EQ(check_external_force(force({0, 0, 1e6}, 0.1, 0), 9.81),
            "force (0, 0, 1e+06) outside the physical envelope +-9.81 m/s^2");
  msg::ExternalForce m = force({0, 1, 0}, 0.1, 0);
  m.residual_bound().y(-0.5);
  EXPECT_NE(check_external_force(m, 9.81).find("residual_bound"), std::string::npos);
  m = force({0, 1, 0}, 0.1, 0);
  m.sigma().z(std::numeric_limits<double>::infinity());
  EXPECT_NE(check_external_force(m, 9.81).find("sigma"), std::string::npos);
  m = force({0, 1, 0}, 0.1, 0);
  m.nominal_force().x(20);
  EXPECT_NE(check_external_force(m, 9.81).find("nominal_force (20, 1, 0) outside"), std::string::npos);
}

TEST(Validate, ForceGateRefusesLoneJumpsAndAcceptsPersistentSteps) {
  ForceGate gate{ForceGateOptions{}};
  const TimeNs dt = 50 * kNsPerMs;
  EXPECT_EQ(gate.check(force({0, 1, 0}, 0.1, 0)), "");
  EXPECT_EQ(gate.check(force({0, 3.5, 0}, 0.1, dt)), "");  // below the 3 m/s^2 floor
  EXPECT_EQ(gate.check(force({0, 1.5, 0}, 0.1, dt + 1)), "");
  // A lone wild sample inside the envelope: refused, and the old level continues.
  EXPECT_NE(gate.check(force({0, 8, 0}, 0.1, 2 * dt)).find("jumped by 6.50"), std::string::npos);
  EXPECT_EQ(gate.check(force({0, 1.4, 0}, 0.1, 3 * dt)), "");
  // A persistent step (3 consistent estimates): the third is accepted.
  EXPECT_NE(gate.check(force({0, 6, 0}, 0.1, 4 * dt)), "");
  EXPECT_NE(gate.check(force({0, 6.1, 0}, 0.1, 5 * dt)), "");
  EXPECT_EQ(gate.check(force({0, 6.05, 0}, 0.1, 6 * dt)), "");
  EXPECT_EQ(gate.check(force({0, 6.0, 0}, 0.1, 7 * dt)), "");
  EXPECT_EQ(gate.refused(), 3u);
  // A large uncertainty widens what counts as consistent.
  EXPECT_EQ(gate.check(force({0, 2.0, 0}, 1.0, 8 * dt)), "");
  // After reset_after_s without an accepted estimate, the next one starts afresh.
  EXPECT_EQ(gate.check(force({0, -6, 0}, 0.1, 8 * dt + 2 * kNsPerSec)), "");
  EXPECT_NE(gate.check(force({0, 0, 50}, 0.1, 9 * dt + 2 * kNsPerSec)).find("envelope"), std::string::npos);
  ForceGateOptions bad;
  bad.confirm_count = 0;
  EXPECT_EQ(bad.validate(), "confirm_count = 0: must be in [1, 100]");
}

msg::ReferencePath path(int n) {
  msg::ReferencePath p;
  p.path_id(4);
  p.dt(0.1);
  for (int i = 0; i < n; ++i) {
    msg::PathSample s;
    s.t_ns(i * 100 * kNsPerMs);
    s.position(to_msg(Eigen::Vector3d(0.1 * i, 0, 1)));
    s.velocity(to_msg(Eigen::Vector3d(1, 0, 0)));
    p.samples().push_back(s);
  }
  return p;
}

msg::Polytope box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  msg::Polytope p;
  for (int i = 0; i < 3; ++i) {
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[i] = 1;
    msg::Halfspace a, b;
    a.normal(to_msg(n));
    a.offset(hi[i]);
    b.normal(to_msg(Eigen::Vector3d(-n)));
    b.offset(-lo[i]);
    p.halfspaces().push_back(a);
    p.halfspaces().push_back(b);
  }
  return p;
}

TEST(Validate, ReferencePath) {
  EXPECT_EQ(check_reference_path(path(5)), "");
  EXPECT_EQ(check_reference_path(path(0)), "no samples");
  msg::ReferencePath p = path(5);
  p.samples()[3].t_ns(p.samples()[2].t_ns());
  EXPECT_EQ(check_reference_path(p), "sample 3: t_ns not after the previous sample's");
  p = path(5);
  p.samples()[1].acceleration().x(std::nan(""));
  EXPECT_EQ(check_reference_path(p), "sample 1: non-finite");
  p = path(5);
  p.dt(0);
  EXPECT_EQ(check_reference_path(p), "dt 0: must be > 0");
}

TEST(Validate, Corridor) {
  const msg::ReferencePath p = path(5);
  msg::Corridor c;
  c.path_id(4);
  c.polytopes().push_back(box({-1, -1, 0}, {1, 1, 2}));
  c.sample_polytope().assign(5, 0);
  EXPECT_EQ(check_corridor(c, 32), "");
  EXPECT_EQ(check_corridor_holds_path(c, p), "");
  msg::Corridor bad = c;
  bad.polytopes()[0].halfspaces().resize(3);
  EXPECT_EQ(check_corridor(bad, 32), "polytope 0: 3 halfspaces, must be 4..32");
  bad = c;
  bad.polytopes()[0].halfspaces()[2].normal().y(1e6);
  EXPECT_EQ(check_corridor(bad, 32), "polytope 0: normal 2 has length 1e+06, must be 1");
  bad = c;
  bad.polytopes().clear();
  EXPECT_EQ(check_corridor(bad, 32), "no polytopes");
  bad = c;
  bad.sample_polytope()[4] = 1;
  EXPECT_EQ(check_corridor(bad, 32), "sample_polytope[4] = 1 out of range (1 polytopes)");
  bad = c;
  bad.path_id(3);
  EXPECT_EQ(check_corridor_holds_path(bad, p), "corridor is for path 3, not 4");
  bad = c;
  bad.polytopes()[0] = box({-1, -1, 0}, {0.25, 1, 2});
  EXPECT_EQ(check_corridor_holds_path(bad, p), "sample 3 is 0.05 m outside its polytope 0");
  bad = c;
  bad.sample_polytope().pop_back();
  EXPECT_EQ(check_corridor_holds_path(bad, p), "4 sample polytopes for 5 samples");
}

TEST(Validate, Goal) {
  msg::Goal g;
  EXPECT_EQ(check_goal(g), "");
  g.tolerance(-1);
  EXPECT_EQ(check_goal(g), "tolerance -1: must be >= 0");
  g.tolerance(0);
  g.x(std::nan(""));
  EXPECT_EQ(check_goal(g), "non-finite position");
}

}  // namespace
}  // namespace gust::msgs
