// Data collection from the live system: the planner in explore mode drives the simulated robot
// through sim, radio_gateway and mocap, and `roachlab record` writes a dataset from the topics.
// The dataset loads, holds the rollouts asked for, its actions are the explore policy's, the robot
// moved, and at every step the recorded velocity agrees with the recorded positions.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/data/dataset.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 83;

TEST(Recorder, ExploreModeDataFromLiveTopics) {
  const std::string port = std::to_string(20000 + (getpid() + 13) % 20000);
  const std::string dir = "/tmp/roachlab_recorder_test_" + std::to_string(getpid());
  std::filesystem::remove_all(dir);
  auto with = [](std::vector<std::string> v) {
    return roachlab::test::service_argv(std::move(v), kDomain);
  };
  ChildProcess sim(with({SIM_PATH, "--seed", "3", "--radio-link", dir + "/radio0", "--natnet-port",
                         port, "--camera-rate", "0"}));
  std::this_thread::sleep_for(1s);
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", dir + "/radio0"}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  ChildProcess planner(with({PLANNER_PATH, "--planner", "explore"}));
  std::this_thread::sleep_for(1500ms);
  ChildProcess recorder(with({ROACHLAB_PATH, "record", "--out", dir + "/data", "--rollouts", "2",
                              "--steps", "20", "--terrain", "carpet"}));
  EXPECT_EQ(recorder.wait(30s), 0);
  // A recorder killed mid-rollout leaves trailing rows; `record --append` repairs the folder and
  // continues it with new rollout ids (issue 18: the folder was refused).
  {
    ChildProcess killed(with({ROACHLAB_PATH, "record", "--out", dir + "/data", "--append",
                              "--rollouts", "1", "--steps", "200", "--terrain", "carpet"}));
    std::this_thread::sleep_for(2500ms);
    killed.kill(SIGKILL);
    killed.wait(5s);
    ChildProcess again(with({ROACHLAB_PATH, "record", "--out", dir + "/data", "--append",
                             "--rollouts", "1", "--steps", "10", "--terrain", "carpet"}));
    EXPECT_EQ(again.wait(30s), 0);
    const auto more = roachlab::data::load_dataset(dir + "/data");
    EXPECT_EQ(more.size(), 50u);
    EXPECT_EQ(roachlab::data::rollout_ids(more).size(), 3u);
    EXPECT_EQ(more.rollout.back(), 2);
  }
  for (ChildProcess* p : {&planner, &mocap, &gateway, &sim}) {
    p->kill(SIGTERM);
    EXPECT_EQ(p->wait(5s), 0);
  }

  const auto ds = roachlab::data::load_dataset(dir + "/data");
  ASSERT_EQ(ds.size(), 50u);  // 2 x 20 steps, then 10 appended after the repair
  EXPECT_EQ(roachlab::data::rollout_ids(ds).size(), 3u);
  int driving = 0;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    EXPECT_EQ(ds.terrain[i], 0);
    const auto& a = ds.actions[i];
    if (a[0] != 0.0 || a[1] != 0.0) {
      ++driving;
      EXPECT_GE(a[0], 2.0 - 1e-6);  // the explore policy's 2..9 rev/s
      EXPECT_LE(a[0], 9.0 + 1e-6);
    }
  }
  EXPECT_GT(driving, 30);
  // The robot moved.
  const auto& first = ds.states.front();
  const auto& last = ds.states[19];
  EXPECT_GT(std::hypot(last[0] - first[0], last[1] - first[1]), 0.2);
  double speed = 0;
  for (std::size_t i = 1; i < 20; ++i)
    speed += std::hypot(ds.states[i][3], ds.states[i][4]) / 19;
  EXPECT_GT(speed, 0.1);
  EXPECT_LT(speed, 1.0);
  // The recorded velocities agree with the recorded positions, step by step. The state assembly
  // (common/state) stores the pose's world-frame position and, as the velocity, that position's
  // change since the previous tick's pose divided by the two poses' time difference (world frame
  // too: no rotation between the two). So between consecutive rows of a rollout the position
  // change is the velocity times ONE positive factor, the same for x, y and z, up to rounding;
  // and that factor (the pose interval) differs from the rows' interval (the recorder's tick
  // times) only by the change of the pose's age at the tick: 0 to one mocap period (8.3 ms at
  // 120 Hz) plus the DDS delivery jitter, bounded here at 30 ms of the 100 ms step.
  int checked = 0;
  double worst_dt = 0.0;
  for (std::size_t i = 1; i < ds.size(); ++i) {
    if (ds.rollout[i] != ds.rollout[i - 1] || ds.step[i] != ds.step[i - 1] + 1)
      continue;
    const auto& a = ds.states[i - 1];
    const auto& b = ds.states[i];
    const std::array<double, 3> dp = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const std::array<double, 3> v = {b[3], b[4], b[5]};
    const double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    const double row_dt = ds.t[i] - ds.t[i - 1];
    if (vv < 1e-12) {  // the same pose at both ticks: no velocity, no movement
      EXPECT_LT(std::hypot(dp[0], dp[1], dp[2]), 1e-9) << "row " << i << ": moved, no velocity";
      continue;
    }
    const double pose_dt = (dp[0] * v[0] + dp[1] * v[1] + dp[2] * v[2]) / vv;
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(dp[k], pose_dt * v[k], 1e-9)
          << "row " << i << " axis " << k << ": velocity " << v[k] << " m/s, position change "
          << dp[k] << " m over " << pose_dt << " s";
    }
    EXPECT_NEAR(pose_dt, row_dt, 0.03) << "row " << i << ": the velocity's time base";
    worst_dt = std::max(worst_dt, std::abs(pose_dt - row_dt));
    ++checked;
  }
  std::printf(
      "%d steps: velocity = position change / pose interval, which differs from the row "
      "interval by at most %.1f ms\n",
      checked, worst_dt * 1e3);
  EXPECT_GE(checked, 40);  // 50 rows in 3 rollouts, less each rollout's first row
  std::filesystem::remove_all(dir);
}

}  // namespace
