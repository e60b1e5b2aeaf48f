#include "px4_peer.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>

#include "gust/px4/px4_topics.hpp"
#include "gust/sim/sim_messages.hpp"

namespace gust::px4::testing {

namespace {

// The peer's own frame maps, written as matrices (independent of gust/px4/frames.hpp,
// which is what is under test): world ENU -> NED and body FLU -> FRD.
const Eigen::Matrix3d& enu_to_ned_matrix() {
  static const Eigen::Matrix3d m = (Eigen::Matrix3d() << 0, 1, 0, 1, 0, 0, 0, 0, -1).finished();
  return m;
}
const Eigen::Matrix3d& flu_to_frd_matrix() {
  static const Eigen::Matrix3d m = Eigen::Vector3d(1, -1, -1).asDiagonal();
  return m;
}
std::array<float, 3> ned(const Eigen::Vector3d& enu) {
  const Eigen::Vector3d v = enu_to_ned_matrix() * enu;
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
std::array<float, 3> frd(const Eigen::Vector3d& flu) {
  const Eigen::Vector3d v = flu_to_frd_matrix() * flu;
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}
std::array<float, 4> q_ned_frd(const Eigen::Quaterniond& q_enu_flu) {
  const Eigen::Matrix3d r = enu_to_ned_matrix() * q_enu_flu.toRotationMatrix() * flu_to_frd_matrix();
  const Eigen::Quaterniond q(r);
  return {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
}
Eigen::Vector3d enu(const std::array<float, 3>& n) {
  return enu_to_ned_matrix().transpose() * Eigen::Vector3d(n[0], n[1], n[2]);
}

}  // namespace

Px4Peer::Px4Peer(Bus& bus, const sim::Scenario& scenario, const Px4PeerOptions& options,
                 std::function<void(const sim::Summary&)> on_finished)
    : bus_(bus),
      options_(options),
      sim_(scenario),
      epoch_(bus.now()),
      boot_(bus.now() - from_sec(options.boot_age_s)),
      on_finished_(std::move(on_finished)),
      nav_state_(kNavStateAutoLoiter) {
  const Px4TopicNames t = px4_topic_names();
  odometry_pub_ = bus_.advertise<px4m::VehicleOdometry_>(t.vehicle_odometry);
  imu_pub_ = bus_.advertise<px4m::SensorCombined_>(t.sensor_combined);
  if (options_.esc_status) esc_pub_ = bus_.advertise<px4m::EscStatus_>(t.esc_status);
  status_pub_ = bus_.advertise<px4m::VehicleStatus_>(t.vehicle_status);
  ack_pub_ = bus_.advertise<px4m::VehicleCommandAck_>(t.vehicle_command_ack);
  depth_pub_ = bus_.advertise<msg::PointCloud>("depth_points");
  truth_pub_ = bus_.advertise<msg::GroundTruth>("ground_truth");
  event_pub_ = bus_.advertise<msg::SimEvent>("sim_events");
  bus_.subscribe<px4m::OffboardControlMode_>(t.offboard_control_mode,
                                             [this](const px4m::OffboardControlMode_& m) { on_heartbeat(m); });
  bus_.subscribe<px4m::TrajectorySetpoint_>(t.trajectory_setpoint,
                                            [this](const px4m::TrajectorySetpoint_& m) { on_setpoint(m); });
  bus_.subscribe<px4m::VehicleCommand_>(t.vehicle_command, [this](const px4m::VehicleCommand_& m) { on_command(m); });
  bus_.timer(from_hz(options_.step_rate_hz), [this] { on_step(); });
}

bool Px4Peer::heartbeat_live(TimeNs now) const {
  return have_heartbeat_ && now - last_heartbeat_ <= from_sec(options_.offboard_loss_timeout_s);
}

void Px4Peer::on_heartbeat(const px4m::OffboardControlMode_& m) {
  if (!m.position()) return;  // the peer only flies position setpoints
  ++counters_.heartbeats;
  have_heartbeat_ = true;
  last_heartbeat_ = bus_.now();
}

void Px4Peer::set_nav_state(uint8_t nav, const std::string& why) {
  if (nav == nav_state_) return;
  spdlog::info("px4 peer: nav_state {} -> {}: {}", nav_state_, nav, why);
  nav_state_ = nav;
  publish_status();
}

void Px4Peer::pilot_switch(uint8_t nav) {
  if (nav_state_ == kNavStateOffboard && nav != kNavStateOffboard)
    sim_.command_hold(bus_.now() - epoch_, "PX4: the pilot switched out of offboard");
  set_nav_state(nav, "pilot switch");
}

void Px4Peer::on_command(const px4m::VehicleCommand_& m) {
  const TimeNs now = bus_.now();
  uint8_t result = kResultAccepted;
  if (m.command() == kCmdDoSetMode && m.param1() == kModeFlagCustomModeEnabled &&
      m.param2() == kPx4CustomMainModeOffboard) {
    if (heartbeat_live(now)) {
      ++counters_.mode_accepted;
      set_nav_state(kNavStateOffboard, "DO_SET_MODE offboard with a live heartbeat");
    } else {
      ++counters_.mode_rejected;
      result = kResultTemporarilyRejected;
      spdlog::warn("px4 peer: offboard refused: no offboard_control_mode heartbeat");
    }
  } else if (m.command() == kCmdDoSetMode && m.param1() == kModeFlagCustomModeEnabled &&
             m.param2() == kPx4CustomMainModeAuto && m.param3() == kPx4CustomSubModeAutoLoiter) {
    if (options_.accept_hold) {
      ++counters_.hold_accepted;
      if (nav_state_ != kNavStateAutoLoiter) sim_.command_hold(now - epoch_, "PX4: DO_SET_MODE hold");
      set_nav_state(kNavStateAutoLoiter, "DO_SET_MODE hold (AUTO_LOITER)");
    } else {
      result = kResultDenied;
      spdlog::warn("px4 peer: hold refused (configured to refuse it)");
    }
  } else if (m.command() == kCmdComponentArmDisarm) {
    armed_ = m.param1() == 1.0f;
    if (armed_) ++counters_.arm_accepted;
    publish_status();
  } else {
    result = 3;  // unsupported
  }
  px4m::VehicleCommandAck_ ack;
  ack.timestamp(px4_us(now));
  ack.command(m.command());
  ack.result(result);
  ack.target_system(m.source_system());
  ack.target_component(m.source_component());
  ack_pub_.publish(ack);
}

void Px4Peer::on_setpoint(const px4m::TrajectorySetpoint_& m) {
  const TimeNs now = bus_.now();
  if (nav_state_ != kNavStateOffboard || !armed_) {
    ++counters_.setpoints_ignored;
    return;
  }
  ++counters_.setpoints_flown;
  sim::Setpoint sp;
  sp.stamp = (m.timestamp() > 0 ? boot_ + static_cast<TimeNs>(m.timestamp()) * 1000 : now) - epoch_;
  sp.position = enu(m.position());
  sp.velocity = enu(m.velocity());
  sp.acceleration = enu(m.acceleration());
  sp.yaw = std::atan2(std::cos(m.yaw()), std::sin(m.yaw()));  // from north clockwise -> from east anticlockwise
  sp.yaw_rate = -m.yawspeed();
  sim_.set_setpoint(sp, now - epoch_);
}

void Px4Peer::on_step() {
  if (finished_reported_) return;
  const TimeNs now = bus_.now();
  if (nav_state_ == kNavStateOffboard && !heartbeat_live(now)) {
    ++counters_.offboard_losses;
    sim_.command_hold(now - epoch_, "PX4 failsafe: offboard heartbeat lost");
    set_nav_state(kNavStateAutoLoiter, "offboard heartbeat lost for COM_OF_LOSS_T: failsafe hold");
  }
  sim_.advance_to(now - epoch_);
  if (sim_.finished()) sim_.advance_to(sim_.time());
  publish(sim_.take_outputs());
  if (now - last_status_ >= from_hz(options_.status_rate_hz)) publish_status();
  if (sim_.finished() && !finished_reported_) {
    finished_reported_ = true;
    if (on_finished_) on_finished_(sim_.summary());
  }
}

void Px4Peer::end_run(const std::string& reason) {
  if (finished_reported_) return;
  sim_.end_run(reason);
  publish(sim_.take_outputs());
  finished_reported_ = true;
}

void Px4Peer::publish_status() {
  const TimeNs now = bus_.now();
  last_status_ = now;
  px4m::VehicleStatus_ s;
  s.timestamp(px4_us(now));
  s.arming_state(armed_ ? kArmingStateArmed : kArmingStateDisarmed);
  s.nav_state(nav_state_);
  s.nav_state_user_intention(nav_state_);
  s.vehicle_type(1);  // rotary wing
  s.system_id(1);
  s.component_id(1);
  s.pre_flight_checks_pass(true);
  status_pub_.publish(s);
}

void Px4Peer::publish(const sim::SimOutputs& out) {
  const Eigen::Vector3d v_enu = sim_.truth().velocity;
  const Eigen::Vector3d w_flu = sim_.truth().angular_velocity;
  for (const auto& p : out.poses) {
    px4m::VehicleOdometry_ m;
    m.timestamp(px4_us(epoch_ + p.available));
    m.timestamp_sample(px4_us(epoch_ + p.stamp));
    m.pose_frame(kPoseFrameNed);
    m.position(ned(p.position));
    m.q(q_ned_frd(p.orientation));
    m.velocity_frame(kVelocityFrameNed);
    m.velocity(ned(v_enu));
    m.angular_velocity(frd(w_flu));
    const auto pv = static_cast<float>(p.position_sigma * p.position_sigma);
    const auto av = static_cast<float>(p.attitude_sigma * p.attitude_sigma);
    m.position_variance({pv, pv, pv});
    m.orientation_variance({av, av, av});
    m.velocity_variance({0.01f, 0.01f, 0.01f});
    m.quality(100);
    odometry_pub_.publish(m);
  }
  for (const auto& s : out.imu) {
    px4m::SensorCombined_ m;
    m.timestamp(px4_us(epoch_ + s.stamp));
    m.gyro_rad(frd(s.gyro));
    m.accelerometer_m_s2(frd(s.accel));
    m.gyro_integral_dt(static_cast<uint32_t>(1e6 / sim_.scenario().sensors.imu.rate_hz));
    m.accelerometer_integral_dt(m.gyro_integral_dt());
    imu_pub_.publish(m);
  }
  if (options_.esc_status) {
    for (const auto& r : out.rotor_speeds) {
      px4m::EscStatus_ m;
      m.timestamp(px4_us(epoch_ + r.stamp));
      m.counter(esc_counter_++);
      m.esc_count(4);
      m.esc_connectiontype(5);  // DShot
      m.esc_online_flags(0x0f);
      m.esc_armed_flags(armed_ ? 0x0f : 0);
      for (int i = 0; i < 4; ++i) {
        m.esc()[i].timestamp(m.timestamp());
        m.esc()[i].esc_rpm(static_cast<int32_t>(std::lround(r.speeds[i] * 60.0 / (2.0 * M_PI))));
        m.esc()[i].actuator_function(static_cast<uint8_t>(101 + i));  // Motor1..4
      }
      esc_pub_.publish(m);
    }
  }
  for (const auto& c : out.depth) depth_pub_.publish(sim::to_point_cloud_msg(c, epoch_, seq_depth_++));
  for (const auto& s : out.ground_truth) truth_pub_.publish(sim::to_ground_truth_msg(s, epoch_, seq_truth_++));
  for (const auto& e : out.events) {
    event_pub_.publish(sim::to_sim_event_msg(e, epoch_, seq_event_++));
    spdlog::info("sim event {}: {}", sim::to_string(e.kind), e.description);
  }
}

}  // namespace gust::px4::testing
