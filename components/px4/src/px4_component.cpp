#include "gust/px4/px4_component.hpp"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "gust/core/validate.hpp"

namespace gust::px4 {

namespace {

msg::OffboardState to_msg_state(OffboardState s) {
  return static_cast<msg::OffboardState>(static_cast<int>(s));  // same order (flight_controller.idl)
}

void require(const std::string& problem, const std::string& section) {
  if (!problem.empty()) throw std::invalid_argument(section + problem);
}

}  // namespace

Px4ComponentConfig Px4ComponentConfig::load(const ConfigNode& root) {
  Px4ComponentConfig c;
  c.px4_namespace = root.get<std::string>("px4_namespace", c.px4_namespace, [](const std::string& ns) {
    for (char ch : ns)
      if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_'))
        return std::string("must hold only letters, digits and '_' (PX4's UXRCE_DDS_NS)");
    return std::string();
  });
  c.accepted_source = root.get<std::string>("accepted_source", c.accepted_source);
  c.pose_rate_hz = root.get<double>("pose_rate_hz", c.pose_rate_hz, in_range(0.1, 1000.0));
  c.status_rate_hz = root.get<double>("status_rate_hz", c.status_rate_hz, in_range(0.1, 50.0));

  const ConfigNode off = root.child("offboard");
  const std::string engage = off.get<std::string>("engage", "auto", one_of({"auto", "manual"}));
  c.offboard.engage = engage == "auto" ? Engage::kAuto : Engage::kManual;
  c.offboard.px4_timeout_s = off.get<double>("px4_timeout_s", c.offboard.px4_timeout_s, in_range(0.05, 60.0));
  c.offboard.setpoint_timeout_s =
      off.get<double>("setpoint_timeout_s", c.offboard.setpoint_timeout_s, in_range(0.02, 10.0));
  c.offboard.stream_before_switch_s =
      off.get<double>("stream_before_switch_s", c.offboard.stream_before_switch_s, in_range(0.0, 60.0));
  c.offboard.command_retry_s = off.get<double>("command_retry_s", c.offboard.command_retry_s, in_range(0.05, 60.0));
  c.offboard.heartbeat_rate_hz =
      off.get<double>("heartbeat_rate_hz", c.offboard.heartbeat_rate_hz, in_range(2.0, 100.0));

  const ConfigNode clk = root.child("clock");
  c.clock.max_jump_s = clk.get<double>("max_jump_s", c.clock.max_jump_s, in_range(0.001, 60.0));
  c.clock.relearn_after = clk.get<int>("relearn_after", c.clock.relearn_after, in_range(1, 1000));
  c.clock.drift_ppm = clk.get<double>("drift_ppm", c.clock.drift_ppm, in_range(0.0, 1e4));

  const ConfigNode cv = root.child("convert");
  c.convert.default_position_sigma =
      cv.get<double>("default_position_sigma", c.convert.default_position_sigma, positive());
  c.convert.default_attitude_sigma =
      cv.get<double>("default_attitude_sigma", c.convert.default_attitude_sigma, positive());
  std::vector<double> def(c.convert.esc_of_rotor.begin(), c.convert.esc_of_rotor.end());
  const std::vector<double> map = cv.get<std::vector<double>>("esc_of_rotor", def);
  c.convert.esc_of_rotor.clear();
  for (double e : map) {
    if (e != std::floor(e)) cv.fail("esc_of_rotor", validate::num(e) + " must be an ESC index (an integer)");
    c.convert.esc_of_rotor.push_back(static_cast<int>(e));
  }
  c.convert.max_rotor_speed = cv.get<double>("max_rotor_speed", c.convert.max_rotor_speed, positive());
  if (const std::string e = c.convert.validate(); !e.empty()) cv.fail("esc_of_rotor", e);

  const ConfigNode tg = root.child("target");
  c.target.target_system = static_cast<uint8_t>(tg.get<int>("system", c.target.target_system, in_range(0, 255)));
  c.target.target_component =
      static_cast<uint8_t>(tg.get<int>("component", c.target.target_component, in_range(0, 255)));
  return c;
}

Px4Component::Px4Component(Bus& bus, const Px4ComponentConfig& config)
    : bus_(bus),
      config_(config),
      topics_(px4_topic_names(config.px4_namespace)),
      machine_(config.offboard),
      clock_(config.clock) {
  require(config.offboard.validate(), "offboard.");
  require(config.clock.validate(), "clock.");
  require(config.convert.validate(), "convert.");
  if (!(config.pose_rate_hz > 0)) throw std::invalid_argument("pose_rate_hz: must be > 0");

  pose_pub_ = bus_.advertise<msg::PoseMeasurement>("pose_measurement");
  imu_pub_ = bus_.advertise<msg::Imu>("imu");
  rotor_pub_ = bus_.advertise<msg::RotorSpeeds>("rotor_speeds");
  status_pub_ = bus_.advertise<msg::OffboardStatus>("offboard_status");
  px4_setpoint_pub_ = bus_.advertise<px4m::TrajectorySetpoint_>(topics_.trajectory_setpoint);
  heartbeat_pub_ = bus_.advertise<px4m::OffboardControlMode_>(topics_.offboard_control_mode);
  command_pub_ = bus_.advertise<px4m::VehicleCommand_>(topics_.vehicle_command);

  bus_.subscribe<px4m::VehicleOdometry_>(topics_.vehicle_odometry,
                                         [this](const px4m::VehicleOdometry_& m) { on_odometry(m); });
  bus_.subscribe<px4m::SensorCombined_>(topics_.sensor_combined,
                                        [this](const px4m::SensorCombined_& m) { on_sensor_combined(m); });
  bus_.subscribe<px4m::EscStatus_>(topics_.esc_status, [this](const px4m::EscStatus_& m) { on_esc_status(m); });
  bus_.subscribe<px4m::VehicleStatus_>(topics_.vehicle_status,
                                       [this](const px4m::VehicleStatus_& m) { on_vehicle_status(m); });
  bus_.subscribe<px4m::VehicleCommandAck_>(topics_.vehicle_command_ack,
                                           [this](const px4m::VehicleCommandAck_& m) { on_command_ack(m); });
  bus_.subscribe<msg::TrajectorySetpoint>("trajectory_setpoint",
                                          [this](const msg::TrajectorySetpoint& m) { on_setpoint(m); });
  bus_.timer(from_hz(config.offboard.heartbeat_rate_hz), [this] { on_timer(); });
  publish_status(bus_.now());
}

void Px4Component::reject(const char* stream, const std::string& why, uint64_t* counter, TimeNs now) {
  ++*counter;
  if (warn_limiter_.allow(now)) spdlog::warn("px4: dropped a {} sample: {} ({} dropped so far)", stream, why, *counter);
}

void Px4Component::on_odometry(const px4m::VehicleOdometry_& m) {
  const TimeNs now = bus_.now();
  ++counters_.odometry_in;
  if (const std::string e = check_odometry(m, config_.convert); !e.empty())
    return reject("vehicle_odometry", e, &counters_.odometry_rejected, now);
  std::string why;
  const auto t = clock_.observe(m.timestamp(), now, &why);
  const auto ts = t ? clock_.to_gust(m.timestamp_sample()) : std::nullopt;
  if (!t || !ts || std::llabs(*ts - now) > from_sec(config_.clock.max_jump_s))
    return reject("vehicle_odometry",
                  t ? "timestamp_sample " + std::to_string(m.timestamp_sample()) + " us is off PX4's clock"
                    : "timestamp: " + why,
                  &counters_.odometry_rejected, now);
  // Decimated on the sample stamps (a burst of late deliveries is not thinned by arrival).
  if (pose_out_once_ && *ts - last_pose_out_ < from_hz(config_.pose_rate_hz) * 9 / 10) return;
  pose_out_once_ = true;
  last_pose_out_ = *ts;
  pose_pub_.publish(to_pose_measurement(m, *ts, seq_pose_++, config_.convert));
  ++counters_.poses_out;
}

void Px4Component::on_sensor_combined(const px4m::SensorCombined_& m) {
  const TimeNs now = bus_.now();
  ++counters_.imu_in;
  if (const std::string e = check_sensor_combined(m, config_.convert); !e.empty())
    return reject("sensor_combined", e, &counters_.imu_rejected, now);
  std::string why;
  const auto t = clock_.observe(m.timestamp(), now, &why);
  if (!t) return reject("sensor_combined", "timestamp: " + why, &counters_.imu_rejected, now);
  imu_pub_.publish(to_imu(m, *t, seq_imu_++));
}

void Px4Component::on_esc_status(const px4m::EscStatus_& m) {
  const TimeNs now = bus_.now();
  ++counters_.esc_in;
  if (const std::string e = check_esc_status(m, config_.convert); !e.empty())
    return reject("esc_status", e, &counters_.esc_rejected, now);
  std::string why;
  const auto t = clock_.observe(m.timestamp(), now, &why);
  if (!t) return reject("esc_status", "timestamp: " + why, &counters_.esc_rejected, now);
  rotor_pub_.publish(to_rotor_speeds(m, *t, seq_rotor_++, config_.convert));
}

void Px4Component::on_vehicle_status(const px4m::VehicleStatus_& m) {
  const TimeNs now = bus_.now();
  ++counters_.status_in;
  machine_.on_vehicle_status(m.nav_state(), m.arming_state() == kArmingStateArmed, now);
  run_machine(now);
}

void Px4Component::on_command_ack(const px4m::VehicleCommandAck_& m) {
  const TimeNs now = bus_.now();
  ++counters_.acks_in;
  machine_.on_command_ack(m.command(), m.result(), now);
  if (m.result() != kResultAccepted && m.result() != kResultInProgress && warn_limiter_.allow(now))
    spdlog::warn("px4: PX4 refused command {} (result {})", m.command(), m.result());
}

void Px4Component::on_setpoint(const msg::TrajectorySetpoint& m) {
  const TimeNs now = bus_.now();
  ++counters_.setpoints_in;
  if (m.source_id() != config_.accepted_source)
    return reject("trajectory_setpoint", "source_id '" + m.source_id() + "' is not '" + config_.accepted_source + "'",
                  &counters_.setpoints_rejected, now);
  if (const std::string e = check_setpoint(m); !e.empty())
    return reject("trajectory_setpoint", e, &counters_.setpoints_rejected, now);
  machine_.on_setpoint(now);
  run_machine(now);
  if (!machine_.heartbeat()) return;
  px4_setpoint_pub_.publish(to_px4_setpoint(m, clock_.to_px4_us(now)));
  ++counters_.setpoints_out;
}

void Px4Component::on_timer() { run_machine(bus_.now()); }

void Px4Component::run_machine(TimeNs now) {
  const auto cmd = machine_.update(now);
  const auto transitions = machine_.take_transitions();
  for (const auto& t : transitions)
    spdlog::info("px4: {} -> {}: {}", to_string(t.from), to_string(t.to), t.reason);
  if (machine_.heartbeat_due(now)) {
    heartbeat_pub_.publish(make_heartbeat(clock_.to_px4_us(now)));
    ++counters_.heartbeats_out;
  }
  if (cmd) {
    command_pub_.publish(make_vehicle_command(*cmd, clock_.to_px4_us(now), config_.target));
    ++counters_.commands_out;
  }
  if (!transitions.empty() || now - last_status_out_ >= from_hz(config_.status_rate_hz)) publish_status(now);
}

void Px4Component::publish_status(TimeNs now) {
  last_status_out_ = now;
  msg::OffboardStatus s;
  s.header(msgs::make_header(now, seq_status_++, ""));
  s.state(to_msg_state(machine_.state()));
  s.previous(to_msg_state(machine_.previous()));
  s.reason(machine_.reason());
  s.px4_nav_state(machine_.nav_state());
  s.px4_armed(machine_.armed());
  s.heartbeat(machine_.heartbeat());
  s.px4_clock_offset_ns(clock_.offset());
  s.odometry_in(counters_.odometry_in);
  s.odometry_rejected(counters_.odometry_rejected);
  s.imu_in(counters_.imu_in);
  s.imu_rejected(counters_.imu_rejected);
  s.esc_in(counters_.esc_in);
  s.esc_rejected(counters_.esc_rejected);
  s.setpoints_out(counters_.setpoints_out);
  s.setpoints_rejected(counters_.setpoints_rejected);
  s.commands_sent(machine_.commands_sent());
  s.commands_rejected_by_px4(machine_.commands_rejected());
  status_pub_.publish(s);
}

}  // namespace gust::px4
