#include "harness.hpp"

#include <gtest/gtest.h>

#include "loopback_config.hpp"

namespace roachlab::test {

dds::ParticipantSettings loopback_config(const std::string& service, int domain) {
  return loopback_config(service, domain, ROACHLAB_QOS_FILE_PATH);
}

std::vector<std::string> service_argv(std::vector<std::string> args, int domain) {
  for (const char* a : {"--transport", "loopback", "--domain"})
    args.emplace_back(a);
  args.push_back(std::to_string(domain));
  for (const char* a : {"--qos-file", ROACHLAB_QOS_FILE_PATH, "--log-level", "warn"}) {
    args.emplace_back(a);
  }
  return args;
}

std::uint64_t counter_of(const roach::ServiceStatus& status, const std::string& name) {
  for (const auto& c : status.counters()) {
    if (c.name() == name)
      return c.value();
  }
  ADD_FAILURE() << std::string(status.service()) << " has no counter " << name;
  return 0;
}

roach::ServiceStatus latest_status(const std::vector<roach::ServiceStatus>& all,
                                   const std::string& prefix) {
  for (auto it = all.rbegin(); it != all.rend(); ++it) {
    if (std::string(it->service()).rfind(prefix + "@", 0) == 0)
      return *it;
  }
  ADD_FAILURE() << "no ServiceStatus from " << prefix;
  return {};
}

}  // namespace roachlab::test
