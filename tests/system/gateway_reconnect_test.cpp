// The radio device disappearing and coming back (a USB adapter unplugged and plugged in): the
// gateway reports it, reopens the device, runs the start-up sequence again and resumes
// publishing telemetry, without executing a command from before the reconnection.
//
// The test is the commander, with a recognisable setpoint per phase: 4 rev/s before the unplug
// (the simulated legs are checked to turn at it), 7 rev/s while the device is gone and on until
// the returned device receives its first byte (so the gateway holds a fresh one, well inside its
// 250 ms command timeout, when it reconnects), then nothing for 1.5 s, then 3 rev/s. On the
// simulator's side (the returned twin's ground truth, every millisecond) the legs must not move
// between the return and the first 3 rev/s command: neither earlier setpoint is executed after
// the reconnection. Then the legs turn at 3 rev/s: commands issued after it are.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/core/robot_constants.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using roachlab::test::ChildProcess;
constexpr int kDomain = 82;
using roachlab::kTwoPi;

constexpr float kBeforeUnplug = 4.0F;  // [rev/s]
constexpr float kWhileGone = 7.0F;     // [rev/s]
constexpr float kAfterReturn = 3.0F;   // [rev/s]

// The returned twin's ground truth, every millisecond (its loop thread's observer).
class TruthLog {
 public:
  struct Entry {
    Clock::time_point at;
    std::array<double, 2> angle;  // crank angles L, R [rad]
    std::array<double, 2> rate;   // [rad/s]
  };
  std::function<void(const roachlab::twin::TwinSnapshot&)> observer() {
    return [this](const roachlab::twin::TwinSnapshot& s) {
      std::lock_guard<std::mutex> lock(mutex_);
      entries_.push_back({Clock::now(), s.truth.crank_angle, s.truth.crank_rate});
    };
  }
  std::vector<Entry> between(Clock::time_point from, Clock::time_point to) const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Entry> out;
    for (const auto& e : entries_)
      if (e.at >= from && e.at < to)
        out.push_back(e);
    return out;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<Entry> entries_;
};

// Mean crank rate of both legs since `from` [rad/s]: crank travel over simulated time.
double mean_rate(const roachlab::sim::GroundTruth& from, const roachlab::sim::GroundTruth& to) {
  const double travel =
      to.crank_angle[0] - from.crank_angle[0] + to.crank_angle[1] - from.crank_angle[1];
  return travel / 2.0 / (to.time - from.time);
}

