#include <gtest/gtest.h>

#include "gust/sim/quadrotor.hpp"

namespace gust::sim {
namespace {

auto no_force = [](const Eigen::Vector3d&, double) { return Eigen::Vector3d::Zero().eval(); };

double hover_speed(const VehicleParams& p, double mass) {
  return std::sqrt(mass * kGravity / (4 * p.thrust_coefficient));
}

TEST(Quadrotor, HoverIsAnEquilibrium) {
  VehicleParams p;
  Quadrotor quad(p, 0.0);
  QuadrotorState x;
  x.p = {0, 0, 1};
  x.rotor_speeds.setConstant(hover_speed(p, p.mass_kg));
  EXPECT_NEAR(x.rotor_speeds[0], 462.4, 0.5);  // the hummingbird's hover speed
  for (int i = 0; i < 1000; ++i) quad.step(&x, x.rotor_speeds, 1e-3, no_force);
  EXPECT_LT((x.p - Eigen::Vector3d(0, 0, 1)).norm(), 1e-9);
  EXPECT_LT(x.omega.norm(), 1e-12);
}

TEST(Quadrotor, FreeFallAndExternalForce) {
  VehicleParams p;
  p.rotor_speed_min = 0;
  Quadrotor quad(p, 0.0);
  QuadrotorState x;
  for (int i = 0; i < 1000; ++i) quad.step(&x, Eigen::Vector4d::Zero(), 1e-3, no_force);
  EXPECT_NEAR(x.p.z(), -0.5 * kGravity, 1e-9);
  EXPECT_NEAR(x.v.z(), -kGravity, 1e-9);
  // A constant external force adds a constant acceleration (drag aside, at rest start).
  QuadrotorState y;
  y.rotor_speeds.setConstant(hover_speed(p, p.mass_kg));
  auto push = [](const Eigen::Vector3d&, double) { return Eigen::Vector3d(0, 0, 1.0); };
  for (int i = 0; i < 1000; ++i) quad.step(&y, y.rotor_speeds, 1e-3, push);
  EXPECT_NEAR(y.p.z(), 0.5, 1e-9);
}

TEST(Quadrotor, PayloadMassNeedsMoreThrust) {
  VehicleParams p;
  p.mass_kg = 1.13;
  Quadrotor quad(p, 0.19);
  EXPECT_DOUBLE_EQ(quad.total_mass(), 1.32);
  QuadrotorState x;
  x.rotor_speeds.setConstant(hover_speed(p, 1.13));  // what the nominal mass needs
  EXPECT_NEAR(quad.acceleration(x, Eigen::Vector3d::Zero()).z(), -0.19 * kGravity / 1.32, 1e-9);
  x.rotor_speeds.setConstant(hover_speed(p, 1.32));
  EXPECT_NEAR(quad.acceleration(x, Eigen::Vector3d::Zero()).z(), 0.0, 1e-9);
}

TEST(Quadrotor, RotorDragOpposesHorizontalBodyVelocity) {
  VehicleParams p;
  Quadrotor quad(p, 0.0);
  QuadrotorState x;
  x.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  x.v = {2, -1, 0.5};
  x.rotor_speeds.setConstant(hover_speed(p, p.mass_kg));
  const Eigen::Vector3d a = quad.acceleration(x, Eigen::Vector3d::Zero());
  // Level: drag acts on the horizontal part only, -k_d v.
  EXPECT_NEAR((a - Eigen::Vector3d(-0.33 * 2, 0.33 * 1, 0)).norm(), 0.0, 1e-12);
}

TEST(Quadrotor, AllocationSignsAndMotorLag) {
  VehicleParams p;
  const Eigen::Matrix4d a = allocation_matrix(p);
  const double l = p.arm_length_m / std::sqrt(2.0);
  // Rotor 0 (front-left, CCW): rolls right-side-down (+x torque), pitches nose up (-y),
  // yaws the body clockwise (-z).
  EXPECT_NEAR(a(1, 0), l, 1e-12);
  EXPECT_NEAR(a(2, 0), -l, 1e-12);
  EXPECT_NEAR(a(3, 0), -p.moment_constant_m, 1e-12);
  EXPECT_NEAR(a(3, 1), p.moment_constant_m, 1e-12);
  EXPECT_NEAR(a.row(0).sum(), 4.0, 1e-12);
  EXPECT_GT(std::abs(a.determinant()), 1e-9);

  Quadrotor quad(p, 0.0);
  QuadrotorState x;
  x.rotor_speeds.setConstant(400);
  const int steps = static_cast<int>(std::round(p.motor_time_constant_up_s / 1e-4));
  for (int i = 0; i < steps; ++i) quad.step(&x, Eigen::Vector4d::Constant(500), 1e-4, no_force);
  EXPECT_NEAR(x.rotor_speeds[0], 400 + 100 * (1 - std::exp(-1.0)), 0.05);
  // Commands beyond the limit are clamped.
  for (int i = 0; i < 2000; ++i) quad.step(&x, Eigen::Vector4d::Constant(5000), 1e-3, no_force);
  EXPECT_NEAR(x.rotor_speeds[0], p.rotor_speed_max, 1e-6);
}

TEST(Quadrotor, TorqueFreeSpinKeepsAUnitQuaternion) {
  VehicleParams p;
  Quadrotor quad(p, 0.0);
  QuadrotorState x;
  x.omega = {0, 0, 1.0};
  x.rotor_speeds.setConstant(hover_speed(p, p.mass_kg));
  for (int i = 0; i < 1000; ++i) quad.step(&x, x.rotor_speeds, 1e-3, no_force);
  EXPECT_NEAR(yaw_of(x.q), 1.0, 1e-9);
  EXPECT_NEAR(x.q.norm(), 1.0, 1e-12);
  EXPECT_THROW(Quadrotor(p, -1.0), std::invalid_argument);
}

}  // namespace
}  // namespace gust::sim
