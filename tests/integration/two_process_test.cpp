// Two separate processes exchange MotorCommand samples over UDP only (loopback) and over shared
// memory only, and the reader's deadline-missed and liveliness-lost events fire within 1.5x their
// QoS periods after the writer goes quiet (it stays alive, it just stops writing).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include "probe_samples.hpp"
#include "process.hpp"
#include "roachlab/dds/participant.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct Observed {
  std::mutex mutex;
  std::vector<roach::MotorCommand> samples;
  Clock::time_point last_sample{};
  std::vector<Clock::time_point> deadline_misses;
  std::vector<Clock::time_point> liveliness_losses;
};

double ms_between(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

void exchange(const std::string& transport, int domain) {
  roachlab::dds::ParticipantSettings cfg;
  cfg.service = "two_process_test";
  cfg.host = "test";
  cfg.domain_id = domain;
  cfg.qos_file = ROACHLAB_QOS_FILE_PATH;
  cfg.transport = transport;
  roachlab::dds::Participant participant(cfg);

  Observed seen;
  participant.set_event_callback([&](const roachlab::dds::Event& e) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(seen.mutex);
    if (e.kind == roachlab::dds::EventKind::kDeadlineMissed)
      seen.deadline_misses.push_back(now);
    if (e.kind == roachlab::dds::EventKind::kLivelinessLost)
      seen.liveliness_losses.push_back(now);
  });
  auto reader = participant.create_reader(
      roachlab::dds::topics::kMotorCommand,
      [&](const roach::MotorCommand& c, const roachlab::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(seen.mutex);
        seen.samples.push_back(c);
        seen.last_sample = Clock::now();
      });

  const unsigned count = 30;
  roachlab::test::ChildProcess probe({DDS_PROBE_PATH, "--transport", transport, "--domain",
                                      std::to_string(domain), "--qos-file", ROACHLAB_QOS_FILE_PATH,
                                      "--count", std::to_string(count), "--period-ms", "20",
                                      "--linger-ms", "1500", "--log-level", "warn"});
  ASSERT_EQ(probe.wait(std::chrono::milliseconds(30000)), 0) << "probe publisher failed";

  const auto deadline_period = reader->qos().deadline().period;
  const double deadline_ms = deadline_period.seconds * 1e3 + deadline_period.nanosec * 1e-6;
  const auto lease = reader->qos().liveliness().lease_duration;
  const double lease_ms = lease.seconds * 1e3 + lease.nanosec * 1e-6;
  ASSERT_GT(deadline_ms, 0.0);
  ASSERT_GT(lease_ms, 0.0);

  std::lock_guard<std::mutex> lock(seen.mutex);
  ASSERT_EQ(seen.samples.size(), count) << "reliable stream lost samples over " << transport;
  for (unsigned i = 0; i < count; ++i) {
    // Content intact: every field as the probe built it (timestamps relative to its own base).
    const auto& got = seen.samples[i];
    const auto base = seen.samples[0].issue_time_ns();
    EXPECT_EQ(got, roachlab::test::probe_command(i, base)) << "sample " << i;
  }

  // The first deadline miss after the last sample, and the first liveliness loss.
  auto first_after = [&](const std::vector<Clock::time_point>& events) {
    for (auto t : events) {
      if (t > seen.last_sample)
        return t;
    }
    return Clock::time_point{};
  };
  const auto miss = first_after(seen.deadline_misses);
  ASSERT_NE(miss, Clock::time_point{}) << "no deadline-missed event after the writer went quiet";
  const double miss_ms = ms_between(seen.last_sample, miss);
  EXPECT_LE(miss_ms, 1.5 * deadline_ms) << transport << ": deadline " << deadline_ms << " ms";
  EXPECT_GE(miss_ms, 0.5 * deadline_ms) << transport << ": fired too early";

  const auto lost = first_after(seen.liveliness_losses);
  ASSERT_NE(lost, Clock::time_point{}) << "no liveliness-lost event after the writer went quiet";
  EXPECT_LE(ms_between(seen.last_sample, lost), 1.5 * lease_ms) << transport;
}

TEST(TwoProcess, UdpLoopbackOnly) {
  exchange("loopback", 71);
}
TEST(TwoProcess, SharedMemoryOnly) {
  exchange("shm", 72);
}

}  // namespace
