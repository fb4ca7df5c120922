// The radio_gateway binary against the simulator twin's emulated robot radio (a real
// pseudo-terminal), commanded over DDS by the `roachlab drive` binary:
//  * telemetry from the simulated robot comes out as RobotTelemetry, consistent with the sim;
//  * killing the commanding process (SIGKILL, no goodbye) stops the robot's legs within 300 ms;
//  * while a planner commands STOP, telemetry keeps coming (a planner waits for telemetry before
//    it drives, so a gateway that went quiet when stopped could never be restarted).
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/twin/realtime_twin.hpp"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
using roachlab::test::ChildProcess;

constexpr int kDomain = 76;

// Waits up to `limit` for the left legs to turn faster than `rate` [rad/s]; true if they did.
bool wait_walking(roachlab::twin::RealtimeTwin& twin, double rate, std::chrono::seconds limit) {
  const auto give_up = Clock::now() + limit;
  while (Clock::now() < give_up && twin.snapshot().truth.crank_rate[0] < rate)
    std::this_thread::sleep_for(5ms);
  return twin.snapshot().truth.crank_rate[0] >= rate;
}

// The first moment within `limit` after `from` at which both legs turn slower than 3 rad/s
// (time_point{} if they never did).
Clock::time_point wait_stopped(roachlab::twin::RealtimeTwin& twin, Clock::time_point from,
                               std::chrono::seconds limit) {
  while (Clock::now() - from < limit) {
    const auto truth = twin.snapshot().truth;
    if (std::abs(truth.crank_rate[0]) < 3.0 && std::abs(truth.crank_rate[1]) < 3.0)
      return Clock::now();
    std::this_thread::sleep_for(1ms);
  }
  return {};
}

TEST(GatewayFailsafe, KillingTheCommanderStopsTheLegsWithin300ms) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 3;
  cfg.radio_link = "/tmp/roachlab_failsafe_test_" + std::to_string(getpid()) + "/radio0";
  roachlab::twin::RealtimeTwin twin(cfg);
  twin.start();

  // Telemetry as another service would see it.
  roachlab::dds::Participant participant(roachlab::test::loopback_config("failsafe_test", kDomain));
  std::atomic<int> telemetry{0};
  std::atomic<double> last_rate{0.0};
  auto reader = participant.create_reader(
      roachlab::dds::topics::kRobotTelemetry,
      [&](const roach::RobotTelemetry& t, const roachlab::dds::SampleMeta&) {
        ++telemetry;
        last_rate = t.crank_rate_left_rad_s();
      });

  ChildProcess gateway(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", twin.radio_device()}, kDomain));
  ChildProcess commander(
      roachlab::test::service_argv({ROACHLAB_PATH, "drive", "--left", "6", "--right", "6",
                                    "--duration", "60", "--wait-ms", "15000"},
                                   kDomain));

  // Wait until the legs turn at close to 6 rev/s (~38 rad/s).
  ASSERT_TRUE(wait_walking(twin, 25.0, 20s)) << "robot never started walking";
  std::this_thread::sleep_for(1500ms);  // steady walking
  EXPECT_GE(telemetry.load(), 10) << "no RobotTelemetry from the gateway";
  EXPECT_GT(last_rate.load(), 20.0) << "telemetry crank rate does not match the simulated robot";

  const auto killed = Clock::now();
  commander.kill(SIGKILL);
  const Clock::time_point stopped = wait_stopped(twin, killed, 2s);
  ASSERT_NE(stopped, Clock::time_point{}) << "legs still turning 2 s after the commander died";
  const double ms = std::chrono::duration<double, std::milli>(stopped - killed).count();
  std::printf("legs stopped %.0f ms after the commander was killed\n", ms);
  EXPECT_LE(ms, 300.0);

  gateway.kill(SIGTERM);
  EXPECT_EQ(gateway.wait(5s), 0) << "gateway did not exit cleanly on SIGTERM";
  twin.stop();
}

