// ServiceStatus over real DDS (loopback): counters and state arrive, state changes publish at once,
// and a monitor that joins later still gets the last status (TRANSIENT_LOCAL).
#include "roachlab/dds/status_reporter.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "loopback_config.hpp"

namespace {
using namespace std::chrono_literals;

roachlab::dds::ParticipantSettings config(const std::string& service) {
  return roachlab::test::loopback_config(service, 75, ROACHLAB_QOS_FILE_PATH, "hostA");
}

struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::vector<roach::ServiceStatus> got;
  bool wait_for(std::size_t n, std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, t, [&] { return got.size() >= n; });
  }
  void add(const roach::ServiceStatus& s) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(s);
    cv.notify_all();
  }
};

std::uint64_t value_of(const roach::ServiceStatus& s, const std::string& name) {
  for (const auto& c : s.counters()) {
    if (c.name() == name)
      return c.value();
  }
  ADD_FAILURE() << "no counter " << name;
  return 0;
}

TEST(StatusReporter, LateMonitorGetsTheLastStatusWithCounters) {
  roachlab::dds::Participant service(config("radio_gateway"));
  roachlab::dds::StatusReporter reporter(service, "hostA", 4321);
  auto& frames = reporter.counter("frames_ok");
  frames += 41;
  ++frames;
  reporter.set("rtt_us_p50", 8500);
  reporter.set_state(roach::SERVICE_FAILSAFE, "no command for 250 ms");

  // The monitor starts after the status was published.
  roachlab::dds::Participant monitor(config("monitor"));
  Inbox inbox;
  auto reader = monitor.create_reader(
      roachlab::dds::topics::kServiceStatus,
      [&](const roach::ServiceStatus& s, const roachlab::dds::SampleMeta&) { inbox.add(s); });
  ASSERT_TRUE(inbox.wait_for(1, 10s)) << "late joiner did not get the latched status";
  {
    std::lock_guard<std::mutex> lock(inbox.m);
    const auto& s = inbox.got.back();
    EXPECT_EQ(s.service(), "radio_gateway@hostA");
    EXPECT_EQ(s.host(), "hostA");
    EXPECT_EQ(s.pid(), 4321u);
    EXPECT_EQ(s.state(), roach::SERVICE_FAILSAFE);
    EXPECT_EQ(s.last_error(), "no command for 250 ms");
    EXPECT_EQ(value_of(s, "frames_ok"), 42u);
    EXPECT_EQ(value_of(s, "rtt_us_p50"), 8500u);
  }
  // A state change is published immediately, without waiting for the periodic publish.
  reporter.set_state(roach::SERVICE_RUNNING);
  ASSERT_TRUE(inbox.wait_for(2, 5s));
  std::lock_guard<std::mutex> lock(inbox.m);
  EXPECT_EQ(inbox.got.back().state(), roach::SERVICE_RUNNING);
}

}  // namespace
