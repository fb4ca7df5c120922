// What every system test needs: a loopback DDS participant of its own domain, the common flags
// for the service binaries it starts, thread-safe sample collection and status counters.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "roachlab/dds/participant.hpp"

namespace roachlab::test {

// A loopback-only participant config for `domain` with the project's QoS file.
dds::ParticipantSettings loopback_config(const std::string& service, int domain);

// argv for a service binary: `args` (binary first) followed by the flags that put it on
// `domain` over loopback with the project's QoS file and warnings-only logging.
std::vector<std::string> service_argv(std::vector<std::string> args, int domain);

// The value of a named counter in a ServiceStatus (a test failure if absent).
std::uint64_t counter_of(const roach::ServiceStatus& status, const std::string& name);

// Collects every sample a reader delivers; safe to read while DDS delivers more.
template <class T>
class Collector {
 public:
  typename dds::Reader<T>::Callback callback() {
    return [this](const T& sample, const dds::SampleMeta&) {
      std::lock_guard<std::mutex> lock(mutex_);
      samples_.push_back(sample);
    };
  }
  std::vector<T> samples() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }
  std::size_t size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_.size();
  }

 private:
  mutable std::mutex mutex_;
  std::vector<T> samples_;
};

// The newest ServiceStatus of the service whose participant name starts with `prefix@`.
roach::ServiceStatus latest_status(const std::vector<roach::ServiceStatus>& all,
                                   const std::string& prefix);

}  // namespace roachlab::test
