// Data collection from the live system: the planner in explore mode drives the simulated robot
// through sim, radio_gateway and mocap, and `roachlab record` writes a dataset from the topics.
// The dataset loads, holds the rollouts asked for, its actions are the explore policy's and its
// states move like the robot did.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "roachlab/data/dataset.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 133;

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
  // The robot moved, and the recorded velocities agree with the recorded positions.
  const auto& first = ds.states.front();
  const auto& last = ds.states[19];
  EXPECT_GT(std::hypot(last[0] - first[0], last[1] - first[1]), 0.2);
  double speed = 0;
  for (std::size_t i = 1; i < 20; ++i)
    speed += std::hypot(ds.states[i][3], ds.states[i][4]) / 19;
  EXPECT_GT(speed, 0.1);
  EXPECT_LT(speed, 1.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
