// ServiceStatus publishing for a service: named counters the service increments from any thread,
// a state with the last error, published at the service's chosen rate (1 Hz by convention) and at
// once on every state change.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <utility>

#include "roachlab/dds/participant.hpp"

namespace roachlab::dds {

class StatusReporter {
 public:
  StatusReporter(Participant& participant, std::string host, std::uint32_t pid);
  // Waits (at most 300 ms) until the monitors acknowledged the last status, so the final one a
  // service publishes on its way out (STOPPING, the final counters) is not lost at exit.
  ~StatusReporter();
  StatusReporter(const StatusReporter&) = delete;
  StatusReporter& operator=(const StatusReporter&) = delete;

  // The counter with this name, created at 0 on first use. The reference stays valid for the
  // reporter's lifetime; increment it from any thread.
  std::atomic<std::uint64_t>& counter(std::string_view name);
  // Sets a gauge-like value (e.g. "rtt_us_p50"); same storage as counters.
  void set(std::string_view name, std::uint64_t value) { counter(name).store(value); }

  // Changes the state (publishes at once if it changed) and records the error text, if any.
  void set_state(roach::ServiceState state, std::string last_error = {});
  // Records an error or warning without changing the state (published with the next status).
  void set_error(std::string last_error);
  roach::ServiceState state() const;

  // Publishes the current status now.
  void publish();
  roach::ServiceStatus snapshot() const;

 private:
  std::string service_;
  std::string host_;
  std::uint32_t pid_;
  mutable std::mutex mutex_;
  std::deque<std::pair<std::string, std::atomic<std::uint64_t>>> counters_;  // stable addresses
  roach::ServiceState state_ = roach::SERVICE_STARTING;
  std::string last_error_;
  std::unique_ptr<Writer<roach::ServiceStatus>> writer_;
};

// The state's name as tools print it: starting, running, degraded, failsafe, stopping, error.
const char* service_state_name(roach::ServiceState s);

}  // namespace roachlab::dds
