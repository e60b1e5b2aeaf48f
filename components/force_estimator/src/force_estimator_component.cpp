#include "gust/force_estimator/force_estimator_component.hpp"

#include <stdexcept>
#include <string>

namespace gust::force_estimator {

namespace {

// The first counter that moved between two snapshots, as a reason.
const char* drop_reason(const DropCounters& a, const DropCounters& b) {
  if (b.imu_nonfinite != a.imu_nonfinite) return "non-finite value";
  if (b.imu_out_of_order != a.imu_out_of_order) return "stamp older than the previous sample";
  if (b.imu_duplicate != a.imu_duplicate) return "duplicate stamp";
  if (b.rotor_invalid != a.rotor_invalid) return "non-finite or negative speed";
  if (b.rotor_out_of_order != a.rotor_out_of_order) return "stamp older than the previous sample";
  if (b.rotor_duplicate != a.rotor_duplicate) return "duplicate stamp";
  if (b.pose_invalid != a.pose_invalid) return "non-finite position or bad quaternion";
  if (b.pose_out_of_order != a.pose_out_of_order) return "stamp older than the previous pose";
  if (b.pose_duplicate != a.pose_duplicate) return "duplicate stamp";
  if (b.pose_late != a.pose_late) return "older than the newest keyframe";
  if (b.pose_too_close != a.pose_too_close) return "within min_keyframe_interval_s of the newest keyframe";
  return nullptr;
}

}  // namespace

const char* to_string(msg::EstimateStatus s) {
  switch (s) {
    case msg::ESTIMATE_INITIALIZING:
      return "INITIALIZING";
    case msg::ESTIMATE_OK:
      return "OK";
    case msg::ESTIMATE_DEGRADED:
      return "DEGRADED";
    case msg::ESTIMATE_INVALID:
      return "INVALID";
  }
  return "INVALID";
}

msg::EstimateStatus to_msg(EstimateStatus s) {
  switch (s) {
    case EstimateStatus::kInitializing:
      return msg::ESTIMATE_INITIALIZING;
    case EstimateStatus::kOk:
      return msg::ESTIMATE_OK;
    case EstimateStatus::kDegraded:
      return msg::ESTIMATE_DEGRADED;
    case EstimateStatus::kInvalid:
      return msg::ESTIMATE_INVALID;
  }
  return msg::ESTIMATE_INVALID;
}

ForceEstimatorComponentConfig ForceEstimatorComponentConfig::load(const ConfigNode& root) {
  ForceEstimatorComponentConfig c;
  c.estimator = EstimatorConfig::load(root.child("estimator"));
  c.statistics = ForceStatisticsOptions::load(root.child("statistics"));
  c.odometry_decimation = root.get<int>("odometry_decimation", c.odometry_decimation, in_range(1, 100));
  const std::string source =
      root.get<std::string>("thrust_source", "rotor_speeds", one_of({"rotor_speeds", "commanded_setpoint"}));
  c.thrust_source = source == "rotor_speeds" ? ForceEstimatorComponentConfig::ThrustSource::kRotorSpeeds
                                             : ForceEstimatorComponentConfig::ThrustSource::kCommandedSetpoint;
  c.commanded_thrust_lead_s =
      root.get<double>("commanded_thrust_lead_s", c.commanded_thrust_lead_s, in_range(0.0, 1.0));
  return c;
}

ForceEstimatorComponent::ForceEstimatorComponent(Bus& bus, const ForceEstimatorComponentConfig& config)
    : bus_(bus), config_(config), estimator_(config.estimator), statistics_(config.statistics) {
  if (config_.odometry_decimation < 1 || config_.odometry_decimation > 100)
    throw std::invalid_argument("odometry_decimation: " + std::to_string(config_.odometry_decimation) +
                                " must be in [1, 100]");
  force_pub_ = bus_.advertise<msg::ExternalForce>("external_force");
  odom_pub_ = bus_.advertise<msg::Odometry>("odometry");
  bus_.subscribe<msg::Imu>("imu", [this](const msg::Imu& m) { on_imu(m); });
  if (config_.thrust_source == ForceEstimatorComponentConfig::ThrustSource::kRotorSpeeds)
    bus_.subscribe<msg::RotorSpeeds>("rotor_speeds", [this](const msg::RotorSpeeds& m) { on_rotor_speeds(m); });
  else
    bus_.subscribe<msg::TrajectorySetpoint>("trajectory_setpoint",
                                            [this](const msg::TrajectorySetpoint& m) { on_setpoint(m); });
  bus_.subscribe<msg::PoseMeasurement>("pose_measurement",
                                       [this](const msg::PoseMeasurement& m) { on_pose(m); });
}

void ForceEstimatorComponent::on_imu(const msg::Imu& m) {
  ImuMeasurement s;
  s.stamp = m.header().stamp_ns();
  s.accel = msgs::to_eigen(m.linear_acceleration());
  s.gyro = msgs::to_eigen(m.angular_velocity());
  const DropCounters before = estimator_.drops();
  estimator_.add_imu(s);
  if (estimator_.drops().total() != before.total()) {
    report_drop("imu", before, s.stamp);
    return;
  }
  process();
  if (++odom_skip_ >= config_.odometry_decimation) {
    odom_skip_ = 0;
    publish_odometry();
  }
}

void ForceEstimatorComponent::on_setpoint(const msg::TrajectorySetpoint& m) {
  if (!m.attitude_valid()) return;  // a stop / hold setpoint carries no thrust
  const TimeNs stamp = m.header().stamp_ns() + from_sec(config_.commanded_thrust_lead_s);
  const DropCounters before = estimator_.drops();
  estimator_.add_commanded_thrust(stamp, m.thrust());
  if (estimator_.drops().total() != before.total()) report_drop("trajectory_setpoint thrust", before, stamp);
}

void ForceEstimatorComponent::on_rotor_speeds(const msg::RotorSpeeds& m) {
  if (m.speeds().size() != 4) {
    ++rejects_.rotor_speeds_wrong_size;
    warn_drop("rotor_speeds", std::to_string(m.speeds().size()) + " entries, expected 4", m.header().stamp_ns());
    return;
  }
  RotorSpeedMeasurement s;
  s.stamp = m.header().stamp_ns();
  s.speeds = Eigen::Vector4d(m.speeds()[0], m.speeds()[1], m.speeds()[2], m.speeds()[3]);
  const DropCounters before = estimator_.drops();
  estimator_.add_rotor_speeds(s);
  if (estimator_.drops().total() != before.total()) report_drop("rotor_speeds", before, s.stamp);
}

void ForceEstimatorComponent::on_pose(const msg::PoseMeasurement& m) {
  PoseMeasurement s;
  s.stamp = m.header().stamp_ns();
  s.position = msgs::to_eigen(m.position());
  // Not normalised here: the estimator rejects a far-from-unit quaternion as corrupt.
  s.orientation = msgs::to_eigen(m.orientation());
  s.position_sigma = m.position_sigma();
  s.attitude_sigma = m.attitude_sigma();
  const DropCounters before = estimator_.drops();
  estimator_.add_pose(s);
  if (estimator_.drops().total() != before.total()) {
    report_drop("pose_measurement", before, s.stamp);
    return;
  }
  // A late pose whose interval the IMU already covers becomes a keyframe now.
  process();
}

void ForceEstimatorComponent::process() {
  estimates_.clear();
  summaries_.clear();
  const DropCounters before = estimator_.drops();
  if (estimator_.process(&estimates_, &summaries_) == 0) return;
  // Poses can be dropped while keyframes are scheduled (late, too close).
  if (estimator_.drops().total() != before.total()) report_drop("pose_measurement", before, bus_.now());
  for (size_t i = 0; i < estimates_.size(); ++i) publish_force(estimates_[i], summaries_[i]);
}

void ForceEstimatorComponent::publish_force(const ForceEstimate& e, const SolveSummary& s) {
  if (s.hit_time_cap) ++time_capped_;
  if ((s.reset || !s.usable) && solve_limiter_.allow(bus_.now()))
    spdlog::warn("force_estimator: keyframe {}: {}", e.stamp, s.to_string());
  if (e.status != last_status_) {
    const auto level = e.status == EstimateStatus::kOk ? spdlog::level::info : spdlog::level::warn;
    spdlog::log(level, "force_estimator: status {} -> {} at keyframe {}", force_estimator::to_string(last_status_),
                force_estimator::to_string(e.status), e.stamp);
    last_status_ = e.status;
  }
  msg::ExternalForce m;
  m.header(msgs::make_header(e.stamp, seq_force_++, "world"));
  m.force(msgs::to_msg(e.force));
  m.sigma(msgs::to_msg(e.force_sigma));
  m.accel_bias(msgs::to_msg(e.accel_bias));
  m.status(to_msg(e.status));
  m.valid(e.valid);
  m.window_size(static_cast<uint32_t>(e.window_size));
  m.solve_ms(e.solve_ms);
  const uint32_t steps_before = statistics_.output().step_count;
  const ForceStatisticsOutput& st = statistics_.update(e.stamp, e.force, e.force_sigma, e.valid);
  if (st.step_count != steps_before)
    spdlog::info("force_estimator: force step at keyframe {}: nominal now ({:.2f}, {:.2f}, {:.2f}) m/s^2", e.stamp,
                 st.nominal.x(), st.nominal.y(), st.nominal.z());
  m.nominal_force(msgs::to_msg(st.nominal));
  m.residual_bound(msgs::to_msg(st.residual_bound));
  m.nominal_valid(st.valid);
  m.step_count(st.step_count);
  m.last_step_ns(st.last_step);
  force_pub_.publish(m);
  ++published_forces_;
  if (e.valid) ++valid_forces_;
}

void ForceEstimatorComponent::publish_odometry() {
  OdometryEstimate o;
  if (!estimator_.odometry(&o)) return;
  if (odom_published_ && o.stamp <= last_odom_stamp_) return;
  msg::Odometry m;
  m.header(msgs::make_header(o.stamp, seq_odom_++, "world"));
  m.position(msgs::to_msg(o.position));
  m.velocity(msgs::to_msg(o.velocity));
  m.orientation(msgs::to_msg(o.orientation));
  m.angular_velocity(msgs::to_msg(o.angular_velocity));
  m.position_sigma(msgs::to_msg(o.position_sigma));
  m.velocity_sigma(msgs::to_msg(o.velocity_sigma));
  m.status(to_msg(o.status));
  odom_pub_.publish(m);
  odom_published_ = true;
  last_odom_stamp_ = o.stamp;
  ++published_odometry_;
}

void ForceEstimatorComponent::report_drop(const char* stream, const DropCounters& before, TimeNs stamp) {
  const char* reason = drop_reason(before, estimator_.drops());
  warn_drop(stream, reason ? reason : "rejected", stamp);
}

void ForceEstimatorComponent::warn_drop(const char* stream, const std::string& reason, TimeNs stamp) {
  if (!drop_limiter_.allow(bus_.now())) return;
  spdlog::warn("force_estimator: dropped {} (stamp {}): {} ({} dropped so far, {} warnings suppressed)", stream,
               stamp, reason, dropped_total(), drop_limiter_.suppressed());
}

}  // namespace gust::force_estimator
