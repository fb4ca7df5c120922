// The DDS Security documents written from the topic table (issue 18): who may write what, and
// that every topic has a rule. Fast DDS's acceptance of them is tested in
// tests/integration/security_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/security.hpp"
#include "roachlab/dds/topics.hpp"

namespace rdds = roachlab::dds;
namespace fs = std::filesystem;

namespace {
bool has(const std::vector<std::string_view>& v, std::string_view x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}
std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto p = text.find(what); p != std::string::npos; p = text.find(what, p + 1))
    ++n;
  return n;
}
}  // namespace

TEST(SecurityRoles, EachSensitiveTopicHasExactlyOneWritingRole) {
  std::map<std::string_view, std::vector<std::string_view>> writers;
  for (const auto& r : rdds::security_roles())
    for (const auto t : r.publish)
      writers[t].push_back(r.name);
  using namespace rdds::topics;
  EXPECT_EQ(writers[kMotorCommand.name], std::vector<std::string_view>{"planner"});
  EXPECT_EQ(writers[kRobotTelemetry.name], std::vector<std::string_view>{"radio_gateway"});
  EXPECT_EQ(writers[kRigidBodyPose.name], std::vector<std::string_view>{"mocap"});
  EXPECT_EQ(writers[kTerrainFeatures.name], std::vector<std::string_view>{"vision_features"});
  EXPECT_TRUE(rdds::security_role("monitor").publish.empty());
  EXPECT_TRUE(has(rdds::security_role("monitor").subscribe, "*"));
  // Every name a role lists is a topic of the table (or the wildcard).
  for (const auto& r : rdds::security_roles()) {
    for (const auto* list : {&r.publish, &r.subscribe}) {
      for (const auto t : *list) {
        const bool known = t == "*" || std::any_of(rdds::kAllTopics.begin(), rdds::kAllTopics.end(),
                                                   [&](const auto& i) { return i.name == t; });
        EXPECT_TRUE(known) << r.name << " lists " << t;
      }
    }
  }
  EXPECT_THROW(rdds::security_role("root"), std::invalid_argument);
}

TEST(SecurityDocs, GovernanceRefusesStrangersAndHasARuleForEveryTopic) {
  const std::string g = rdds::governance_xml({95, 95});
  EXPECT_NE(g.find("<id>95</id>"), std::string::npos);
  EXPECT_NE(g.find("<allow_unauthenticated_participants>false<"), std::string::npos);
  EXPECT_NE(g.find("<enable_join_access_control>true<"), std::string::npos);
  EXPECT_NE(g.find("<discovery_protection_kind>ENCRYPT<"), std::string::npos);
  for (const auto& t : rdds::kAllTopics) {
    EXPECT_EQ(count(g, "<topic_expression>" + std::string(t.name) + "<"), 1u) << t.name;
  }
  EXPECT_EQ(count(g, "<topic_rule>"), rdds::kAllTopics.size() + 1);  // + the catch-all "*"
  EXPECT_EQ(count(g, "<enable_write_access_control>true<"), rdds::kAllTopics.size() + 1);
  EXPECT_EQ(count(g, "<enable_write_access_control>false<"), 0u);
  using namespace rdds::topics;
  EXPECT_EQ(rdds::topic_protection(kMotorCommand.name), rdds::Protection::kEncrypt);
  EXPECT_EQ(rdds::topic_protection(kRigidBodyPose.name), rdds::Protection::kEncrypt);
  EXPECT_EQ(rdds::topic_protection(kServiceStatus.name), rdds::Protection::kEncrypt);
  EXPECT_EQ(rdds::topic_protection(kCameraImage.name), rdds::Protection::kSign);
  for (const char* kind : {"metadata", "data", "discovery", "liveliness"}) {
    EXPECT_EQ(g.find(std::string("<") + kind + "_protection_kind>NONE"), std::string::npos)
        << kind << " goes unprotected";
  }
  EXPECT_THROW(rdds::governance_xml({10, 5}), std::invalid_argument);
  EXPECT_THROW(rdds::governance_xml({0, 233}), std::invalid_argument);
}

TEST(SecurityDocs, PermissionsGrantTheRoleAndDenyTheRest) {
  const std::string p =
      rdds::permissions_xml("CN=planner@lab&1,O=roachlab", rdds::security_role("planner"), {0, 232},
                            "2026-01-01T00:00:00", "2027-01-01T00:00:00");
  EXPECT_NE(p.find("<subject_name>CN=planner@lab&amp;1,O=roachlab</subject_name>"),
            std::string::npos);
  EXPECT_NE(p.find("<id_range><min>0</min><max>232</max></id_range>"), std::string::npos);
  EXPECT_NE(p.find("<topic>roach/motor_command</topic>"), std::string::npos);
  EXPECT_NE(p.find("<default>DENY</default>"), std::string::npos);
  EXPECT_LT(p.find("<publish>"), p.find("<subscribe>"));
  const std::string m = rdds::permissions_xml("CN=m,O=r", rdds::security_role("monitor"), {7, 7},
                                              "2026-01-01T00:00:00", "2027-01-01T00:00:00");
  EXPECT_EQ(m.find("<publish>"), std::string::npos);
  EXPECT_NE(m.find("<topic>*</topic>"), std::string::npos);
  EXPECT_THROW(rdds::permissions_xml("", rdds::security_role("monitor"), {7, 7}, "a", "b"),
               std::invalid_argument);
}

TEST(SecurityBundle, MissingFilesAreNamed) {
  const fs::path d = fs::temp_directory_path() / ("roachlab_bundle_" + std::to_string(::getpid()));
  fs::remove_all(d);
  EXPECT_THROW(rdds::security_bundle(d.string()), rdds::DdsError);
  fs::create_directories(d);
  for (const char* f : {"identity_ca.pem", "cert.pem", "permissions_ca.pem", "governance.p7s"})
    std::ofstream(d / f) << "x";
  try {
    rdds::security_bundle(d.string());
    ADD_FAILURE() << "a bundle without key.pem and permissions.p7s was accepted";
  } catch (const rdds::DdsError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("key.pem"), std::string::npos) << what;
    EXPECT_NE(what.find("permissions.p7s"), std::string::npos) << what;
    EXPECT_EQ(what.find("cert.pem"), std::string::npos) << what;
  }
  std::ofstream(d / "key.pem") << "x";
  std::ofstream(d / "permissions.p7s") << "x";
  EXPECT_EQ(rdds::security_bundle(d.string()).private_key, (d / "key.pem").string());  // absolute
  fs::remove_all(d);
}
