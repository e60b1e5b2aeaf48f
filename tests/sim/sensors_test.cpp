#include <gtest/gtest.h>

#include "gust/core/math.hpp"
#include "gust/sim/sensors.hpp"

namespace gust::sim {
namespace {

GroundTruthSample at_rest(const Eigen::Quaterniond& q) {
  GroundTruthSample g;
  g.position = {1, 2, 1.5};
  g.orientation = q;
  return g;
}

TEST(Sensors, ImuSpecificForceNoiseAndInitialBias) {
  ImuParams p;
  p.accel_bias_initial = {0.1, -0.05, 0.2};
  p.accel_bias_random_walk = 0;
  p.gyro_bias_random_walk = 0;
  ImuModel imu(p, 1);
  // Rolled +90 deg about x: gravity's reaction reads along body +y.
  const GroundTruthSample g = at_rest(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitX())));
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sq = Eigen::Vector3d::Zero();
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const ImuSample s = imu.sample(g);
    mean += s.accel;
    sq += s.accel.cwiseAbs2();
  }
  mean /= n;
  const Eigen::Vector3d sigma = (sq / n - mean.cwiseAbs2()).cwiseSqrt();
  EXPECT_NEAR(mean.x(), 0.1, 0.005);
  EXPECT_NEAR(mean.y(), kGravity - 0.05, 0.005);
  EXPECT_NEAR(mean.z(), 0.2, 0.005);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(sigma[i], 0.004 * 20.0, 0.003);
}

TEST(Sensors, ImuBiasWalksAtItsRate) {
  ImuParams p;
  p.accel_bias_random_walk = 0.01;
  // Over many independent walks of 100 s the bias spreads by 0.01 * sqrt(100) = 0.1.
  double sq = 0;
  const int walks = 100;
  for (int w = 0; w < walks; ++w) {
    ImuModel imu(p, 100 + w);
    for (int k = 0; k < 40000; ++k) imu.sample(at_rest(Eigen::Quaterniond::Identity()));
    sq += imu.accel_bias().squaredNorm() / 3.0;
  }
  EXPECT_NEAR(std::sqrt(sq / walks), 0.1, 0.012);
}

TEST(Sensors, PoseNoiseAndLatency) {
  PoseParams p;
  p.position_sigma = 0.05;
  p.attitude_sigma = 0.02;
  p.latency_s = 0.04;
  PoseSensor pose(p, 3);
  GroundTruthSample g = at_rest(Eigen::Quaterniond::Identity());
  g.stamp = from_sec(2.0);
  double sp = 0, sa = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const PoseSample s = pose.sample(g);
    EXPECT_EQ(s.stamp, g.stamp);
    EXPECT_EQ(s.available, from_sec(2.04));
    sp += (s.position - g.position).squaredNorm() / 3.0;
    sa += std::pow(Eigen::AngleAxisd(s.orientation).angle(), 2) / 3.0;
  }
  EXPECT_NEAR(std::sqrt(sp / n), 0.05, 0.002);
  EXPECT_NEAR(std::sqrt(sa / n), 0.02, 0.001);
}

TEST(Sensors, RotorSpeedNoise) {
  RotorSpeedParams p;
  p.noise_sigma = 2.0;
  RotorSpeedSensor r(p, 5);
  GroundTruthSample g;
  g.rotor_speeds = {400, 410, 420, 430};
  Eigen::Vector4d mean = Eigen::Vector4d::Zero();
  double sq = 0;
  const int n = 10000;
  for (int k = 0; k < n; ++k) {
    const RotorSpeedSample s = r.sample(g);
    mean += s.speeds;
    sq += (s.speeds - g.rotor_speeds).squaredNorm() / 4.0;
  }
  EXPECT_NEAR((mean / n - g.rotor_speeds).norm(), 0.0, 0.1);
  EXPECT_NEAR(std::sqrt(sq / n), 2.0, 0.05);
}

TEST(Sensors, TiltedDepthCameraSeesTheGroundWhereItShould) {
  WorldSpec spec;
  spec.ground = true;
  const World world(spec);
  DepthParams p;
  p.mount_pitch_deg = 30;
  p.mount_position = {0, 0, 0};
  p.noise_sigma = 0.005;
  DepthSensor cam(p, 9);
  GroundTruthSample g = at_rest(Eigen::Quaterniond::Identity());
  const DepthCloud c = cam.capture(world, g);
  // The optical axis points 30 deg down from 1.5 m: the centre pixels see the ground at 3 m.
  double centre_range = 0;
  int centre = 0;
  ASSERT_GT(c.points.size(), 5000u);
  const Eigen::Matrix3d R = c.sensor_orientation.toRotationMatrix();
  for (const auto& q : c.points) {
    const Eigen::Vector3d w = c.sensor_position + R * q.cast<double>();
    EXPECT_NEAR(w.z(), 0.0, 0.03);  // every return is on the ground
    if (std::abs(q.y() / q.x()) < 0.01 && std::abs(q.z() / q.x()) < 0.01) {
      centre_range += q.norm();
      ++centre;
    }
  }
  ASSERT_GT(centre, 0);
  EXPECT_NEAR(centre_range / centre, 3.0, 0.03);
}

TEST(Sensors, InterpolationIsLinearWithSlerp) {
  GroundTruthSample a, b;
  a.stamp = 0;
  b.stamp = 1000;
  b.position = {2, 0, 0};
  b.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Eigen::Vector3d::UnitZ()));
  const GroundTruthSample m = interpolate(a, b, 0.25);
  EXPECT_EQ(m.stamp, 250);
  EXPECT_NEAR(m.position.x(), 0.5, 1e-12);
  EXPECT_NEAR(yaw_of(m.orientation), 0.25, 1e-12);
}

}  // namespace
}  // namespace gust::sim
