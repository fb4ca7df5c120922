// DDS Security (OMG DDS-Security 1.1, the builtin plugins compiled into Debian's Fast DDS 2.9):
// who may join the lab's domain, who may write or read each topic, and what is encrypted.
//
// A participant is given one *security bundle*, a folder made by deploy/security:
//   identity_ca.pem      the lab's identity CA (authenticates every other participant)
//   cert.pem, key.pem    this participant's identity certificate and its private key
//   permissions_ca.pem   the CA that signs governance and permissions documents
//   governance.p7s       the domain's rules (signed): join control, protection per topic
//   permissions.p7s      what this identity may publish and subscribe (signed)
//
// The documents themselves are written here, from the topic table, so that a topic added to
// topics.hpp is covered by the rules without anyone editing XML: governance_xml() and
// permissions_xml() (printed by `roachlab security governance|permissions`, signed by
// deploy/security with openssl).
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace roachlab::dds {

// The files of a bundle. security_bundle() checks that every one exists and is readable and
// names the missing ones in a DdsError otherwise.
struct SecurityBundle {
  std::string dir;
  std::string identity_ca, certificate, private_key;
  std::string permissions_ca, governance, permissions;
};
SecurityBundle security_bundle(const std::string& dir);

// Protection of a topic's data and metadata on the wire.
enum class Protection { kSign, kEncrypt };
// Control, sensing and status topics are encrypted; the camera stream (large, no secret in it
// beyond the floor) and the simulator's own topics are signed.
Protection topic_protection(std::string_view topic);
std::string_view protection_name(Protection p);  // "SIGN" / "ENCRYPT"

// A role: what the identities of one kind of participant may write and read. Everything not
// listed is denied.
struct SecurityRole {
  std::string_view name;
  std::string_view description;
  std::vector<std::string_view> publish;    // topic names
  std::vector<std::string_view> subscribe;  // topic names, or {"*"} for every topic
};
const std::vector<SecurityRole>& security_roles();
const SecurityRole& security_role(std::string_view name);  // std::invalid_argument if unknown

struct DomainRange {
  int first = 0, last = 232;  // inclusive, 0..232
};

// The governance document (unsigned XML): unauthenticated participants are refused, joining is
// access-controlled, discovery and liveliness are encrypted, and every topic has read and write
// access control with its topic_protection().
std::string governance_xml(DomainRange domains);

// The permissions document (unsigned XML) of one identity: its certificate's subject name
// (RFC 4514 order as openssl prints it with -nameopt RFC2253 reversed, e.g.
// "CN=planner@labpc,O=roachlab"), the role's grants, valid between the two ISO-8601 UTC times.
std::string permissions_xml(std::string_view subject_name, const SecurityRole& role,
                            DomainRange domains, std::string_view not_before,
                            std::string_view not_after);

}  // namespace roachlab::dds
