// Every roachlab topic: its name, its type and the QoS role (profile) it uses. This header is the
// one place topic names live; docs/topics.md explains each one.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

#include "roach.h"
#include "roachPubSubTypes.h"

namespace roachlab::dds {

// The one list of topics: X(constant, IDL type, name on the wire, QoS role). Everything below
// (the typed constants, the type map, kAllTopics, kQosRoles) is generated from it, and
// docs/topics.md is checked against `roachlab topics --markdown`, which prints kAllTopics. A new
// topic is one line here (plus its role's profiles in the QoS file, which a test requires). Each
// IDL type carries one topic (PubSubTypeOf is keyed by type).
#define ROACHLAB_DDS_TOPICS(X)                                                       \
  X(kMotorCommand, MotorCommand, "roach/motor_command", "control_command")           \
  X(kRobotTelemetry, RobotTelemetry, "roach/robot_telemetry", "sensor_telemetry")    \
  X(kRigidBodyPose, RigidBodyPose, "roach/rigid_body_pose", "sensor_pose")           \
  X(kCameraImage, CameraImage, "roach/camera_image", "camera_image")                 \
  X(kTerrainFeatures, TerrainFeatures, "roach/terrain_features", "terrain_features") \
  X(kPathSpec, PathSpec, "roach/path_spec", "latched_config")                        \
  X(kPlannerStatus, PlannerStatus, "roach/planner_status", "planner_status")         \
  X(kServiceStatus, ServiceStatus, "roach/service_status", "service_status")         \
  X(kSimGroundTruth, SimGroundTruth, "roach/sim/ground_truth", "sensor_pose")        \
  X(kSimControl, SimControl, "roach/sim/control", "sim_control")                     \
  X(kPlannerPath, PlannerPath, "roach/planner/path", "latched_config")

// Maps a generated IDL type to its fastddsgen TopicDataType.
template <class T>
struct PubSubTypeOf;

#define ROACHLAB_DDS_PUBSUB(constant, Type, name, role) \
  template <>                                           \
  struct PubSubTypeOf<roach::Type> {                    \
    using type = roach::Type##PubSubType;               \
  };
ROACHLAB_DDS_TOPICS(ROACHLAB_DDS_PUBSUB)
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
#define ROACHLAB_DDS_TOPIC(constant, Type, name, role) \
  inline constexpr Topic<roach::Type> constant{name, role};
ROACHLAB_DDS_TOPICS(ROACHLAB_DDS_TOPIC)
#undef ROACHLAB_DDS_TOPIC
}  // namespace topics

// Every topic, for tools that list or echo them (`roachlab topics`, the monitor).
struct TopicInfo {
  std::string_view name;
  std::string_view type;  // registered DDS type name
  std::string_view role;
};
#define ROACHLAB_DDS_COUNT(constant, Type, name, role) +1
inline constexpr std::size_t kTopicCount = 0 ROACHLAB_DDS_TOPICS(ROACHLAB_DDS_COUNT);
#undef ROACHLAB_DDS_COUNT
#define ROACHLAB_DDS_INFO(constant, Type, name, role) {name, "roach::" #Type, role},
inline constexpr std::array<TopicInfo, kTopicCount> kAllTopics{
    {ROACHLAB_DDS_TOPICS(ROACHLAB_DDS_INFO)}};
#undef ROACHLAB_DDS_INFO

// The topic called `name` in kAllTopics, or nullptr.
constexpr const TopicInfo* find_topic(std::string_view name) {
  for (const auto& t : kAllTopics)
    if (t.name == name)
      return &t;
  return nullptr;
}

namespace detail {
constexpr bool role_seen_before(std::size_t i) {
  for (std::size_t j = 0; j < i; ++j)
    if (kAllTopics[j].role == kAllTopics[i].role)
      return true;
  return false;
}
constexpr std::size_t distinct_role_count() {
  std::size_t n = 0;
  for (std::size_t i = 0; i < kAllTopics.size(); ++i)
    n += role_seen_before(i) ? 0 : 1;
  return n;
}
template <std::size_t N>
constexpr std::array<std::string_view, N> distinct_roles() {
  std::array<std::string_view, N> out{};
  std::size_t n = 0;
  for (std::size_t i = 0; i < kAllTopics.size(); ++i)
    if (!role_seen_before(i))
      out[n++] = kAllTopics[i].role;
  return out;
}
}  // namespace detail

// Every QoS role the XML file must define (a .writer and a .reader profile each): the topics'
// roles, each once, in the order of the list.
inline constexpr auto kQosRoles = detail::distinct_roles<detail::distinct_role_count()>();

// Participant profiles: participant.<transport>.
inline constexpr std::array<std::string_view, 4> kTransports{"default", "udp", "loopback", "shm"};

}  // namespace roachlab::dds
