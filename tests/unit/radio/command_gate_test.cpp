// The gateway's safety logic: the robot never keeps executing a stale, expired, foreign or
// malformed command, and setpoints are clamped.
#include "roachlab/radio/command_gate.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace {

using roachlab::radio::Action;
using roachlab::radio::CommandGate;
using roachlab::radio::GateSettings;
using roachlab::radio::Rejection;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kWall0 = 1'800'000'000'000'000'000LL;
constexpr std::int64_t kMono0 = 5'000'000'000LL;

roach::MotorCommand command(std::uint32_t seq, std::int64_t issue_wall, double l = 5.0,
                            double r = 6.0, roach::DriveMode mode = roach::DRIVE_VELOCITY) {
  roach::MotorCommand c;
  c.robot_id(1);
  c.sequence_number(seq);
  c.issue_time_ns(issue_wall);
  c.expiry_time_ns(issue_wall + 200 * kMs);
  c.mode(mode);
  c.left_rate_hz(static_cast<float>(l));
  c.right_rate_hz(static_cast<float>(r));
  c.left_pwm(static_cast<float>(l));
  c.right_pwm(static_cast<float>(r));
  c.source("planner@c");
  return c;
}

TEST(CommandGate, NothingReceivedMeansFailsafe) {
  CommandGate gate;
  const auto d = gate.decide(kWall0, kMono0);
  EXPECT_EQ(d.action, Action::kFailsafe);
  EXPECT_EQ(d.left, 0.0);
  EXPECT_EQ(d.right, 0.0);
}

TEST(CommandGate, ValidCommandDrives) {
  CommandGate gate;
  EXPECT_EQ(gate.offer(command(1, kWall0), kWall0 + 2 * kMs, kMono0), Rejection::kNone);
  const auto d = gate.decide(kWall0 + 3 * kMs, kMono0 + kMs);
  EXPECT_EQ(d.action, Action::kDrive);
  EXPECT_EQ(d.mode, roach::DRIVE_VELOCITY);
  EXPECT_DOUBLE_EQ(d.left, 5.0);
  EXPECT_DOUBLE_EQ(d.right, 6.0);
  EXPECT_FALSE(d.clamped);
  EXPECT_EQ(d.sequence, 1u);
  // Expiry (issue + 200 ms) comes before the 250 ms timeout: wake up at expiry.
  EXPECT_EQ(d.valid_until_mono_ns, kMono0 + kMs + (200 - 3) * kMs);
  EXPECT_EQ(gate.decide(kWall0 + 200 * kMs, kMono0 + 198 * kMs).action, Action::kFailsafe);
}

