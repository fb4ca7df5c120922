// The radio_gateway binary against the sim binary's robot radio damaging 10% of its replies,
// driven over DDS by `roachlab drive`: the gateway keeps running, publishes a RobotTelemetry for
// every good reply, and its checksum-error counter equals the number of replies the simulator
// damaged.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "harness.hpp"
#include "process.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
using roachlab::test::counter_of;
constexpr int kDomain = 80;

TEST(GatewayCorruption, EveryGoodReplyPublishedAndDamagedOnesCountedExactly) {
  roachlab::dds::Participant participant(roachlab::test::loopback_config("corrupt_test", kDomain));
  roachlab::test::Collector<roach::RobotTelemetry> telemetry;
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto tele_reader =
      participant.create_reader(roachlab::dds::topics::kRobotTelemetry, telemetry.callback());
  auto status_reader =
      participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());

  const std::string link = "/tmp/roachlab_corrupt_test_" + std::to_string(getpid()) + "/radio0";
  ChildProcess sim(
      roachlab::test::service_argv({SIM_PATH, "--no-natnet", "--camera-rate", "0", "--radio-link",
                                    link, "--radio-corrupt", "0.1", "--seed", "9"},
                                   kDomain));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", link}, kDomain));
  ChildProcess drive(roachlab::test::service_argv({ROACHLAB_PATH, "drive", "--left", "4", "--right",
                                                   "4", "--duration", "6", "--wait-ms", "10000"},
                                                  kDomain));
  EXPECT_EQ(drive.wait(30s), 0);
  gateway.kill(SIGTERM);  // its last status carries the final counters
  EXPECT_EQ(gateway.wait(5s), 0) << "the gateway did not survive the damaged replies";
  std::this_thread::sleep_for(1500ms);  // the simulator's next status (1 Hz)
  sim.kill(SIGTERM);
  EXPECT_EQ(sim.wait(5s), 0);

  const auto all = statuses.samples();
  const auto gw = roachlab::test::latest_status(all, "radio_gateway");
  const auto sm = roachlab::test::latest_status(all, "sim");
  // The counters below must be the gateway's final ones (its last status, published on exit).
  EXPECT_EQ(gw.state(), roach::SERVICE_STOPPING) << "the gateway's final status did not arrive";
  const auto damaged = counter_of(sm, "radio_replies_corrupted");
  std::printf(
      "sim damaged %llu of %llu replies; gateway: %llu checksum errors, %llu ok, %llu "
      "telemetry published, %zu received\n",
      static_cast<unsigned long long>(damaged),
      static_cast<unsigned long long>(counter_of(sm, "radio_replies_sent")),
      static_cast<unsigned long long>(counter_of(gw, "checksum_errors")),
      static_cast<unsigned long long>(counter_of(gw, "replies_ok")),
      static_cast<unsigned long long>(counter_of(gw, "telemetry_published")), telemetry.size());
  EXPECT_GT(damaged, 3u);
  EXPECT_EQ(counter_of(gw, "checksum_errors"), damaged);
  EXPECT_EQ(counter_of(gw, "truncated_frames"), 0u);
  // Every reply the simulator sent intact was accepted, or arrived too late for its exchange (a
  // stale reply of the same type, or one of another type) and was counted: none vanished ...
  const auto late = counter_of(gw, "stale_replies") + counter_of(gw, "unexpected_type");
  std::printf("late replies: %llu; gateway counters:", static_cast<unsigned long long>(late));
  for (const auto& c : gw.counters())
    std::printf(" %s=%llu", c.name().c_str(), static_cast<unsigned long long>(c.value()));
  std::printf("\n");
  EXPECT_EQ(counter_of(gw, "replies_ok") + late, counter_of(sm, "radio_replies_sent") - damaged);
  // ... and every one of them that carried telemetry became a RobotTelemetry sample: all but the
  // start-up replies (WHO_AM_I, SET_PID_GAINS, ZERO_POS) and the ZERO_POS of each failsafe entry.
  EXPECT_EQ(counter_of(gw, "telemetry_published"),
            counter_of(gw, "replies_ok") - 3 - counter_of(gw, "failsafe_entries"));
  EXPECT_GE(telemetry.size(), counter_of(gw, "telemetry_published") * 95 / 100);
}

}  // namespace
