// The whole control loop over DDS as separate processes: sim, radio_gateway, mocap and the
// planner (differential-drive mode, straight path) on one loopback domain. The planner commands
// at 10 Hz with expiries, evenly spaced (also after the planner process was frozen for longer
// than a period), the robot walks along the path, and the planner stops it and says why when the
// mocap goes away.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <thread>

#include "harness.hpp"
#include "process.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 81;

TEST(PlannerLoop, DifferentialDriveFollowsTheStraightPathOverDds) {
  roachlab::dds::Participant participant(roachlab::test::loopback_config("loop_test", kDomain));
  roachlab::test::Collector<roach::MotorCommand> commands;
  roachlab::test::Collector<roach::PlannerStatus> status;
  roachlab::test::Collector<roach::SimGroundTruth> truth;
  roachlab::test::Collector<roach::ServiceStatus> services;
  auto c = participant.create_reader(roachlab::dds::topics::kMotorCommand, commands.callback());
  auto s = participant.create_reader(roachlab::dds::topics::kPlannerStatus, status.callback());
  auto g = participant.create_reader(roachlab::dds::topics::kSimGroundTruth, truth.callback());
  auto v = participant.create_reader(roachlab::dds::topics::kServiceStatus, services.callback());

  const std::string port = std::to_string(20000 + (getpid() + 7) % 20000);
  const std::string link = "/tmp/roachlab_loop_test_" + std::to_string(getpid()) + "/radio0";
  auto with = [](std::vector<std::string> argv) {
    return roachlab::test::service_argv(std::move(argv), kDomain);
  };
  ChildProcess sim(with({SIM_PATH, "--seed", "2", "--radio-link", link, "--natnet-port", port,
                         "--camera-rate", "0", "--ground-truth-rate", "20"}));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", link}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  std::this_thread::sleep_for(1500ms);
  ChildProcess planner(with({PLANNER_PATH, "--planner", "diff", "--path", "straight"}));
  std::this_thread::sleep_for(6s);
  const auto during = truth.samples();
  // Freeze the planner for 450 ms (4 ticks pass): it must plan once for the newest tick, not
  // catch up with a burst of back-to-back commands.
  planner.kill(SIGSTOP);
  std::this_thread::sleep_for(450ms);
  planner.kill(SIGCONT);
  std::this_thread::sleep_for(1s);
  // Take the mocap away: the planner must stop the robot and report the stale pose.
  mocap.kill(SIGKILL);
  std::this_thread::sleep_for(1500ms);
  for (ChildProcess* p : {&planner, &gateway, &sim}) {
    p->kill(SIGTERM);
    EXPECT_EQ(p->wait(5s), 0);
  }
  std::this_thread::sleep_for(200ms);

  const auto cmds = commands.samples();
  ASSERT_GT(cmds.size(), 50u);
  int driving = 0;
  for (std::size_t i = 1; i < cmds.size(); ++i) {
    EXPECT_GT(cmds[i].expiry_time_ns(), cmds[i].issue_time_ns());
    if (cmds[i].mode() == roach::DRIVE_VELOCITY)
      ++driving;
  }
  EXPECT_GT(driving, 40);
  // Evenly spaced: no two commands closer than half a period (the final shutdown stop aside),
  // and one gap of about the freeze.
  double longest_ms = 0.0;
  for (std::size_t i = 1; i + 1 < cmds.size(); ++i) {
    const double gap_ms = (cmds[i].issue_time_ns() - cmds[i - 1].issue_time_ns()) * 1e-6;
    EXPECT_GT(gap_ms, 50.0) << "commands " << i - 1 << " and " << i;
    longest_ms = std::max(longest_ms, gap_ms);
  }
  EXPECT_GT(longest_ms, 400.0);
  const auto final_status = roachlab::test::latest_status(services.samples(), "planner");
  EXPECT_EQ(final_status.state(), roach::SERVICE_STOPPING);
  std::printf(
      "longest gap %.0f ms (the freeze); skipped ticks %llu, stale commands dropped %llu\n",
      longest_ms,
      static_cast<unsigned long long>(roachlab::test::counter_of(final_status, "skipped_ticks")),
      static_cast<unsigned long long>(
          roachlab::test::counter_of(final_status, "stale_commands_dropped")));
  EXPECT_GE(roachlab::test::counter_of(final_status, "skipped_ticks"), 3u);
  ASSERT_GT(during.size(), 20u);
  // Walked forward along the path (the path starts at the start pose, heading along its yaw).
  const auto& a = during.front();
  const auto& b = during.back();
  const double walked =
      std::hypot(b.position_m().x() - a.position_m().x(), b.position_m().y() - a.position_m().y());
  std::printf("walked %.2f m under the planner; %zu commands (%d driving)\n", walked, cmds.size(),
              driving);
  EXPECT_GT(walked, 0.5);
  // After the mocap died: stopped, with the reason.
  const auto st = status.samples();
  ASSERT_FALSE(st.empty());
  EXPECT_FALSE(st.back().active());
  EXPECT_EQ(std::string(st.back().stop_reason()), "pose older than 200 ms");
  EXPECT_EQ(cmds.back().mode(), roach::DRIVE_STOP);
}

}  // namespace
