// gust/px4/frames.hpp: PX4's NED / FRD against Gust's ENU / FLU, with known values and
// round trips.
#include "gust/px4/frames.hpp"

#include <gtest/gtest.h>

#include <random>

namespace gust::px4 {
namespace {

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

TEST(Frames, WorldVectorsSwapNorthEastAndFlipDown) {
  // 3 m north, 2 m east, 1 m below the origin.
  EXPECT_TRUE(ned_to_enu({3, 2, 1}).isApprox(Eigen::Vector3d(2, 3, -1)));
  EXPECT_TRUE(enu_to_ned({2, 3, -1}).isApprox(Eigen::Vector3d(3, 2, 1)));
}

TEST(Frames, BodyVectorsFlipRightAndDown) {
  // A roll rate to the right (FRD +x) stays +x; a yaw rate clockwise from above (FRD +z)
  // is counter-clockwise negative in FLU; PX4's accelerometer at rest reads -g on z.
  EXPECT_TRUE(frd_to_flu({0.1, 0.2, 0.3}).isApprox(Eigen::Vector3d(0.1, -0.2, -0.3)));
  EXPECT_TRUE(frd_to_flu({0, 0, -9.81}).isApprox(Eigen::Vector3d(0, 0, 9.81)));
  EXPECT_TRUE(flu_to_frd({0, 0, 9.81}).isApprox(Eigen::Vector3d(0, 0, -9.81)));
}

TEST(Frames, YawZeroNorthIsYawHalfPiInEnu) {
  EXPECT_NEAR(yaw_ned_to_enu(0.0), M_PI_2, 1e-12);
  EXPECT_NEAR(yaw_ned_to_enu(M_PI_2), 0.0, 1e-12);           // facing east
  EXPECT_NEAR(std::abs(yaw_ned_to_enu(-M_PI_2)), M_PI, 1e-12);  // facing west
  EXPECT_NEAR(yaw_enu_to_ned(M_PI_2), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(yaw_rate_ned_to_enu(0.4), -0.4);
  // The identity attitude in NED/FRD faces north: in ENU/FLU it is yaw pi/2, level.
  const Eigen::Quaterniond q = ned_frd_to_enu_flu(Eigen::Quaterniond::Identity());
  EXPECT_NEAR(yaw_of(q), M_PI_2, 1e-12);
  EXPECT_TRUE((q * Eigen::Vector3d::UnitZ()).isApprox(Eigen::Vector3d::UnitZ(), 1e-12)) << "body up is world up";
}

TEST(Frames, AKnownNedPoseArrivesAsTheRightEnuPose) {
  // Facing east (NED yaw +90 deg), pitched nose-up 10 deg, at 5 m north, 1 m east, 2 m up.
  const double pitch = 10.0 * M_PI / 180.0;
  const Eigen::Quaterniond q_ned_frd = Eigen::AngleAxisd(M_PI_2, Eigen::Vector3d::UnitZ()) *
                                       Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY());
  const Eigen::Vector3d p_enu = ned_to_enu({5, 1, -2});
  EXPECT_TRUE(p_enu.isApprox(Eigen::Vector3d(1, 5, 2)));
  const Eigen::Quaterniond q = ned_frd_to_enu_flu(q_ned_frd);
  const Eigen::Vector3d nose = q * Eigen::Vector3d::UnitX();
  // The nose points east (ENU +x) and up by the pitch angle.
  EXPECT_NEAR(nose.x(), std::cos(pitch), 1e-12);
  EXPECT_NEAR(nose.y(), 0.0, 1e-12);
  EXPECT_NEAR(nose.z(), std::sin(pitch), 1e-12);
  // The body's left (FLU +y) points north.
  EXPECT_TRUE((q * Eigen::Vector3d::UnitY()).isApprox(Eigen::Vector3d::UnitY(), 1e-12));
  EXPECT_NEAR(yaw_of(q), yaw_ned_to_enu(M_PI_2), 1e-12);
}

TEST(Frames, BodyVectorsRotateConsistentlyInBothConventions) {
  std::mt19937 rng(7);
  std::normal_distribution<double> n;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Quaterniond q_ned_frd = Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
    const Eigen::Vector3d v_frd(n(rng), n(rng), n(rng));
    // Rotating a body vector to the world and converting it equals converting both first.
    const Eigen::Vector3d a = ned_to_enu(q_ned_frd * v_frd);
    const Eigen::Vector3d b = ned_frd_to_enu_flu(q_ned_frd) * frd_to_flu(v_frd);
    EXPECT_TRUE(a.isApprox(b, 1e-12));
    // Round trips.
    EXPECT_TRUE(enu_flu_to_ned_frd(ned_frd_to_enu_flu(q_ned_frd)).isApprox(q_ned_frd, 1e-12) ||
                enu_flu_to_ned_frd(ned_frd_to_enu_flu(q_ned_frd)).coeffs().isApprox(-q_ned_frd.coeffs(), 1e-12));
    EXPECT_TRUE(enu_to_ned(ned_to_enu(v_frd)).isApprox(v_frd));
    EXPECT_TRUE(flu_to_frd(frd_to_flu(v_frd)).isApprox(v_frd));
    const double yaw = std::uniform_real_distribution<double>(-M_PI, M_PI)(rng);
    EXPECT_NEAR(wrap_angle(yaw_enu_to_ned(yaw_ned_to_enu(yaw)) - yaw), 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace gust::px4
