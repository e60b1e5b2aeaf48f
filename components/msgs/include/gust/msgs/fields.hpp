// The generated IDL types and their field lists (no Eigen here: fastddsgen's
// TypeObject headers, which tests include beside this, clash with Eigen).
#pragma once

#include "common.h"
#include "control.h"
#include "estimation.h"
#include "flight_controller.h"
#include "gust/msgs/reflect.hpp"
#include "map.h"
#include "planning.h"
#include "sensors.h"
#include "sim.h"

// Every IDL struct, for code that must cover them all.
#define GUST_MESSAGE_TYPES(X)                                                          \
  X(Header) X(Vector3) X(Quaternion) X(Imu) X(RotorSpeeds) X(PoseMeasurement)           \
  X(PointCloud) X(Odometry) X(ExternalForce) X(OccupancyMap) X(Goal) X(PathSample)      \
  X(ReferencePath) X(Halfspace) X(Polytope) X(Corridor) X(PlannerStatus)                \
  X(TrajectorySetpoint) X(NmpcStage) X(NmpcPrediction) X(NmpcStatus) X(GroundTruth)     \
  X(SimEvent) X(OffboardStatus)

namespace gust::msgs {

// Field lists: every IDL field, in IDL order.
GUST_REFLECT(msg::Header, GUST_FIELD(stamp_ns), GUST_FIELD(seq), GUST_FIELD(frame_id));
GUST_REFLECT(msg::Vector3, GUST_FIELD(x), GUST_FIELD(y), GUST_FIELD(z));
GUST_REFLECT(msg::Quaternion, GUST_FIELD(w), GUST_FIELD(x), GUST_FIELD(y), GUST_FIELD(z));
GUST_REFLECT(msg::Imu, GUST_FIELD(header), GUST_FIELD(linear_acceleration), GUST_FIELD(angular_velocity));
GUST_REFLECT(msg::RotorSpeeds, GUST_FIELD(header), GUST_FIELD(speeds));
GUST_REFLECT(msg::PoseMeasurement, GUST_FIELD(header), GUST_FIELD(position), GUST_FIELD(orientation),
             GUST_FIELD(position_sigma), GUST_FIELD(attitude_sigma));
GUST_REFLECT(msg::PointCloud, GUST_FIELD(header), GUST_FIELD(sensor_position), GUST_FIELD(sensor_orientation),
             GUST_FIELD(width), GUST_FIELD(height), GUST_FIELD(points));
GUST_REFLECT(msg::Odometry, GUST_FIELD(header), GUST_FIELD(position), GUST_FIELD(velocity),
             GUST_FIELD(orientation), GUST_FIELD(angular_velocity), GUST_FIELD(position_sigma),
             GUST_FIELD(velocity_sigma), GUST_FIELD(status));
GUST_REFLECT(msg::ExternalForce, GUST_FIELD(header), GUST_FIELD(force), GUST_FIELD(sigma),
             GUST_FIELD(accel_bias), GUST_FIELD(status), GUST_FIELD(valid), GUST_FIELD(window_size),
             GUST_FIELD(solve_ms), GUST_FIELD(nominal_force), GUST_FIELD(residual_bound),
             GUST_FIELD(nominal_valid), GUST_FIELD(step_count), GUST_FIELD(last_step_ns));
GUST_REFLECT(msg::OccupancyMap, GUST_FIELD(header), GUST_FIELD(revision), GUST_FIELD(resolution),
             GUST_FIELD(min_bound), GUST_FIELD(max_bound), GUST_FIELD(center), GUST_FIELD(octomap_binary));
GUST_REFLECT(msg::Goal, GUST_FIELD(header), GUST_FIELD(id), GUST_FIELD(x), GUST_FIELD(y), GUST_FIELD(z),
             GUST_FIELD(yaw), GUST_FIELD(use_yaw), GUST_FIELD(tolerance));
GUST_REFLECT(msg::PathSample, GUST_FIELD(t_ns), GUST_FIELD(position), GUST_FIELD(velocity),
             GUST_FIELD(acceleration), GUST_FIELD(yaw));
GUST_REFLECT(msg::ReferencePath, GUST_FIELD(header), GUST_FIELD(path_id), GUST_FIELD(goal_id),
             GUST_FIELD(reaches_goal), GUST_FIELD(dt), GUST_FIELD(nominal_force), GUST_FIELD(samples));
GUST_REFLECT(msg::Halfspace, GUST_FIELD(normal), GUST_FIELD(offset));
GUST_REFLECT(msg::Polytope, GUST_FIELD(halfspaces), GUST_FIELD(seed_start), GUST_FIELD(seed_end));
GUST_REFLECT(msg::Corridor, GUST_FIELD(header), GUST_FIELD(path_id), GUST_FIELD(revision),
             GUST_FIELD(polytopes), GUST_FIELD(sample_polytope));
GUST_REFLECT(msg::PlannerStatus, GUST_FIELD(header), GUST_FIELD(state), GUST_FIELD(previous),
             GUST_FIELD(reason), GUST_FIELD(goal_id), GUST_FIELD(path_id), GUST_FIELD(replans),
             GUST_FIELD(search_ms));
GUST_REFLECT(msg::TrajectorySetpoint, GUST_FIELD(header), GUST_FIELD(position), GUST_FIELD(velocity),
             GUST_FIELD(acceleration), GUST_FIELD(yaw), GUST_FIELD(yaw_rate), GUST_FIELD(attitude),
             GUST_FIELD(body_rates), GUST_FIELD(thrust), GUST_FIELD(attitude_valid), GUST_FIELD(source_id));
GUST_REFLECT(msg::NmpcStage, GUST_FIELD(t_ns), GUST_FIELD(position), GUST_FIELD(velocity), GUST_FIELD(euler),
             GUST_FIELD(euler_rate_cmd), GUST_FIELD(thrust_cmd), GUST_FIELD(safe_ellipsoid),
             GUST_FIELD(polytope));
GUST_REFLECT(msg::NmpcPrediction, GUST_FIELD(header), GUST_FIELD(path_id), GUST_FIELD(corridor_revision),
             GUST_FIELD(dt), GUST_FIELD(stages));
GUST_REFLECT(msg::NmpcStatus, GUST_FIELD(header), GUST_FIELD(health), GUST_FIELD(path_id),
             GUST_FIELD(solve_ms), GUST_FIELD(cycle_ms), GUST_FIELD(qp_iterations), GUST_FIELD(sqp_iterations),
             GUST_FIELD(kkt_residual), GUST_FIELD(max_violation), GUST_FIELD(tracking_error),
             GUST_FIELD(consecutive_failures), GUST_FIELD(replan_request), GUST_FIELD(reason),
             GUST_FIELD(constraint_source), GUST_FIELD(braking), GUST_FIELD(disturbance_bound), GUST_FIELD(corridor_fallbacks),
             GUST_FIELD(brake_events), GUST_FIELD(rejected_corridors), GUST_FIELD(refused_forces),
             GUST_FIELD(min_tube_share), GUST_FIELD(reduced_tube_cycles));
GUST_REFLECT(msg::GroundTruth, GUST_FIELD(header), GUST_FIELD(position), GUST_FIELD(velocity),
             GUST_FIELD(orientation), GUST_FIELD(angular_velocity), GUST_FIELD(acceleration),
             GUST_FIELD(external_force), GUST_FIELD(commanded_acceleration), GUST_FIELD(clearance));
GUST_REFLECT(msg::SimEvent, GUST_FIELD(header), GUST_FIELD(kind), GUST_FIELD(description),
             GUST_FIELD(position), GUST_FIELD(goal_index), GUST_FIELD(summary_json));

GUST_REFLECT(msg::OffboardStatus, GUST_FIELD(header), GUST_FIELD(state), GUST_FIELD(previous), GUST_FIELD(reason),
             GUST_FIELD(px4_nav_state), GUST_FIELD(px4_armed), GUST_FIELD(heartbeat), GUST_FIELD(px4_clock_offset_ns),
             GUST_FIELD(odometry_in), GUST_FIELD(odometry_rejected), GUST_FIELD(imu_in), GUST_FIELD(imu_rejected),
             GUST_FIELD(esc_in), GUST_FIELD(esc_rejected), GUST_FIELD(setpoints_out), GUST_FIELD(setpoints_rejected),
             GUST_FIELD(commands_sent), GUST_FIELD(commands_rejected_by_px4));

template <>
struct EnumNames<msg::EstimateStatus> {
  static constexpr std::array<const char*, 4> names{"ESTIMATE_INITIALIZING", "ESTIMATE_OK",
                                                    "ESTIMATE_DEGRADED", "ESTIMATE_INVALID"};
};
template <>
struct EnumNames<msg::PlannerState> {
  static constexpr std::array<const char*, 6> names{"PLANNER_WAIT_GOAL", "PLANNER_PLAN", "PLANNER_EXECUTE",
                                                    "PLANNER_REPLAN",    "PLANNER_HOLD", "PLANNER_DONE"};
};
template <>
struct EnumNames<msg::NmpcHealth> {
  static constexpr std::array<const char*, 4> names{"NMPC_IDLE", "NMPC_OK", "NMPC_DEGRADED", "NMPC_FAILED"};
};
template <>
struct EnumNames<msg::NmpcConstraintSource> {
  static constexpr std::array<const char*, 3> names{"CONSTRAINT_CORRIDOR", "CONSTRAINT_PREVIOUS_CORRIDOR",
                                                    "CONSTRAINT_NONE"};
};
template <>
struct EnumNames<msg::SimEventKind> {
  static constexpr std::array<const char*, 9> names{"SIM_STARTED",      "SIM_COLLISION",     "SIM_GOAL_REACHED",
                                                    "SIM_TIMEOUT",      "SIM_FINISHED",      "SIM_INFO",
                                                    "SIM_TRACKING",     "SIM_FAILSAFE_HOLD", "SIM_FAILSAFE_LAND"};
};
template <>
struct EnumNames<msg::OffboardState> {
  static constexpr std::array<const char*, 8> names{
      "OFFBOARD_WAITING_FOR_PX4",     "OFFBOARD_WAITING_FOR_SETPOINTS", "OFFBOARD_STREAMING_HEARTBEAT",
      "OFFBOARD_REQUESTING_OFFBOARD", "OFFBOARD_ARMING",                "OFFBOARD_ACTIVE",
      "OFFBOARD_PX4_HOLD",            "OFFBOARD_GUST_FAILED"};
};

}  // namespace gust::msgs
