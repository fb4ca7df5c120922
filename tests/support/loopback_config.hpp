// The participant configuration every DDS test uses: loopback transport (no packet leaves
// 127.0.0.1), the given domain and QoS file. Header-only; the test links roachlab_dds.
#pragma once

#include <stdexcept>
#include <string>

#include "roachlab/dds/participant.hpp"

namespace roachlab::test {

// Test domains stay at or below 101: RTPS ports are 7400 + 250 * domain + 10 + 2 * participant
// (+1 for user data), and the loopback profile announces itself to the first 32 participants'
// ports. Up to domain 101 all of them lie below Linux's ephemeral range (32768 and up), so no
// socket a test binds to port 0 (a relay, the twin's NatNet server, a forger) can be handed a
// port that DDS discovery sends to.
inline constexpr int kMaxTestDomain = 101;

inline dds::ParticipantSettings loopback_config(const std::string& service, int domain,
                                                const std::string& qos_file,
                                                const std::string& host = "test") {
  if (domain < 0 || domain > kMaxTestDomain)
    throw std::invalid_argument("test domain " + std::to_string(domain) + " is outside 0.." +
                                std::to_string(kMaxTestDomain) +
                                " (its RTPS ports would fall in the ephemeral port range)");
  dds::ParticipantSettings cfg;
  cfg.service = service;
  cfg.host = host;
  cfg.domain_id = domain;
  cfg.qos_file = qos_file;
  cfg.transport = "loopback";
  return cfg;
}

}  // namespace roachlab::test
