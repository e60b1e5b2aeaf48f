#include "gust/msgs/messages.hpp"

#include "commonPubSubTypes.h"
#include "controlPubSubTypes.h"
#include "estimationPubSubTypes.h"
#include "flight_controllerPubSubTypes.h"
#include "gust/msgs/message_type.hpp"
#include "mapPubSubTypes.h"
#include "planningPubSubTypes.h"
#include "sensorsPubSubTypes.h"
#include "simPubSubTypes.h"

namespace gust {

namespace {

// Default delivery class per type (ARCHITECTURE.md): sensor streams best effort;
// goals, paths, corridors, maps and status latched; setpoints and reports reliable.
template <class T>
constexpr QosClass default_qos() {
  if constexpr (std::is_same_v<T, msg::Goal> || std::is_same_v<T, msg::ReferencePath> ||
                std::is_same_v<T, msg::Corridor> || std::is_same_v<T, msg::OccupancyMap> ||
                std::is_same_v<T, msg::PlannerStatus> || std::is_same_v<T, msg::SimEvent> ||
                std::is_same_v<T, msg::OffboardStatus>) {
    return QosClass::kLatched;
  } else if constexpr (std::is_same_v<T, msg::TrajectorySetpoint> || std::is_same_v<T, msg::NmpcStatus> ||
                       std::is_same_v<T, msg::ExternalForce>) {
    return QosClass::kCommand;
  } else {
    return QosClass::kSensor;
  }
}

// Setpoints have one commanding writer at a time (ARCHITECTURE.md): exclusive ownership,
// and a writer silent for 200 ms (20 periods at 100 Hz) loses it to the next strongest.
template <class T>
constexpr Ownership default_ownership() {
  return std::is_same_v<T, msg::TrajectorySetpoint> ? Ownership::kExclusive : Ownership::kShared;
}
template <class T>
constexpr TimeNs default_ownership_deadline() {
  return std::is_same_v<T, msg::TrajectorySetpoint> ? 200 * kNsPerMs : 0;
}

}  // namespace

#define GUST_DEFINE_MESSAGE_TYPE(T)                                                                   \
  template <>                                                                                         \
  const MessageType& message_type<msg::T>() {                                                         \
    static const MessageType type = msgs::make_message_type<msg::T, msg::T##PubSubType>(             \
        default_qos<msg::T>(), default_ownership<msg::T>(), default_ownership_deadline<msg::T>()); \
    return type;                                                                                      \
  }
GUST_MESSAGE_TYPES(GUST_DEFINE_MESSAGE_TYPE)
#undef GUST_DEFINE_MESSAGE_TYPE

namespace msgs {

const std::vector<TopicInfo>& topic_catalog() {
  static const std::vector<TopicInfo> catalog{
      {"imu", &message_type<msg::Imu>(), "body specific force and rate, 400 Hz (sim / driver)"},
      {"rotor_speeds", &message_type<msg::RotorSpeeds>(), "rotor speeds rad/s, 100 Hz (sim / driver)"},
      {"pose_measurement", &message_type<msg::PoseMeasurement>(), "pose with sigma, 20 Hz (sim / VO)"},
      {"depth_points", &message_type<msg::PointCloud>(), "depth points + sensor pose, 15 Hz (sim / camera)"},
      {"odometry", &message_type<msg::Odometry>(), "fused state, IMU rate (force_estimator)"},
      {"external_force", &message_type<msg::ExternalForce>(), "mass-normalised world force, 20 Hz (force_estimator)"},
      {"occupancy_map", &message_type<msg::OccupancyMap>(), "local OctoMap window, 5-10 Hz (mapping)"},
      {"goal", &message_type<msg::Goal>(), "navigation goal, on demand (user / mission)"},
      {"reference_path", &message_type<msg::ReferencePath>(), "time-stamped reference, on replan (frontend)"},
      {"corridor", &message_type<msg::Corridor>(), "safe flight corridor polytopes (corridor)"},
      {"trajectory_setpoint", &message_type<msg::TrajectorySetpoint>(), "tracking setpoint, 100 Hz (nmpc)"},
      {"nmpc_prediction", &message_type<msg::NmpcPrediction>(), "horizon with safe ellipsoids, 20 Hz (nmpc)"},
      {"nmpc_status", &message_type<msg::NmpcStatus>(), "solver health, 20 Hz (nmpc)"},
      {"planner_status", &message_type<msg::PlannerStatus>(), "planner FSM state, on change (frontend)"},
      {"ground_truth", &message_type<msg::GroundTruth>(), "truth for evaluation only, 100 Hz (sim)"},
      {"sim_events", &message_type<msg::SimEvent>(), "collision / goal / timeout events (sim)"},
      {"offboard_status", &message_type<msg::OffboardStatus>(), "PX4 offboard handshake state, on change + 2 Hz (px4)"},
  };
  return catalog;
}

const MessageType* find_message_type(const std::string& name) {
#define GUST_MATCH_TYPE(T) \
  if (name == message_type<msg::T>().name) return &message_type<msg::T>();
  GUST_MESSAGE_TYPES(GUST_MATCH_TYPE)
#undef GUST_MATCH_TYPE
  return nullptr;
}

const TopicInfo* find_topic(const std::string& topic) {
  for (const auto& t : topic_catalog())
    if (topic == t.topic) return &t;
  return nullptr;
}

}  // namespace msgs
}  // namespace gust
