// The participant configuration every DDS test uses: loopback transport (no packet leaves
// 127.0.0.1), the given domain and QoS file. Header-only; the test links roachlab_dds.
#pragma once

#include <string>

#include "roachlab/dds/participant.hpp"

namespace roachlab::test {

inline dds::ParticipantConfig loopback_config(const std::string& service, int domain,
                                              const std::string& qos_file,
                                              const std::string& host = "test") {
  dds::ParticipantConfig cfg;
  cfg.service = service;
  cfg.host = host;
  cfg.domain_id = domain;
  cfg.qos_file = qos_file;
  cfg.transport = "loopback";
  return cfg;
}

}  // namespace roachlab::test
