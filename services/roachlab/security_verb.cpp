// `roachlab security roles | governance | permissions`: the DDS Security documents of a lab,
// written from the topic table (dds/security.hpp). deploy/security signs them with the lab's
// permissions CA; nothing here touches keys.
#include <iostream>
#include <memory>
#include <regex>
#include <stdexcept>
#include <string>

#include "learning_verbs.hpp"
#include "roachlab/dds/security.hpp"

namespace roachlab::cli {

namespace {

dds::DomainRange parse_domains(const std::string& text) {
  static const std::regex one("^([0-9]{1,3})$"), range("^([0-9]{1,3})-([0-9]{1,3})$");
  std::smatch m;
  dds::DomainRange d;
  if (std::regex_match(text, m, one)) {
    d.first = d.last = std::stoi(m[1]);
  } else if (std::regex_match(text, m, range)) {
    d.first = std::stoi(m[1]);
    d.last = std::stoi(m[2]);
  } else {
    throw std::invalid_argument("--domains '" + text + "' is not N or A-B");
  }
  return d;  // the range itself is checked where the documents are written
}

void check_time(const std::string& t, const char* flag) {
  static const std::regex iso("^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}$");
  if (!std::regex_match(t, iso))
    throw std::invalid_argument(std::string(flag) + " '" + t + "' is not YYYY-MM-DDTHH:MM:SS");
}

}  // namespace

void add_security_verb(CLI::App& app, std::vector<Verb>& verbs) {
  auto* cmd = app.add_subcommand(
      "security", "DDS Security documents of the lab (signed and installed by deploy/security)");
  cmd->require_subcommand(1);

  auto* roles = cmd->add_subcommand("roles", "List the roles: what each may publish and read");
  verbs.push_back({roles, [] {
                     for (const auto& r : dds::security_roles()) {
                       std::cout << r.name << ": " << r.description << "\n  publish:";
                       for (const auto t : r.publish)
                         std::cout << " " << t;
                       std::cout << (r.publish.empty() ? " (nothing)" : "") << "\n  read:   ";
                       for (const auto t : r.subscribe)
                         std::cout << " " << t;
                       std::cout << (r.subscribe.empty() ? " (nothing)" : "") << "\n";
                     }
                     return 0;
                   }});

  struct Options {
    std::string domains = "0-232";
    std::string role, subject;
    std::string not_before = "2026-01-01T00:00:00", not_after = "2036-01-01T00:00:00";
  };
  auto o = std::make_shared<Options>();
  auto* gov = cmd->add_subcommand("governance", "Print the governance document (XML)");
  gov->add_option("--domains", o->domains, "Domain ids it covers: N or A-B")->capture_default_str();
  verbs.push_back({gov, [o] {
                     std::cout << dds::governance_xml(parse_domains(o->domains));
                     return 0;
                   }});

  auto* perm =
      cmd->add_subcommand("permissions", "Print the permissions document of one identity (XML)");
  perm->add_option("--role", o->role, "Role (roachlab security roles)")->required();
  perm->add_option("--subject", o->subject,
                   "Subject name of the identity's certificate, e.g. CN=planner@labpc,O=roachlab")
      ->required();
  perm->add_option("--domains", o->domains, "Domain ids granted: N or A-B")->capture_default_str();
  perm->add_option("--not-before", o->not_before, "Start of validity, UTC")->capture_default_str();
  perm->add_option("--not-after", o->not_after, "End of validity, UTC")->capture_default_str();
  verbs.push_back({perm, [o] {
                     check_time(o->not_before, "--not-before");
                     check_time(o->not_after, "--not-after");
                     std::cout << dds::permissions_xml(o->subject, dds::security_role(o->role),
                                                       parse_domains(o->domains), o->not_before,
                                                       o->not_after);
                     return 0;
                   }});
}

}  // namespace roachlab::cli
