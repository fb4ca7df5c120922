// Every QoS role in the XML file loads with the policies docs/topics.md promises; unknown roles,
// unknown transports and missing files are clear errors.
#include <gtest/gtest.h>

#include <string>

#include "roachlab/dds/participant.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
using roachlab::dds::DdsError;
using roachlab::dds::Participant;
using roachlab::dds::ParticipantSettings;

ParticipantSettings config(const std::string& transport = "loopback") {
  ParticipantSettings cfg;
  cfg.service = "qos_test";
  cfg.host = "test";
  cfg.domain_id = 70;
  cfg.qos_file = ROACHLAB_QOS_FILE_PATH;
  cfg.transport = transport;
  return cfg;
}

double ms(const eprosima::fastrtps::Duration_t& d) {
  if (d == eprosima::fastrtps::c_TimeInfinite)
    return -1.0;
  return d.seconds * 1e3 + d.nanosec * 1e-6;
}

struct Expected {
  const char* role;
  fdds::ReliabilityQosPolicyKind reliability;
  fdds::DurabilityQosPolicyKind durability;
  int depth;
  double deadline_ms;  // -1: infinite
  double lifespan_ms;  // -1: infinite
  fdds::LivelinessQosPolicyKind liveliness;
  double lease_ms;  // -1: infinite
};

class QosProfiles : public ::testing::TestWithParam<Expected> {};

TEST_P(QosProfiles, WriterAndReaderMatchDocumentedPolicies) {
  Participant participant(config());
  const Expected& e = GetParam();
  const fdds::DataWriterQos w = participant.writer_qos(e.role);
  const fdds::DataReaderQos r = participant.reader_qos(e.role);
  EXPECT_EQ(w.reliability().kind, e.reliability);
  EXPECT_EQ(r.reliability().kind, e.reliability);
  EXPECT_EQ(w.durability().kind, e.durability);
  EXPECT_EQ(r.durability().kind, e.durability);
  EXPECT_EQ(w.history().kind, fdds::KEEP_LAST_HISTORY_QOS);
  EXPECT_EQ(w.history().depth, e.depth);
  EXPECT_EQ(r.history().depth, e.depth);
  EXPECT_DOUBLE_EQ(ms(w.deadline().period), e.deadline_ms);
  EXPECT_DOUBLE_EQ(ms(r.deadline().period), e.deadline_ms);
  EXPECT_DOUBLE_EQ(ms(w.lifespan().duration), e.lifespan_ms);
  EXPECT_EQ(w.liveliness().kind, e.liveliness);
  EXPECT_DOUBLE_EQ(ms(w.liveliness().lease_duration), e.lease_ms);
  // A reader of a role must be compatible with the writer of the same role.
  if (e.deadline_ms > 0) {
    EXPECT_GE(ms(r.deadline().period), ms(w.deadline().period));
  }
  // Images are large: their history grows with the real image size, it does not preallocate.
  if (std::string(e.role) == "camera_image") {
    EXPECT_EQ(w.endpoint().history_memory_policy,
              eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
    EXPECT_EQ(r.endpoint().history_memory_policy,
              eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE);
  }
}

constexpr auto RE = fdds::RELIABLE_RELIABILITY_QOS;
constexpr auto BE = fdds::BEST_EFFORT_RELIABILITY_QOS;
constexpr auto VOL = fdds::VOLATILE_DURABILITY_QOS;
constexpr auto TL = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
constexpr auto AUTO = fdds::AUTOMATIC_LIVELINESS_QOS;
constexpr auto TOPIC = fdds::MANUAL_BY_TOPIC_LIVELINESS_QOS;

INSTANTIATE_TEST_SUITE_P(
    AllRoles, QosProfiles,
    ::testing::Values(Expected{"control_command", RE, VOL, 1, 120, 200, TOPIC, 300},
                      Expected{"sensor_pose", BE, VOL, 1, 50, -1, AUTO, -1},
                      Expected{"sensor_telemetry", BE, VOL, 1, 200, -1, AUTO, -1},
                      Expected{"camera_image", BE, VOL, 1, 200, -1, AUTO, -1},
                      Expected{"terrain_features", RE, VOL, 1, 300, -1, AUTO, -1},
                      Expected{"latched_config", RE, TL, 1, -1, -1, AUTO, -1},
                      Expected{"planner_status", BE, VOL, 1, 250, -1, AUTO, -1},
                      Expected{"service_status", RE, TL, 1, 2500, -1, AUTO, -1},
                      Expected{"sim_control", RE, VOL, 4, -1, -1, AUTO, -1}),
    [](const auto& param_info) { return std::string(param_info.param.role); });

TEST(QosProfilesAll, EveryDeclaredRoleExistsInTheFile) {
  Participant participant(config());
  for (auto role : roachlab::dds::kQosRoles) {
    EXPECT_NO_THROW(participant.writer_qos(role)) << role;
    EXPECT_NO_THROW(participant.reader_qos(role)) << role;
  }
}

TEST(QosProfilesAll, EveryTransportProfileCreatesAParticipant) {
  for (auto transport : roachlab::dds::kTransports) {
    if (transport == "default" || transport == "udp")
      continue;  // would use real interfaces
    EXPECT_NO_THROW(Participant p(config(std::string(transport)))) << transport;
  }
}

TEST(QosProfilesAll, UnknownRoleIsAClearError) {
  Participant participant(config());
  try {
    participant.writer_qos("no_such_role");
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_role"), std::string::npos) << e.what();
  }
  EXPECT_THROW(participant.reader_qos("no_such_role"), DdsError);
  EXPECT_THROW(participant.create_writer(roachlab::dds::topics::kMotorCommand, "bogus"), DdsError);
}

TEST(QosProfilesAll, UnknownTransportIsAClearError) {
  try {
    Participant p(config("carrier_pigeon"));
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("carrier_pigeon"), std::string::npos) << e.what();
  }
}

TEST(QosProfilesAll, MissingQosFileAndBadDomainAreClearErrors) {
  ParticipantSettings cfg = config();
  cfg.qos_file = "/nonexistent/roachlab_qos.xml";
  try {
    Participant p(cfg);
    FAIL() << "expected DdsError";
  } catch (const DdsError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/roachlab_qos.xml"), std::string::npos);
  }
  cfg = config();
  cfg.domain_id = 300;
  EXPECT_THROW(Participant p(cfg), DdsError);
}

}  // namespace
