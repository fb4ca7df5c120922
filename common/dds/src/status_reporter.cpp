#include "roachlab/dds/status_reporter.hpp"

#include "roachlab/core/time.hpp"

namespace roachlab::dds {

StatusReporter::StatusReporter(Participant& participant, std::string host, std::uint32_t pid)
    : service_(participant.name()),
      host_(std::move(host)),
      pid_(pid),
      writer_(participant.create_writer(topics::kServiceStatus)) {}

std::atomic<std::uint64_t>& StatusReporter::counter(std::string_view name) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& c : counters_) {
    if (c.first == name)
      return c.second;
  }
  counters_.emplace_back(std::piecewise_construct, std::forward_as_tuple(name),
                         std::forward_as_tuple(0));
  return counters_.back().second;
}

void StatusReporter::set_state(roach::ServiceState state, std::string last_error) {
  bool changed = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    changed = state != state_;
    state_ = state;
    if (!last_error.empty())
      last_error_ = std::move(last_error);
  }
  if (changed)
    publish();
}

void StatusReporter::set_error(std::string last_error) {
  std::lock_guard<std::mutex> lock(mutex_);
  last_error_ = std::move(last_error);
}

roach::ServiceState StatusReporter::state() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return state_;
}

roach::ServiceStatus StatusReporter::snapshot() const {
  roach::ServiceStatus s;
  s.service(service_);
  s.host(host_);
  s.pid(pid_);
  std::lock_guard<std::mutex> lock(mutex_);
  s.state(state_);
  s.last_error(last_error_.substr(0, 256));
  for (const auto& c : counters_) {
    if (s.counters().size() >= 64)
      break;  // the IDL bound
    roach::Counter out;
    out.name(c.first.substr(0, 48));
    out.value(c.second.load());
    s.counters().push_back(out);
  }
  s.stamp_ns(wall_now_ns());
  return s;
}

StatusReporter::~StatusReporter() {
  if (writer_)
    writer_->wait_for_acknowledgments(std::chrono::milliseconds(300));
}

void StatusReporter::publish() {
  writer_->write(snapshot());
}

const char* service_state_name(roach::ServiceState s) {
  switch (s) {
    case roach::SERVICE_STARTING:
      return "starting";
    case roach::SERVICE_RUNNING:
      return "running";
    case roach::SERVICE_DEGRADED:
      return "degraded";
    case roach::SERVICE_FAILSAFE:
      return "failsafe";
    case roach::SERVICE_STOPPING:
      return "stopping";
    case roach::SERVICE_ERROR:
      return "error";
  }
  return "unknown";
}

}  // namespace roachlab::dds