TEST(GatewayReconnect, DeviceVanishesAndReturns) {
  roachlab::dds::Participant participant(roachlab::test::loopback_config("reconnect", kDomain));
  roachlab::test::Collector<roach::RobotTelemetry> telemetry;
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto t = participant.create_reader(roachlab::dds::topics::kRobotTelemetry, telemetry.callback());
  auto s = participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());
  auto writer = participant.create_writer(roachlab::dds::topics::kMotorCommand);
  std::uint32_t seq = 0;
  auto send = [&](float rate) {
    roach::MotorCommand c;
    c.robot_id(1);
    c.sequence_number(++seq);
    c.issue_time_ns(roachlab::wall_now_ns());
    c.expiry_time_ns(c.issue_time_ns() + 200'000'000);
    c.mode(roach::DRIVE_VELOCITY);
    c.left_rate_hz(rate);
    c.right_rate_hz(rate);
    c.source("reconnect@test");
    writer->write(c);
  };
  // Commands at 20 Hz for `d` (or until `until` returns true).
  auto drive = [&](float rate, Clock::duration d, const std::function<bool()>& until = {}) {
    const auto end = Clock::now() + d;
    while (Clock::now() < end && !(until && until())) {
      send(rate);
      std::this_thread::sleep_for(50ms);
    }
  };

  roachlab::twin::TwinSettings cfg;
  cfg.radio_link = "/tmp/roachlab_reconnect_" + std::to_string(getpid()) + "/radio0";
  auto twin = std::make_unique<roachlab::twin::RealtimeTwin>(cfg);
  twin->start();
  ChildProcess gateway(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", cfg.radio_link}, kDomain));
  drive(kBeforeUnplug, 3s);
  const auto steady_before = twin->snapshot().truth;
  drive(kBeforeUnplug, 1s);
  const double rate_before = mean_rate(steady_before, twin->snapshot().truth);
  const std::size_t before = telemetry.size();
  ASSERT_GT(before, 10u) << "no telemetry before the unplug";
  std::printf("legs at %.1f rad/s before the unplug (setpoint %.1f)\n", rate_before,
              kBeforeUnplug * kTwoPi);
  EXPECT_NEAR(rate_before, kBeforeUnplug * kTwoPi, 0.25 * kBeforeUnplug * kTwoPi)
      << "the simulated legs do not follow the setpoint: the checks below would mean nothing";
  const std::uint32_t last_before_unplug = seq;

  twin.reset();  // unplugged: the pty and its link are gone
  drive(kWhileGone, 2s);
  const std::size_t while_gone = telemetry.size();
  const auto degraded = roachlab::test::latest_status(statuses.samples(), "radio_gateway");
  EXPECT_EQ(degraded.state(), roach::SERVICE_DEGRADED);
  EXPECT_NE(std::string(degraded.last_error()).find(cfg.radio_link), std::string::npos)
      << degraded.last_error();

  TruthLog truth;
  twin = std::make_unique<roachlab::twin::RealtimeTwin>(cfg);  // plugged back in
  twin->set_tick_observer(truth.observer());
  const auto returned = Clock::now();
  twin->start();
  // Pre-reconnection commands go on until the gateway has reopened the device and begun its
  // start-up sequence (the first frame reaches the robot); it retries every second.
  drive(kWhileGone, 3s, [&] { return twin->snapshot().radio.frames_in > 0; });
  ASSERT_GT(twin->snapshot().radio.frames_in, 0u) << "the gateway did not reopen the device";
  const std::uint32_t last_before_reconnect = seq;
  std::this_thread::sleep_for(1500ms);
  const auto resumed = Clock::now();
  drive(kAfterReturn, 1500ms);
  const auto steady_after = twin->snapshot().truth;
  drive(kAfterReturn, 1s);
  const double rate_after = mean_rate(steady_after, twin->snapshot().truth);
  const std::size_t after = telemetry.size();
  // Taken right after the last command (a status from 250 ms later would be the failsafe's).
  const auto final_status = roachlab::test::latest_status(statuses.samples(), "radio_gateway");
  gateway.kill(SIGTERM);
  EXPECT_EQ(gateway.wait(5s), 0);
  twin->stop();
  twin.reset();
  std::filesystem::remove_all(std::filesystem::path(cfg.radio_link).parent_path());

  EXPECT_LE(while_gone - before, 3u) << "telemetry while the device was gone";
  EXPECT_GT(after - while_gone, 15u) << "telemetry did not resume after the device returned";
  EXPECT_GE(roachlab::test::counter_of(final_status, "reconnects"), 1u);
  EXPECT_EQ(final_status.state(), roach::SERVICE_RUNNING);

  // Between the return and the first post-reconnection command the legs stay where they are:
  // the 7 rev/s commands 1..N (N = the last one sent before the start-up sequence) and the
  // 4 rev/s ones before them are not executed. Legs at rest move ~0.01 rad at under 0.1 rad/s
  // here; a gateway that kept its last command over the reconnection turned them 4.7 rad at up
  // to 38 rad/s (the 7 rev/s command until it timed out).
  const auto quiet = truth.between(returned, resumed);
  ASSERT_GT(quiet.size(), 1000u) << "too little ground truth from the returned twin";
  double travel = 0.0, peak = 0.0;
  for (const auto& e : quiet) {
    for (int leg = 0; leg < 2; ++leg) {
      travel = std::max(travel, std::abs(e.angle[leg] - quiet.front().angle[leg]));
      peak = std::max(peak, std::abs(e.rate[leg]));
    }
  }
  std::printf(
      "commands 1-%u at %.0f rev/s, %u-%u at %.0f rev/s before the reconnection; after it, "
      "until command %u: crank travel %.3f rad, peak crank rate %.2f rad/s\n",
      last_before_unplug, kBeforeUnplug, last_before_unplug + 1, last_before_reconnect, kWhileGone,
      last_before_reconnect + 1, travel, peak);
  EXPECT_LT(travel, 0.2) << "the legs moved after the reconnection before any new command";
  EXPECT_LT(peak, 3.0) << "a command from before the reconnection was executed";
  // Commands after the reconnection are executed.
  std::printf("legs at %.1f rad/s after the reconnection (setpoint %.1f)\n", rate_after,
              kAfterReturn * kTwoPi);
  EXPECT_NEAR(rate_after, kAfterReturn * kTwoPi, 0.25 * kAfterReturn * kTwoPi);
}

}  // namespace
