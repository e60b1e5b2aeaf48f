#include "gust/sim/sim_component.hpp"

#include <cmath>

#include "gust/sim/sim_messages.hpp"

namespace gust::sim {

namespace {

SetpointCandidate to_candidate(const msg::TrajectorySetpoint& m) {
  SetpointCandidate c;
  c.source_id = m.source_id();
  c.stamp = m.header().stamp_ns();
  c.position = msgs::to_eigen(m.position());
  c.velocity = msgs::to_eigen(m.velocity());
  c.acceleration = msgs::to_eigen(m.acceleration());
  c.yaw = m.yaw();
  c.yaw_rate = m.yaw_rate();
  c.attitude_valid = m.attitude_valid();
  c.attitude = msgs::to_eigen(m.attitude());
  c.body_rates = msgs::to_eigen(m.body_rates());
  c.thrust = m.thrust();
  return c;
}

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
    case SimEvent::Kind::kTracking:
      return msg::SIM_TRACKING;
    case SimEvent::Kind::kFailsafeHold:
      return msg::SIM_FAILSAFE_HOLD;
    case SimEvent::Kind::kFailsafeLand:
      return msg::SIM_FAILSAFE_LAND;
  }
  return msg::SIM_INFO;
}

}  // namespace

SimComponentConfig SimComponentConfig::load(const ConfigNode& root) {
  SimComponentConfig c;
  c.step_rate_hz = root.get<double>("step_rate_hz", c.step_rate_hz, in_range(50.0, 2000.0));
  c.setpoint_guard = SetpointGuardConfig::load(root.child("setpoint_guard"));
  return c;
}

SimComponent::SimComponent(Bus& bus, const Scenario& scenario, const SimComponentConfig& config,
                           std::function<void(const Summary&)> on_finished)
    : bus_(bus),
      sim_(scenario),
      epoch_(bus.now()),
      on_finished_(std::move(on_finished)),
      guard_(config.setpoint_guard, resolve_geofence(config.setpoint_guard, scenario.world.bounds_min,
                                                     scenario.world.bounds_max, scenario.world.ground)) {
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
  const TimeNs now = bus_.now();
  apply(guard_.update(now));  // a timeout that is due counts before this sample
  const GroundTruthSample& truth = sim_.truth();
  const SetpointVerdict v = guard_.check(to_candidate(m), now, VehicleState{truth.position, truth.velocity});
  if (!v.accepted) {
    if (warn_limiter_.allow(now))
      spdlog::warn("sim: dropped a trajectory_setpoint: {} ({}); {} dropped so far", to_string(*v.reason), v.detail,
                   guard_.rejected_total());
    return;
  }
  Setpoint sp;
  sp.stamp = m.header().stamp_ns() - epoch_;
  sp.position = msgs::to_eigen(m.position());
  sp.velocity = msgs::to_eigen(m.velocity());
  sp.acceleration = msgs::to_eigen(m.acceleration());
  sp.yaw = m.yaw();
  sp.yaw_rate = m.yaw_rate();
  sim_.set_setpoint(sp, now - epoch_, v.transition ? v.transition->reason : std::string());
  if (v.transition)
    spdlog::info("sim: setpoints {} -> {}: {}", to_string(v.transition->from), to_string(v.transition->to),
                 v.transition->reason);
}

void SimComponent::apply(const std::vector<FailsafeTransition>& transitions) {
  for (const auto& t : transitions) {
    if (t.to == FailsafeState::kHold) sim_.command_hold(t.at - epoch_, t.reason);
    if (t.to == FailsafeState::kLand) sim_.command_land(t.at - epoch_, t.reason);
    spdlog::warn("sim: setpoints {} -> {}: {}", to_string(t.from), to_string(t.to), t.reason);
  }
}

void SimComponent::on_step() {
  if (finished_reported_) return;
  apply(guard_.update(bus_.now()));
  sim_.advance_to(bus_.now() - epoch_);
  // The step that ends the run may end up to one physics step past now: release what it
  // stamped (TIMEOUT / FINISHED among it) now, as nothing will be stepped after it.
  if (sim_.finished()) sim_.advance_to(sim_.time());
  if (sim_.landed()) guard_.touched_down(bus_.now());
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
  for (const auto& c : out.depth) depth_pub_.publish(to_point_cloud_msg(c, epoch_, seq_depth_++));
  for (const auto& s : out.ground_truth) truth_pub_.publish(to_ground_truth_msg(s, epoch_, seq_truth_++));
  for (const auto& e : out.events) {
    event_pub_.publish(to_sim_event_msg(e, epoch_, seq_event_++));
    spdlog::info("sim event {}: {}", to_string(e.kind), e.description);
  }
}

msg::PointCloud to_point_cloud_msg(const DepthCloud& c, TimeNs epoch, uint32_t seq) {
  msg::PointCloud m;
  m.header(msgs::make_header(epoch + c.stamp, seq, "sensor"));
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
  return m;
}

msg::GroundTruth to_ground_truth_msg(const GroundTruthSample& s, TimeNs epoch, uint32_t seq) {
  msg::GroundTruth m;
  m.header(msgs::make_header(epoch + s.stamp, seq, "world"));
  m.position(msgs::to_msg(s.position));
  m.velocity(msgs::to_msg(s.velocity));
  m.orientation(msgs::to_msg(s.orientation));
  m.angular_velocity(msgs::to_msg(s.angular_velocity));
  m.acceleration(msgs::to_msg(s.acceleration));
  m.external_force(msgs::to_msg(s.external_force));
  m.commanded_acceleration(msgs::to_msg(s.commanded_acceleration));
  m.clearance(s.clearance);
  return m;
}

msg::SimEvent to_sim_event_msg(const SimEvent& e, TimeNs epoch, uint32_t seq) {
  msg::SimEvent m;
  m.header(msgs::make_header(epoch + e.stamp, seq, "world"));
  m.kind(to_msg_kind(e.kind));
  m.description(e.description);
  m.position(msgs::to_msg(e.position));
  m.goal_index(e.goal_index < 0 ? 0u : static_cast<uint32_t>(e.goal_index));
  m.summary_json(e.summary_json);
  return m;
}

}  // namespace gust::sim
