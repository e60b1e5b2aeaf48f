#include <gtest/gtest.h>

#include "gust/sim/autopilot.hpp"

namespace gust::sim {
namespace {

struct Fixture {
  VehicleParams vehicle;
  AutopilotParams params;
  QuadrotorState hover_state(const Eigen::Vector3d& p) const {
    QuadrotorState x;
    x.p = p;
    x.rotor_speeds.setConstant(std::sqrt(vehicle.mass_kg * kGravity / (4 * vehicle.thrust_coefficient)));
    return x;
  }
};

TEST(Autopilot, HoldsTheStartWithHoverThrustBeforeAnySetpoint) {
  Fixture f;
  Autopilot ap(f.params, f.vehicle, {1, 2, 1.5}, 0.3);
  QuadrotorState x = f.hover_state({1, 2, 1.5});
  x.q = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const AutopilotOutput out = ap.update(x, 0, 1e-3);
  EXPECT_EQ(out.mode, AutopilotMode::kHoldStart);
  EXPECT_NEAR((out.rotor_speed_cmd - x.rotor_speeds).norm(), 0.0, 1e-6);
  EXPECT_NEAR(out.accel_cmd.norm(), 0.0, 1e-9);
  EXPECT_NEAR(out.thrust_cmd_n, f.vehicle.mass_kg * kGravity, 1e-9);
  EXPECT_NEAR(yaw_of(out.attitude_des), 0.3, 1e-9);
}

TEST(Autopilot, AccelerationFeedforwardTiltsTheThrust) {
  Fixture f;
  Autopilot ap(f.params, f.vehicle, {0, 0, 1}, 0);
  Setpoint sp;
  sp.position = {0, 0, 1};
  sp.acceleration = {1.5, 0, 0};
  ap.accept(sp, 0);
  const AutopilotOutput out = ap.update(f.hover_state({0, 0, 1}), 0, 1e-3);
  EXPECT_EQ(out.mode, AutopilotMode::kTracking);
  const Eigen::Vector3d euler = quaternion_to_euler(out.attitude_des);
  EXPECT_NEAR(euler.y(), std::atan2(1.5, kGravity), 1e-9);  // pitch > 0 tilts thrust to +x
  EXPECT_NEAR(euler.x(), 0.0, 1e-9);
  // Still level: T = f . (R e_z) = m g, so a_cmd = z_des T / m - g e_z; once the body has
  // tilted to z_des, T = |f| and a_cmd = (1.5, 0, 0).
  const Eigen::Vector3d z_des = Eigen::Vector3d(1.5, 0, kGravity).normalized();
  EXPECT_NEAR((out.accel_cmd - (z_des * kGravity - kGravity * Eigen::Vector3d::UnitZ())).norm(), 0.0, 1e-9);
  QuadrotorState tilted = f.hover_state({0, 0, 1});
  tilted.q = out.attitude_des;
  EXPECT_NEAR((ap.update(tilted, 0, 1e-3).accel_cmd - Eigen::Vector3d(1.5, 0, 0)).norm(), 0.0, 1e-9);
  // The body must pitch: the rate command is about +y.
  EXPECT_GT(out.rate_cmd.y(), 0.5);
}

TEST(Autopilot, TiltIsLimited) {
  Fixture f;
  Autopilot ap(f.params, f.vehicle, {0, 0, 1}, 0);
  Setpoint sp;
  sp.position = {0, 0, 1};
  sp.acceleration = {0, 50, 0};
  ap.accept(sp, 0);
  const AutopilotOutput out = ap.update(f.hover_state({0, 0, 1}), 0, 1e-3);
  const double tilt = std::acos(out.attitude_des.toRotationMatrix()(2, 2));
  EXPECT_NEAR(tilt, f.params.max_tilt_deg * M_PI / 180.0, 1e-9);
  for (int i = 0; i < 4; ++i) {
    EXPECT_LE(out.rotor_speed_cmd[i], f.vehicle.rotor_speed_max);
    EXPECT_GE(out.rotor_speed_cmd[i], f.vehicle.rotor_speed_min);
  }
}

TEST(Autopilot, ReferenceLifeTrackHoldLandAsCommanded) {
  Fixture f;
  Autopilot ap(f.params, f.vehicle, {0, 0, 1}, 0);
  EXPECT_EQ(ap.mode(), AutopilotMode::kHoldStart);
  Setpoint sp;
  sp.stamp = from_sec(1.0);
  sp.position = {1, 0, 2};
  sp.velocity = {1, 0, 0};
  sp.yaw = 0.5;
  ap.accept(sp, from_sec(1.0));
  EXPECT_EQ(ap.mode(), AutopilotMode::kTracking);
  EXPECT_NEAR(ap.reference(from_sec(1.1)).position.x(), 1.1, 1e-9);  // extrapolated
  // Extrapolated by at most max_extrapolation_s, and no timeout of its own.
  EXPECT_NEAR(ap.reference(from_sec(9.0)).position.x(), 1.2, 1e-9);
  EXPECT_EQ(ap.mode(), AutopilotMode::kTracking);
  ap.hold(from_sec(1.5));
  EXPECT_EQ(ap.mode(), AutopilotMode::kHold);
  const Reference hold = ap.reference(from_sec(2.0));
  EXPECT_NEAR(hold.position.x(), 1.2, 1e-9);  // the reference when the hold began
  EXPECT_EQ(hold.velocity, Eigen::Vector3d::Zero());
  ap.land(from_sec(4.0));
  EXPECT_EQ(ap.mode(), AutopilotMode::kLanding);
  const Reference land = ap.reference(from_sec(5.0));
  EXPECT_NEAR(land.position.x(), 1.2, 1e-9);
  EXPECT_NEAR(land.position.z(), 2.0 - 0.5 * 1.0, 1e-9);
  EXPECT_NEAR(land.velocity.z(), -0.5, 1e-12);
  EXPECT_NEAR(land.yaw, 0.5, 1e-12);
  // A setpoint before touchdown resumes tracking.
  ap.accept(sp, from_sec(5.0));
  EXPECT_EQ(ap.mode(), AutopilotMode::kTracking);
  ap.land(from_sec(5.5));  // from tracking: holds the reference of 5.5 s and descends
  EXPECT_NEAR(ap.reference(from_sec(6.5)).position.z(), 1.5, 1e-9);
  ap.set_landed();
  EXPECT_EQ(ap.mode(), AutopilotMode::kLanded);
  const AutopilotOutput out = ap.update(f.hover_state({1.2, 0, 0.13}), from_sec(7.0), 1e-3);
  EXPECT_EQ(out.rotor_speed_cmd, Eigen::Vector4d::Constant(f.vehicle.rotor_speed_min));
  // A landed vehicle ignores new setpoints and commands.
  ap.accept(sp, from_sec(8.0));
  ap.hold(from_sec(8.0));
  EXPECT_EQ(ap.mode(), AutopilotMode::kLanded);
}

TEST(Autopilot, ObserverEstimatesAConstantResidual) {
  Fixture f;
  f.params.observer = true;
  f.vehicle.drag_coefficient = 0.0;
  Autopilot ap(f.params, f.vehicle, {0, 0, 1}, 0);
  // A level vehicle at hover thrust accelerating at (0, 1, 0): the residual is 1 m/s^2 on y.
  QuadrotorState x = f.hover_state({0, 0, 1});
  AutopilotOutput out;
  for (int k = 0; k < 2000; ++k) {
    x.v = {0, 1e-3 * k, 0};
    out = ap.update(x, k * kNsPerMs, 1e-3);
  }
  EXPECT_NEAR(out.disturbance.y(), 1.0, 1e-5);  // low-pass settled after 13 tau
  EXPECT_NEAR(out.disturbance.x(), 0.0, 1e-9);
  EXPECT_NEAR(out.disturbance.z(), 0.0, 1e-9);
  // Drag is part of the model: cruising at constant 2 m/s with level hover thrust means
  // something cancels the drag k_d v = 0.66 m/s^2.
  Fixture g;
  g.params.observer = true;
  Autopilot ap2(g.params, g.vehicle, {0, 0, 1}, 0);
  QuadrotorState y = g.hover_state({0, 0, 1});
  y.v = {0, 2, 0};
  for (int k = 0; k < 2000; ++k) out = ap2.update(y, k * kNsPerMs, 1e-3);
  EXPECT_NEAR(out.disturbance.y(), 0.33 * 2, 1e-5);
}

TEST(Autopilot, MixerPrioritisesRollPitchOverYaw) {
  Fixture f;
  f.params.k_rate = {20, 20, 1000};  // absurd yaw gain: saturates the rotors on yaw
  Autopilot ap(f.params, f.vehicle, {0, 0, 1}, 0);
  QuadrotorState x = f.hover_state({0, 0, 1});
  x.omega = {0, 0, -3};  // spinning: the yaw loop wants a huge torque
  Setpoint sp;
  sp.position = {0, 0, 1};
  sp.acceleration = {2, 0, 0};
  ap.accept(sp, 0);
  const AutopilotOutput out = ap.update(x, 0, 1e-3);
  const Eigen::Matrix4d a = allocation_matrix(f.vehicle);
  const Eigen::Vector4d wrench = a * (f.vehicle.thrust_coefficient * out.rotor_speed_cmd.cwiseAbs2());
  // Collective thrust and pitch torque delivered; yaw only with what remained.
  EXPECT_NEAR(wrench[0], out.thrust_cmd_n, 1e-6);
  const Eigen::Vector3d torque_wanted = f.vehicle.inertia_kgm2.cwiseProduct(
      f.params.k_rate.cwiseProduct(out.rate_cmd - x.omega));
  EXPECT_NEAR(wrench[2], torque_wanted.y(), 1e-6);
  EXPECT_GT(wrench[3], 0.0);
  EXPECT_LT(wrench[3], torque_wanted.z());
  for (int i = 0; i < 4; ++i) EXPECT_LE(out.rotor_speed_cmd[i], f.vehicle.rotor_speed_max + 1e-9);
}

TEST(Autopilot, RejectsInvalidParameters) {
  VehicleParams v;
  AutopilotParams p;
  p.kp = {1, -1, 1};
  EXPECT_THROW(Autopilot(p, v, {0, 0, 1}, 0), std::invalid_argument);
  p = AutopilotParams{};
  p.max_extrapolation_s = 0.0;
  EXPECT_THROW(Autopilot(p, v, {0, 0, 1}, 0), std::invalid_argument);
}

}  // namespace
}  // namespace gust::sim