TEST(GatewayFailsafe, TelemetryKeepsFlowingWhileStoppedByThePlanner) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 4;
  cfg.radio_link = "/tmp/roachlab_failsafe_stop_test_" + std::to_string(getpid()) + "/radio0";
  roachlab::twin::RealtimeTwin twin(cfg);
  twin.start();
  roachlab::dds::Participant participant(roachlab::test::loopback_config("stop_test", kDomain));
  std::atomic<int> telemetry{0};
  auto reader = participant.create_reader(
      roachlab::dds::topics::kRobotTelemetry,
      [&](const roach::RobotTelemetry&, const roachlab::dds::SampleMeta&) { ++telemetry; });
  auto writer = participant.create_writer(roachlab::dds::topics::kMotorCommand);
  ChildProcess gateway(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", twin.radio_device()}, kDomain));
  std::uint32_t seq = 0;
  auto send = [&](roach::DriveMode mode, float rate) {
    roach::MotorCommand c;
    c.robot_id(1);
    c.sequence_number(++seq);
    c.issue_time_ns(roachlab::wall_now_ns());
    c.expiry_time_ns(c.issue_time_ns() + 200'000'000);
    c.mode(mode);
    c.left_rate_hz(rate);
    c.right_rate_hz(rate);
    c.source("stop_test@test");
    writer->write(c);
  };
  // Drive for 3 s (the gateway needs a moment to open the link), then STOP at 10 Hz for 2 s.
  for (int i = 0; i < 30; ++i) {
    send(roach::DRIVE_VELOCITY, 5.0F);
    std::this_thread::sleep_for(100ms);
  }
  ASSERT_GT(telemetry.load(), 5) << "no telemetry while driving";
  for (int i = 0; i < 5; ++i) {  // let the stop take effect
    send(roach::DRIVE_STOP, 0.0F);
    std::this_thread::sleep_for(100ms);
  }
  const int before = telemetry.load();
  for (int i = 0; i < 20; ++i) {
    send(roach::DRIVE_STOP, 0.0F);
    std::this_thread::sleep_for(100ms);
  }
  const int while_stopped = telemetry.load() - before;
  std::printf("%d telemetry samples in 2 s of STOP commands\n", while_stopped);
  EXPECT_GE(while_stopped, 10);
  const auto truth = twin.snapshot().truth;
  EXPECT_LT(std::abs(truth.crank_rate[0]), 3.0) << "legs turn while stopped";
  EXPECT_LT(std::abs(truth.crank_rate[1]), 3.0);
  gateway.kill(SIGTERM);
  EXPECT_EQ(gateway.wait(5s), 0);
  twin.stop();
}

// The robot has no watchdog: a gateway killed with -9 leaves the legs at their last setpoint.
// A gateway that starts stops them before anything else (before its DDS participant and the
// start-up exchanges), so deploy's restart of a dead gateway also stops a runaway robot.
TEST(GatewayFailsafe, AStartingGatewayStopsLegsADeadOneLeftRunning) {
  roachlab::twin::TwinSettings cfg;
  cfg.seed = 5;
  cfg.radio_link = "/tmp/roachlab_failsafe_restart_test_" + std::to_string(getpid()) + "/radio0";
  roachlab::twin::RealtimeTwin twin(cfg);
  twin.start();
  ChildProcess first(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", twin.radio_device()}, kDomain));
  ChildProcess commander(
      roachlab::test::service_argv({ROACHLAB_PATH, "drive", "--left", "6", "--right", "6",
                                    "--duration", "60", "--wait-ms", "15000"},
                                   kDomain));
  ASSERT_TRUE(wait_walking(twin, 25.0, 20s)) << "robot never started walking";
  first.kill(SIGKILL);
  first.wait(5s);
  commander.kill(SIGKILL);
  commander.wait(5s);
  std::this_thread::sleep_for(1s);
  double running = 0.0;  // mean over 100 ms: one reading swings with the gait
  for (int i = 0; i < 20; ++i) {
    running += std::abs(twin.snapshot().truth.crank_rate[0]) / 20.0;
    std::this_thread::sleep_for(5ms);
  }
  ASSERT_GT(running, 15.0)
      << "the legs stopped without a gateway (the twin's firmware should keep the setpoint)";

  const auto started = Clock::now();
  ChildProcess second(
      roachlab::test::service_argv({RADIO_GATEWAY_PATH, "--device", twin.radio_device()}, kDomain));
  const Clock::time_point stopped = wait_stopped(twin, started, 3s);
  ASSERT_NE(stopped, Clock::time_point{}) << "legs still turning 3 s after a gateway started";
  const double ms = std::chrono::duration<double, std::milli>(stopped - started).count();
  std::printf("legs stopped %.0f ms after a new gateway was started\n", ms);
  EXPECT_LE(ms, 500.0);
  second.kill(SIGTERM);
  EXPECT_EQ(second.wait(5s), 0);
  twin.stop();
}

}  // namespace
