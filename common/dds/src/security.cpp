#include "roachlab/dds/security.hpp"

#include <unistd.h>

#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/topics.hpp"

namespace roachlab::dds {

SecurityBundle security_bundle(const std::string& dir) {
  namespace fs = std::filesystem;
  SecurityBundle b;
  b.dir = dir;
  if (!fs::is_directory(dir)) {
    throw DdsError("security bundle " + dir +
                   " is not a folder (make one with deploy/security issue)");
  }
  // Absolute paths: Fast DDS takes them as file:// URIs.
  const auto file = [&](const char* name) {
    return (fs::absolute(fs::path(dir)) / name).lexically_normal().string();
  };
  b.identity_ca = file("identity_ca.pem");
  b.certificate = file("cert.pem");
  b.private_key = file("key.pem");
  b.permissions_ca = file("permissions_ca.pem");
  b.governance = file("governance.p7s");
  b.permissions = file("permissions.p7s");
  std::string missing;
  for (const std::string* f : {&b.identity_ca, &b.certificate, &b.private_key, &b.permissions_ca,
                               &b.governance, &b.permissions}) {
    if (!fs::is_regular_file(*f) || ::access(f->c_str(), R_OK) != 0)
      missing += (missing.empty() ? "" : ", ") + fs::path(*f).filename().string();
  }
  if (!missing.empty()) {
    throw DdsError("security bundle " + dir + " lacks readable " + missing +
                   " (deploy/security issue writes all six)");
  }
  return b;
}

Protection topic_protection(std::string_view topic) {
  if (topic == topics::kCameraImage.name || topic == topics::kSimGroundTruth.name ||
      topic == topics::kSimControl.name) {
    return Protection::kSign;
  }
  return Protection::kEncrypt;
}

std::string_view protection_name(Protection p) {
  return p == Protection::kEncrypt ? "ENCRYPT" : "SIGN";
}

const std::vector<SecurityRole>& security_roles() {
  using namespace topics;
  static const std::vector<SecurityRole> roles{
      {"planner",
       "the MPC planner (and `roachlab drive`): the only writers of motor commands",
       {kMotorCommand.name, kPlannerStatus.name, kPlannerPath.name, kServiceStatus.name},
       {kRigidBodyPose.name, kRobotTelemetry.name, kTerrainFeatures.name, kPathSpec.name,
        kServiceStatus.name}},
      {"radio_gateway",
       "the radio gateway: reads motor commands, the only writer of telemetry",
       {kRobotTelemetry.name, kServiceStatus.name},
       {kMotorCommand.name}},
      {"mocap",
       "the mocap service: the only writer of poses",
       {kRigidBodyPose.name, kServiceStatus.name},
       {}},
      {"vision_features",
       "the vision-feature service: camera images in, terrain features out",
       {kTerrainFeatures.name, kServiceStatus.name},
       {kCameraImage.name}},
      {"sim",
       "the simulator twin: its camera, ground truth and control topics",
       {kCameraImage.name, kSimGroundTruth.name, kServiceStatus.name},
       {kSimControl.name}},
      {"monitor",
       "the monitor and recorder (roachlab status, monitor, echo, record): read only",
       {},
       {"*"}},
      {"operator",
       "a person's tools: publishes paths and simulator control, reads everything",
       {kPathSpec.name, kSimControl.name},
       {"*"}},
  };
  return roles;
}

const SecurityRole& security_role(std::string_view name) {
  std::string known;
  for (const auto& r : security_roles()) {
    if (r.name == name)
      return r;
    known += (known.empty() ? "" : ", ") + std::string(r.name);
  }
  throw std::invalid_argument("unknown security role '" + std::string(name) + "' (roles: " + known +
                              ")");
}

namespace {

void check_domains(DomainRange d) {
  if (d.first < 0 || d.last > 232 || d.first > d.last) {
    throw std::invalid_argument("domain range " + std::to_string(d.first) + "-" +
                                std::to_string(d.last) + " is not within 0-232");
  }
}

std::string domains_xml(DomainRange d, const char* indent) {
  std::ostringstream o;
  o << indent << "<domains>\n";
  if (d.first == d.last) {
    o << indent << "  <id>" << d.first << "</id>\n";
  } else {
    o << indent << "  <id_range><min>" << d.first << "</min><max>" << d.last
      << "</max></id_range>\n";
  }
  o << indent << "</domains>\n";
  return o.str();
}

// XML text: subject names may hold '&', '<' or quotes.
std::string escape(std::string_view s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

void topic_rule(std::ostringstream& o, std::string_view expression, Protection p) {
  const std::string_view kind = protection_name(p);
  o << "        <topic_rule>\n"
    << "          <topic_expression>" << expression << "</topic_expression>\n"
    << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
    << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
    << "          <enable_read_access_control>true</enable_read_access_control>\n"
    << "          <enable_write_access_control>true</enable_write_access_control>\n"
    << "          <metadata_protection_kind>" << kind << "</metadata_protection_kind>\n"
    << "          <data_protection_kind>" << kind << "</data_protection_kind>\n"
    << "        </topic_rule>\n";
}

}  // namespace

std::string governance_xml(DomainRange domains) {
  check_domains(domains);
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- roachlab governance, written by `roachlab security governance` from the topic table "
       "(common/dds/src/security.cpp). Sign it, never edit the signed copy. -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_governance.xsd\">\n"
    << "  <domain_access_rules>\n"
    << "    <domain_rule>\n"
    << domains_xml(domains, "      ")
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
    << "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
    // Whole-message protection stays off: Fast DDS 2.9.1 aborts (assertion in
    // SecurityManager::encode_rtps_message) when a message with it goes to a locator with no
    // authenticated participant yet, e.g. a discovery server's. Submessages and payloads are
    // protected per topic below, discovery and liveliness here.
    << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n";
  for (const auto& t : kAllTopics)
    topic_rule(o, t.name, topic_protection(t.name));
  // Any other topic (none today): access-controlled and encrypted, so a topic left out of the
  // table is never open.
  topic_rule(o, "*", Protection::kEncrypt);
  o << "      </topic_access_rules>\n"
    << "    </domain_rule>\n"
    << "  </domain_access_rules>\n"
    << "</dds>\n";
  return o.str();
}

std::string permissions_xml(std::string_view subject_name, const SecurityRole& role,
                            DomainRange domains, std::string_view not_before,
                            std::string_view not_after) {
  check_domains(domains);
  if (subject_name.empty())
    throw std::invalid_argument("permissions need the certificate's subject name");
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- roachlab permissions of one identity, role " << role.name
    << ", written by `roachlab security permissions`. -->\n"
    << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"omg_shared_ca_permissions.xsd\">\n"
    << "  <permissions>\n"
    << "    <grant name=\"" << escape(subject_name) << "\">\n"
    << "      <subject_name>" << escape(subject_name) << "</subject_name>\n"
    << "      <validity>\n"
    << "        <not_before>" << not_before << "</not_before>\n"
    << "        <not_after>" << not_after << "</not_after>\n"
    << "      </validity>\n";
  if (!role.publish.empty() || !role.subscribe.empty()) {
    o << "      <allow_rule>\n" << domains_xml(domains, "        ");
    const auto list = [&](const char* what, const std::vector<std::string_view>& names) {
      if (names.empty())
        return;
      o << "        <" << what << ">\n          <topics>\n";
      for (const auto n : names)
        o << "            <topic>" << n << "</topic>\n";
      o << "          </topics>\n        </" << what << ">\n";
    };
    list("publish", role.publish);
    list("subscribe", role.subscribe);
    o << "      </allow_rule>\n";
  }
  o << "      <default>DENY</default>\n"
    << "    </grant>\n"
    << "  </permissions>\n"
    << "</dds>\n";
  return o.str();
}

}  // namespace roachlab::dds
