// The simulated lab the planner system tests drive: the realtime twin with its robot radio (a pty
// linked at /tmp/roachlab_<tag>_<pid>/radio0) and NatNet server (command port chosen by the
// kernel), and the argv of the radio_gateway and mocap binaries on it. Header-only; the test
// links roachlab_twin and the system harness.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <string>
#include <vector>

#include "harness.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace roachlab::test {

inline twin::TwinSettings twin_with_natnet(std::uint64_t seed, const sim::StartState& start,
                                           const std::string& tag) {
  twin::TwinSettings cfg;
  cfg.seed = seed;
  cfg.start = start;
  cfg.radio_link = "/tmp/roachlab_" + tag + "_" + std::to_string(getpid()) + "/radio0";
  twin::NatnetServerSettings natnet;
  natnet.command_port = 0;
  cfg.natnet = natnet;
  return cfg;
}

inline std::vector<std::string> gateway_argv(const std::string& binary,
                                             const twin::RealtimeTwin& twin, int domain) {
  return service_argv({binary, "--device", twin.radio_device()}, domain);
}

inline std::vector<std::string> mocap_argv(const std::string& binary,
                                           const twin::RealtimeTwin& twin, int domain) {
  return service_argv({binary, "--server", "127.0.0.1", "--command-port",
                       std::to_string(twin.natnet_command_port()), "--interface", "127.0.0.1"},
                      domain);
}

}  // namespace roachlab::test