TEST(CommandGate, SilenceLongerThanTheTimeoutStopsTheLegs) {
  GateSettings cfg;
  cfg.timeout_ns = 250 * kMs;
  CommandGate gate(cfg);
  auto c = command(1, kWall0);
  c.expiry_time_ns(kWall0 + 10'000 * kMs);  // a long expiry must not keep it alive
  gate.offer(c, kWall0, kMono0);
  EXPECT_EQ(gate.decide(kWall0 + 249 * kMs, kMono0 + 249 * kMs).action, Action::kDrive);
  const auto d = gate.decide(kWall0 + 251 * kMs, kMono0 + 251 * kMs);
  EXPECT_EQ(d.action, Action::kFailsafe);
  EXPECT_NE(d.reason.find("no valid command"), std::string::npos) << d.reason;
}

TEST(CommandGate, ExpiredCommandIsNotExecutedEvenWithinTheTimeout) {
  CommandGate gate;
  auto c = command(1, kWall0);
  c.expiry_time_ns(kWall0 + 50 * kMs);
  gate.offer(c, kWall0, kMono0);
  EXPECT_EQ(gate.decide(kWall0 + 49 * kMs, kMono0 + 49 * kMs).action, Action::kDrive);
  const auto d = gate.decide(kWall0 + 50 * kMs, kMono0 + 50 * kMs);
  EXPECT_EQ(d.action, Action::kFailsafe);
  EXPECT_NE(d.reason.find("expired"), std::string::npos);
}

TEST(CommandGate, LostLivelinessStopsAndRecoveryResumes) {
  CommandGate gate;
  gate.offer(command(1, kWall0), kWall0, kMono0);
  gate.set_writer_alive(false);
  EXPECT_EQ(gate.decide(kWall0 + kMs, kMono0 + kMs).action, Action::kFailsafe);
  gate.set_writer_alive(true);
  EXPECT_EQ(gate.decide(kWall0 + kMs, kMono0 + kMs).action, Action::kDrive);
}

TEST(CommandGate, RejectsBadCommandsAndKeepsTheLastGoodOne) {
  CommandGate gate;
  ASSERT_EQ(gate.offer(command(5, kWall0), kWall0, kMono0), Rejection::kNone);

  auto other = command(6, kWall0 + kMs);
  other.robot_id(2);
  EXPECT_EQ(gate.offer(other, kWall0 + kMs, kMono0 + kMs), Rejection::kOtherRobot);

  auto expired = command(7, kWall0 - 500 * kMs);
  EXPECT_EQ(gate.offer(expired, kWall0 + kMs, kMono0 + kMs), Rejection::kExpired);

  auto future = command(8, kWall0 + 5000 * kMs);
  EXPECT_EQ(gate.offer(future, kWall0, kMono0), Rejection::kFromTheFuture);

  auto nan = command(9, kWall0 + kMs, std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(gate.offer(nan, kWall0 + kMs, kMono0), Rejection::kNotFinite);
  auto inf = command(9, kWall0 + kMs, 1.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(gate.offer(inf, kWall0 + kMs, kMono0), Rejection::kNotFinite);

  auto replay = command(4, kWall0 - kMs);
  EXPECT_EQ(gate.offer(replay, kWall0 + kMs, kMono0 + kMs), Rejection::kOutOfOrder);

  auto bad_mode = command(10, kWall0 + kMs);
  bad_mode.mode(static_cast<roach::DriveMode>(7));
  EXPECT_EQ(gate.offer(bad_mode, kWall0 + kMs, kMono0 + kMs), Rejection::kBadMode);

  const auto d = gate.decide(kWall0 + 2 * kMs, kMono0 + 2 * kMs);
  EXPECT_EQ(d.action, Action::kDrive);
  EXPECT_EQ(d.sequence, 5u);
}

TEST(CommandGate, RestartedPlannerWithLowerSequenceButLaterIssueTimeIsAccepted) {
  CommandGate gate;
  gate.offer(command(900, kWall0), kWall0, kMono0);
  EXPECT_EQ(gate.offer(command(0, kWall0 + 3000 * kMs), kWall0 + 3000 * kMs, kMono0),
            Rejection::kNone);
}

TEST(CommandGate, SetpointsAreClampedToTheConfiguredLimits) {
  GateSettings cfg;
  cfg.max_rate_hz = 10.0;
  cfg.max_pwm = 0.5;
  CommandGate gate(cfg);
  gate.offer(command(1, kWall0, 25.0, -30.0), kWall0, kMono0);
  auto d = gate.decide(kWall0, kMono0);
  EXPECT_TRUE(d.clamped);
  EXPECT_DOUBLE_EQ(d.left, 10.0);
  EXPECT_DOUBLE_EQ(d.right, -10.0);
  gate.offer(command(2, kWall0 + kMs, 0.9, 0.2, roach::DRIVE_PWM), kWall0 + kMs, kMono0);
  d = gate.decide(kWall0 + kMs, kMono0);
  EXPECT_EQ(d.mode, roach::DRIVE_PWM);
  EXPECT_DOUBLE_EQ(d.left, 0.5);
  EXPECT_NEAR(d.right, 0.2, 1e-6);
}

TEST(CommandGate, StopModeStopsTheMotorsAndStaysStopped) {
  CommandGate gate;
  gate.offer(command(1, kWall0, 5, 5, roach::DRIVE_STOP), kWall0, kMono0);
  EXPECT_EQ(gate.decide(kWall0, kMono0).action, Action::kStop);
  // Neither expiry nor silence turns a stop into anything else.
  EXPECT_EQ(gate.decide(kWall0 + 5000 * kMs, kMono0 + 5000 * kMs).action, Action::kStop);
}

}  // namespace

namespace {
using roachlab::radio::WriterTracker;
}  // namespace

// Commands are ordered per writer (its GUID), never across writers by their self-declared issue
// time: a writer whose clock runs 0.9 s ahead does not lock the planner out (issue 18), and a
// hot standby that takes over is accepted at once. Which writer delivers is DDS's ownership.
TEST(CommandGate, OrdersCommandsPerWriterOnly) {
  CommandGate gate;
  ASSERT_EQ(gate.offer(command(10, kWall0 + 900 * kMs), kWall0, kMono0, "rogue"), Rejection::kNone);
  EXPECT_EQ(gate.offer(command(11, kWall0), kWall0, kMono0 + kMs, "planner"), Rejection::kNone);
  EXPECT_EQ(gate.decide(kWall0 + kMs, kMono0 + kMs).sequence, 11u);
  // The same writer still may not go back.
  EXPECT_EQ(gate.offer(command(10, kWall0 - kMs), kWall0, kMono0 + 2 * kMs, "planner"),
            Rejection::kOutOfOrder);
  // Without a writer id the self-declared source is the identity (both "planner@c" here).
  CommandGate legacy;
  ASSERT_EQ(legacy.offer(command(5, kWall0), kWall0, kMono0), Rejection::kNone);
  EXPECT_EQ(legacy.offer(command(4, kWall0 - kMs), kWall0, kMono0), Rejection::kOutOfOrder);
}

TEST(CommandGate, WriterTrackerCountsWritersHeardWithinItsWindow) {
  WriterTracker t(1000 * kMs);
  t.saw("a", kMono0);
  EXPECT_EQ(t.active(kMono0), 1);
  t.saw("b", kMono0 + 500 * kMs);
  t.saw("a", kMono0 + 600 * kMs);
  EXPECT_EQ(t.active(kMono0 + 700 * kMs), 2);
  EXPECT_EQ(t.active(kMono0 + 1550 * kMs), 1);  // b last heard 1.05 s ago
  EXPECT_EQ(t.active(kMono0 + 1700 * kMs), 0);
  EXPECT_EQ(t.total(), 2u);
  // Writers silent for a minute are forgotten.
  t.saw("c", kMono0 + 70'000 * kMs);
  EXPECT_EQ(t.total(), 1u);
}
