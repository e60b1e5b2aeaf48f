#include "gust/sim/sim_component.hpp"

#include <cmath>

namespace gust::sim {

namespace {

bool finite(const msg::Vector3& v) { return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z()); }

msg::SimEventKind to_msg_kind(SimEvent::Kind k) {
  switch (k) {
    case SimEvent::Kind::kStarted:
      return msg::SIM_STARTED;
    case SimEvent::Kind::kCollision:
      return msg::SIM_COLLISION;
    case SimEvent::Kind::kGoalReached:
      return msg::SIM_GOAL_REACHED;
    case SimEvent::Kind::kTimeout:
      return msg::SIM_TIMEOUT;
    case SimEvent::Kind::kFinished:
      return msg::SIM_FINISHED;
    case SimEvent::Kind::kInfo:
      return msg::SIM_INFO;
  }
  return msg::SIM_INFO;
}

}  // namespace

SimComponentConfig SimComponentConfig::load(const ConfigNode& root) {
  SimComponentConfig c;
  c.step_rate_hz = root.get<double>("step_rate_hz", c.step_rate_hz, in_range(50.0, 2000.0));
  return c;
}

SimComponent::SimComponent(Bus& bus, const Scenario& scenario, const SimComponentConfig& config,
                           std::function<void(const Summary&)> on_finished)
    : bus_(bus), sim_(scenario), epoch_(bus.now()), on_finished_(std::move(on_finished)) {
  imu_pub_ = bus_.advertise<msg::Imu>("imu");
  rotor_pub_ = bus_.advertise<msg::RotorSpeeds>("rotor_speeds");
  pose_pub_ = bus_.advertise<msg::PoseMeasurement>("pose_measurement");
  depth_pub_ = bus_.advertise<msg::PointCloud>("depth_points");
  truth_pub_ = bus_.advertise<msg::GroundTruth>("ground_truth");
  event_pub_ = bus_.advertise<msg::SimEvent>("sim_events");
  bus_.subscribe<msg::TrajectorySetpoint>("trajectory_setpoint",
                                          [this](const msg::TrajectorySetpoint& sp) { on_setpoint(sp); });
  bus_.timer(from_hz(config.step_rate_hz), [this] { on_step(); });
}

void SimComponent::on_setpoint(const msg::TrajectorySetpoint& m) {
  if (!finite(m.position()) || !finite(m.velocity()) || !finite(m.acceleration()) || !std::isfinite(m.yaw()) ||
      !std::isfinite(m.yaw_rate())) {
    ++rejected_setpoints_;
    if (warn_limiter_.allow(bus_.now()))
      spdlog::warn("sim: dropped a trajectory_setpoint with non-finite fields ({} so far)", rejected_setpoints_);
    return;
  }
  Setpoint sp;
  sp.stamp = m.header().stamp_ns() - epoch_;
  sp.position = msgs::to_eigen(m.position());
  sp.velocity = msgs::to_eigen(m.velocity());
  sp.acceleration = msgs::to_eigen(m.acceleration());
  sp.yaw = m.yaw();
  sp.yaw_rate = m.yaw_rate();
  sim_.set_setpoint(sp, bus_.now() - epoch_);
}

void SimComponent::on_step() {
  if (finished_reported_) return;
  sim_.advance_to(bus_.now() - epoch_);
  // The step that ends the run may end up to one physics step past now: release what it
  // stamped (TIMEOUT / FINISHED among it) now, as nothing will be stepped after it.
  if (sim_.finished()) sim_.advance_to(sim_.time());
  publish(sim_.take_outputs());
  if (sim_.finished() && !finished_reported_) {
    finished_reported_ = true;
    if (on_finished_) on_finished_(sim_.summary());
  }
}

void SimComponent::end_run(const std::string& reason) {
  if (finished_reported_) return;
  sim_.end_run(reason);
  publish(sim_.take_outputs());
  finished_reported_ = true;
}

void SimComponent::publish(const SimOutputs& out) {
  for (const auto& s : out.imu) {
    msg::Imu m;
    m.header(msgs::make_header(epoch_ + s.stamp, seq_imu_++, "body"));
    m.linear_acceleration(msgs::to_msg(s.accel));
    m.angular_velocity(msgs::to_msg(s.gyro));
    imu_pub_.publish(m);
  }
  for (const auto& s : out.rotor_speeds) {
    msg::RotorSpeeds m;
    m.header(msgs::make_header(epoch_ + s.stamp, seq_rotor_++, "body"));
    m.speeds().assign(s.speeds.data(), s.speeds.data() + 4);
    rotor_pub_.publish(m);
  }
  for (const auto& s : out.poses) {
    msg::PoseMeasurement m;
    m.header(msgs::make_header(epoch_ + s.stamp, seq_pose_++, "world"));
    m.position(msgs::to_msg(s.position));
    m.orientation(msgs::to_msg(s.orientation));
    m.position_sigma(s.position_sigma);
    m.attitude_sigma(s.attitude_sigma);
    pose_pub_.publish(m);
  }
  for (const auto& c : out.depth) {
    msg::PointCloud m;
    m.header(msgs::make_header(epoch_ + c.stamp, seq_depth_++, "sensor"));
    m.sensor_position(msgs::to_msg(c.sensor_position));
    m.sensor_orientation(msgs::to_msg(c.sensor_orientation));
    m.width(0);  // returns only: unorganised
    m.height(0);
    auto& pts = m.points();
    pts.resize(3 * c.points.size());
    for (size_t i = 0; i < c.points.size(); ++i) {
      pts[3 * i] = c.points[i].x();
      pts[3 * i + 1] = c.points[i].y();
      pts[3 * i + 2] = c.points[i].z();
    }
    depth_pub_.publish(m);
  }
  for (const auto& s : out.ground_truth) {
    msg::GroundTruth m;
    m.header(msgs::make_header(epoch_ + s.stamp, seq_truth_++, "world"));
    m.position(msgs::to_msg(s.position));
    m.velocity(msgs::to_msg(s.velocity));
    m.orientation(msgs::to_msg(s.orientation));
    m.angular_velocity(msgs::to_msg(s.angular_velocity));
    m.acceleration(msgs::to_msg(s.acceleration));
    m.external_force(msgs::to_msg(s.external_force));
    m.commanded_acceleration(msgs::to_msg(s.commanded_acceleration));
    m.clearance(s.clearance);
    truth_pub_.publish(m);
  }
  for (const auto& e : out.events) {
    msg::SimEvent m;
    m.header(msgs::make_header(epoch_ + e.stamp, seq_event_++, "world"));
    m.kind(to_msg_kind(e.kind));
    m.description(e.description);
    m.position(msgs::to_msg(e.position));
    m.goal_index(e.goal_index < 0 ? 0u : static_cast<uint32_t>(e.goal_index));
    m.summary_json(e.summary_json);
    event_pub_.publish(m);
    spdlog::info("sim event {}: {}", to_string(e.kind), e.description);
  }
}

}  // namespace gust::sim
