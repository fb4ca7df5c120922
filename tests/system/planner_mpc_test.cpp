// The default planner (MPPI, its tuned settings) in MPC mode over DDS, in the default test run:
// a small plain model trained by the roachlab binary on simulated carpet data, then sim,
// radio_gateway, mocap and the planner as separate processes for 8 s of the straight path.
// Asserts: the planner names itself mppi and runs both of its iterations with every candidate
// on at least 3 in 4 steps (an idle machine: all); velocity commands leave at 10 Hz with every gap inside the 120 ms command
// deadline once driving; the robot progresses along the path and stays near it; the planner's
// own deadline counter is 0. (The 60 s soak with the paper's 2 x 500 model is label "long".)
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "harness.hpp"
#include "process.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
using roachlab::test::counter_of;
constexpr int kDomain = 87;

TEST(PlannerMpc, DefaultPlannerFollowsTheStraightPathOverDdsOnTime) {
  const std::string dir = "/tmp/roachlab_mpc_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    ChildProcess collect({ROACHLAB_PATH, "collect", "--terrain", "carpet", "--rollouts", "80",
                          "--out", dir + "/data"});
    ASSERT_EQ(collect.wait(120s), 0);
    ChildProcess train({ROACHLAB_PATH, "train", "--data", dir + "/data", "--model", "plain",
                        "--epochs", "25", "--out", dir + "/plain.model"},
                       ChildProcess::Output::kCaptureStdout);
    train.read_all_stdout();
    ASSERT_EQ(train.wait(120s), 0);
  }
  roachlab::dds::Participant participant(roachlab::test::loopback_config("mpc", kDomain));
  roachlab::test::Collector<roach::MotorCommand> commands;
  roachlab::test::Collector<roach::PlannerStatus> status;
  roachlab::test::Collector<roach::SimGroundTruth> truth;
  roachlab::test::Collector<roach::ServiceStatus> services;
  auto c = participant.create_reader(roachlab::dds::topics::kMotorCommand, commands.callback());
  auto s = participant.create_reader(roachlab::dds::topics::kPlannerStatus, status.callback());
  auto g = participant.create_reader(roachlab::dds::topics::kSimGroundTruth, truth.callback());
  auto v = participant.create_reader(roachlab::dds::topics::kServiceStatus, services.callback());
  const std::string port = std::to_string(20000 + (getpid() + 29) % 20000);
  auto with = [](std::vector<std::string> argv) {
    return roachlab::test::service_argv(std::move(argv), kDomain);
  };
  ChildProcess sim(with({SIM_PATH, "--seed", "3", "--radio-link", dir + "/radio0", "--natnet-port",
                         port, "--camera-rate", "0", "--ground-truth-rate", "20"}));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", dir + "/radio0"}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  std::this_thread::sleep_for(1500ms);
  ChildProcess planner(with({PLANNER_PATH, "--model", dir + "/plain.model", "--path", "straight"}));
  std::this_thread::sleep_for(8s);
  planner.kill(SIGTERM);
  EXPECT_EQ(planner.wait(5s), 0);
  std::this_thread::sleep_for(200ms);
  const auto pl = roachlab::test::latest_status(services.samples(), "planner");
  for (ChildProcess* p : {&mocap, &gateway, &sim}) {
    p->kill(SIGTERM);
    EXPECT_EQ(p->wait(5s), 0);
  }

  // The planner's steps: mppi, two iterations, all candidates on (nearly) every step.
  std::size_t active = 0, full = 0;
  for (const auto& st : status.samples()) {
    if (!st.active())
      continue;
    ++active;
    EXPECT_EQ(st.planner(), "mppi");
    EXPECT_EQ(st.mode(), roach::PLANNER_MPC);
    EXPECT_GE(st.iterations(), 1u);
    EXPECT_FALSE(st.predicted_trajectory().empty());
    if (st.iterations() == 2 && st.candidates() == st.candidates_planned())
      ++full;
  }
  EXPECT_GT(active, 50u);
  EXPECT_GE(full * 4, active * 3) << full << " of " << active << " steps unbudgeted";

  // Velocity commands on time: from the first velocity command on, every gap <= 120 ms.
  const auto cmds = commands.samples();
  std::size_t first = 0;
  while (first < cmds.size() && cmds[first].mode() != roach::DRIVE_VELOCITY)
    ++first;
  ASSERT_LT(first + 50, cmds.size());
  double longest_ms = 0.0;
  for (std::size_t i = first + 1; i + 1 < cmds.size(); ++i)
    longest_ms =
        std::max(longest_ms, (cmds[i].issue_time_ns() - cmds[i - 1].issue_time_ns()) * 1e-6);
  EXPECT_LE(longest_ms, 120.0);
  EXPECT_EQ(counter_of(pl, "offered_deadline_misses"), 0u);

  // The robot walked along +x (the straight path from its start pose) and stayed near the line.
  const auto gt = truth.samples();
  ASSERT_GT(gt.size(), 20u);
  const auto& a = gt.front();
  const auto& b = gt.back();
  const double yaw0 = 2.0 * std::atan2(a.orientation().z(), a.orientation().w());
  const double dx = b.position_m().x() - a.position_m().x();
  const double dy = b.position_m().y() - a.position_m().y();
  const double along = dx * std::cos(yaw0) + dy * std::sin(yaw0);
  const double across = -dx * std::sin(yaw0) + dy * std::cos(yaw0);
  EXPECT_GT(along, 1.0);
  EXPECT_LT(std::abs(across), 0.3);
  std::printf(
      "mppi over DDS: %zu active steps (%zu unbudgeted), longest command gap %.1f ms, "
      "walked %.2f m along the path, %.2f m across\n",
      active, full, longest_ms, along, across);
  std::filesystem::remove_all(dir);
}

}  // namespace
