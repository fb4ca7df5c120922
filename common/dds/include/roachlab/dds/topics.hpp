// Every roachlab topic: its name, its type and the QoS role (profile) it uses. This header is the
// one place topic names live; docs/topics.md explains each one.
#pragma once

#include <array>
#include <string_view>

#include "roach.h"
#include "roachPubSubTypes.h"

namespace roachlab::dds {

// Maps a generated IDL type to its fastddsgen TopicDataType.
template <class T>
struct PubSubTypeOf;

#define ROACHLAB_DDS_PUBSUB(Type)         \
  template <>                             \
  struct PubSubTypeOf<roach::Type> {      \
    using type = roach::Type##PubSubType; \
  }
ROACHLAB_DDS_PUBSUB(MotorCommand);
ROACHLAB_DDS_PUBSUB(RobotTelemetry);
ROACHLAB_DDS_PUBSUB(RigidBodyPose);
ROACHLAB_DDS_PUBSUB(CameraImage);
ROACHLAB_DDS_PUBSUB(TerrainFeatures);
ROACHLAB_DDS_PUBSUB(PathSpec);
ROACHLAB_DDS_PUBSUB(PlannerStatus);
ROACHLAB_DDS_PUBSUB(ServiceStatus);
ROACHLAB_DDS_PUBSUB(SimGroundTruth);
ROACHLAB_DDS_PUBSUB(SimControl);
#undef ROACHLAB_DDS_PUBSUB

// A topic: name on the wire, IDL type, and the QoS role whose <role>.writer / <role>.reader
// profiles the endpoints load from the QoS XML file.
template <class T>
struct Topic {
  using Type = T;
  std::string_view name;
  std::string_view role;
};

namespace topics {
inline constexpr Topic<roach::MotorCommand> kMotorCommand{"roach/motor_command", "control_command"};
inline constexpr Topic<roach::RobotTelemetry> kRobotTelemetry{"roach/robot_telemetry",
                                                              "sensor_telemetry"};
inline constexpr Topic<roach::RigidBodyPose> kRigidBodyPose{"roach/rigid_body_pose", "sensor_pose"};
inline constexpr Topic<roach::CameraImage> kCameraImage{"roach/camera_image", "camera_image"};
inline constexpr Topic<roach::TerrainFeatures> kTerrainFeatures{"roach/terrain_features",
                                                                "terrain_features"};
inline constexpr Topic<roach::PathSpec> kPathSpec{"roach/path_spec", "latched_config"};
inline constexpr Topic<roach::PlannerStatus> kPlannerStatus{"roach/planner_status",
                                                            "planner_status"};
inline constexpr Topic<roach::ServiceStatus> kServiceStatus{"roach/service_status",
                                                            "service_status"};
inline constexpr Topic<roach::SimGroundTruth> kSimGroundTruth{"roach/sim/ground_truth",
                                                              "sensor_pose"};
inline constexpr Topic<roach::SimControl> kSimControl{"roach/sim/control", "sim_control"};
}  // namespace topics

// Every topic, for tools that list or echo them (`roachlab topics`, the monitor).
struct TopicInfo {
  std::string_view name;
  std::string_view type;  // registered DDS type name
  std::string_view role;
};
inline constexpr std::array<TopicInfo, 10> kAllTopics{{
    {topics::kMotorCommand.name, "roach::MotorCommand", topics::kMotorCommand.role},
    {topics::kRobotTelemetry.name, "roach::RobotTelemetry", topics::kRobotTelemetry.role},
    {topics::kRigidBodyPose.name, "roach::RigidBodyPose", topics::kRigidBodyPose.role},
    {topics::kCameraImage.name, "roach::CameraImage", topics::kCameraImage.role},
    {topics::kTerrainFeatures.name, "roach::TerrainFeatures", topics::kTerrainFeatures.role},
    {topics::kPathSpec.name, "roach::PathSpec", topics::kPathSpec.role},
    {topics::kPlannerStatus.name, "roach::PlannerStatus", topics::kPlannerStatus.role},
    {topics::kServiceStatus.name, "roach::ServiceStatus", topics::kServiceStatus.role},
    {topics::kSimGroundTruth.name, "roach::SimGroundTruth", topics::kSimGroundTruth.role},
    {topics::kSimControl.name, "roach::SimControl", topics::kSimControl.role},
}};

// Every QoS role the XML file must define (a .writer and a .reader profile each).
inline constexpr std::array<std::string_view, 9> kQosRoles{
    "control_command", "sensor_pose",    "sensor_telemetry", "camera_image", "terrain_features",
    "latched_config",  "planner_status", "service_status",   "sim_control"};

// Participant profiles: participant.<transport>.
inline constexpr std::array<std::string_view, 4> kTransports{"default", "udp", "loopback", "shm"};

}  // namespace roachlab::dds
