// The radio link end to end over a real pseudo-terminal: the gateway's RobotLink (host side,
// SerialPort) talks to the simulator twin's emulated robot radio (RealtimeTwin) exactly as it
// would talk to the XBee on /dev/ttyUSB0. Real time, no DDS.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/io/serial_port.hpp"
#include "roachlab/protocol/robot_payload.hpp"
#include "roachlab/radio/robot_link.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace {

using namespace std::chrono_literals;
namespace units = roachlab::protocol::robot::units;
using roachlab::protocol::robot::TelemetrySample;

roachlab::twin::TwinSettings carpet(double corrupt = 0.0) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 7;
  cfg.radio.corrupt_rate = corrupt;
  cfg.radio.seed = 11;
  return cfg;
}

TEST(TwinRadio, StartupSequenceAndVelocityExchangesMatchTheSimulatedRobot) {
  roachlab::twin::RealtimeTwin twin(carpet());
  twin.start();
  roachlab::io::SerialPort port(twin.radio_device(), 57600);
  roachlab::radio::RobotLink link(port);

  const auto version = link.who_am_i();
  ASSERT_TRUE(version.has_value()) << "no WHO_AM_I reply";
  EXPECT_NE(version->find("VelociRoACH"), std::string::npos) << *version;
  EXPECT_TRUE(link.set_pid_gains());
  ASSERT_TRUE(link.zero_position().has_value());
  link.start_motors();

  const auto start = twin.snapshot().truth;
  const std::int16_t setpoint = units::rev_per_s_to_counts_per_ms(6.0);  // 6 Hz
  TelemetrySample last{};
  int replies = 0;
  for (int i = 0; i < 25; ++i) {  // 2.5 s at 10 Hz
    const auto t0 = std::chrono::steady_clock::now();
    auto reply = link.set_velocity(setpoint, setpoint);
    if (reply) {
      last = std::get<TelemetrySample>(reply->payload.reply);
      ++replies;
      EXPECT_EQ(reply->rssi_dbm, -45);
    }
    std::this_thread::sleep_until(t0 + 100ms);
  }
  EXPECT_EQ(replies, 25);
  const auto snap = twin.snapshot();
  const auto truth = snap.truth;
  twin.stop();
  std::printf("sim time %.3f s, overruns %lld, crank L %.1f rad (truth %.1f), rate %.1f rad/s\n",
              truth.time, static_cast<long long>(snap.overruns), units::counts_to_rad(last.pos_l),
              truth.crank_angle[0], truth.crank_rate[0]);

  // Telemetry is the simulated robot's: crank counts match the true crank angle (the last reply
  // is up to ~110 ms older than the snapshot: allow that much crank travel at ~6 Hz).
  const double tele_angle = units::counts_to_rad(last.pos_l);
  EXPECT_GT(tele_angle, 2 * roachlab::kPi * 6.0 * 1.5);  // at least ~1.5 s worth of 6 Hz cranking
  EXPECT_NEAR(tele_angle, truth.crank_angle[0], 2 * roachlab::kPi * 6.0 * 0.15);
  EXPECT_NEAR(units::counts_to_rad(last.pos_r), truth.crank_angle[1],
              2 * roachlab::kPi * 6.0 * 0.15);
  // The robot walked forward.
  const double dx = truth.position[0] - start.position[0];
  const double dy = truth.position[1] - start.position[1];
  EXPECT_GT(std::hypot(dx, dy), 0.2);
  const auto stats = link.stats();
  EXPECT_EQ(stats.reply_timeouts, 0u);
  EXPECT_EQ(stats.checksum_errors, 0u);
  EXPECT_GT(stats.rtt_p50_ms, 4.0);  // the emulated radio latency is 8 +/- 2 ms
}

TEST(TwinRadio, CorruptedRepliesAreCountedExactlyAndEveryGoodOneIsDelivered) {
  roachlab::twin::RealtimeTwin twin(carpet(0.10));
  twin.start();
  roachlab::io::SerialPort port(twin.radio_device(), 57600);
  roachlab::radio::LinkSettings link_cfg;
  link_cfg.reply_timeout = 300ms;  // this test counts corruption, not lateness under load
  roachlab::radio::RobotLink link(port, link_cfg);
  link.start_motors();
  int good = 0;
  const int exchanges = 150;
  for (int i = 0; i < exchanges; ++i) {
    if (link.set_velocity(300, 300))
      ++good;
  }
  std::this_thread::sleep_for(50ms);
  const auto radio = twin.snapshot().radio;
  twin.stop();
  const auto stats = link.stats();
  EXPECT_GT(radio.replies_corrupted, 5u);  // ~15 expected
  EXPECT_EQ(stats.checksum_errors, radio.replies_corrupted);
  EXPECT_EQ(stats.truncated_frames, 0u);
  EXPECT_EQ(stats.reply_timeouts, radio.replies_corrupted);
  EXPECT_EQ(static_cast<std::uint64_t>(good), radio.replies_sent - radio.replies_corrupted);
  EXPECT_EQ(radio.velocity_commands, static_cast<std::uint64_t>(exchanges));
}

}  // namespace

// A reset's run number appears together with the reset state: no snapshot carries the new run's
// number with the previous run's pose and clock (tools wait for the number, then read the pose).
TEST(TwinRadio, ResetRunNumberNeverCarriesThePreviousRunsState) {
  roachlab::twin::RealtimeTwin twin(carpet());
  std::mutex m;
  std::vector<std::pair<std::uint32_t, double>> seen;  // (run, truth time) per snapshot
  twin.set_tick_observer([&](const roachlab::twin::TwinSnapshot& s) {
    std::lock_guard<std::mutex> lock(m);
    seen.emplace_back(s.run, s.truth.time);
  });
  twin.start();
  roachlab::sim::StartState far;
  far.x = 0.5;
  for (std::uint32_t run = 1; run <= 20; ++run) {
    std::this_thread::sleep_for(60ms);  // the previous run's clock is at ~0.06 s
    twin.request_reset(run, run % 2 ? far : roachlab::sim::StartState{}, run);
    // Snapshots polled from another thread must agree too.
    for (int i = 0; i < 20; ++i) {
      const auto s = twin.snapshot();
      if (s.run == run) {
        EXPECT_LT(s.truth.time, 0.055) << "run " << run << " polled with an older clock";
      }
      std::this_thread::sleep_for(1ms);
    }
  }
  twin.stop();
  std::lock_guard<std::mutex> lock(m);
  ASSERT_GT(seen.size(), 500u);
  std::uint32_t run = 0;
  for (const auto& [r, t] : seen) {
    if (r != run) {
      EXPECT_LT(t, 0.01) << "first snapshot of run " << r << " has the previous run's clock";
      run = r;
    }
  }
  EXPECT_EQ(run, 20u);
}
