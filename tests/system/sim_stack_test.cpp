// The lab stack as separate processes on the simulator, exactly as deploy starts it: sim (radio
// pty + NatNet server + camera), radio_gateway, mocap, and `roachlab drive` commanding 5 rev/s
// for 3 s. The robot walks; the mocap's poses match the simulator's ground truth; telemetry and
// camera images arrive at their rates; the gateway stops the robot when the commands stop.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "harness.hpp"
#include "process.hpp"

namespace {

using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 78;

TEST(SimStack, SimGatewayMocapAndDriveAsSeparateProcesses) {
  const std::string port = std::to_string(20000 + getpid() % 20000);
  const std::string link = "/tmp/roachlab_stack_test_" + std::to_string(getpid()) + "/radio0";
  auto with = [](std::vector<std::string> v) {
    return roachlab::test::service_argv(std::move(v), kDomain);
  };
  roachlab::dds::Participant participant(roachlab::test::loopback_config("stack_test", kDomain));
  std::mutex m;
  roach::SimGroundTruth truth;
  std::vector<std::pair<roach::RigidBodyPose, roach::SimGroundTruth>> pairs;
  std::atomic<int> truths{0}, telemetry{0}, images{0};
  auto truth_reader = participant.create_reader(
      roachlab::dds::topics::kSimGroundTruth,
      [&](const roach::SimGroundTruth& g, const roachlab::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(m);
        truth = g;
        ++truths;
      });
  auto pose_reader = participant.create_reader(
      roachlab::dds::topics::kRigidBodyPose,
      [&](const roach::RigidBodyPose& p, const roachlab::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(m);
        if (truths > 0)
          pairs.emplace_back(p, truth);
      });
  auto tele_reader = participant.create_reader(
      roachlab::dds::topics::kRobotTelemetry,
      [&](const roach::RobotTelemetry&, const roachlab::dds::SampleMeta&) { ++telemetry; });
  auto image_reader = participant.create_reader(
      roachlab::dds::topics::kCameraImage,
      [&](const roach::CameraImage& img, const roachlab::dds::SampleMeta&) {
        if (img.width() == 227 && img.data().size() == 227u * 227u * 3u)
          ++images;
      });

  ChildProcess sim(with(
      {SIM_PATH, "--arena", "carpet", "--seed", "4", "--radio-link", link, "--natnet-port", port}));
  std::this_thread::sleep_for(1s);  // the pty and the NatNet socket exist
  ChildProcess gateway(with({RADIO_GATEWAY_PATH, "--device", link}));
  ChildProcess mocap(with(
      {MOCAP_PATH, "--server", "127.0.0.1", "--command-port", port, "--interface", "127.0.0.1"}));
  std::this_thread::sleep_for(2s);
  roach::SimGroundTruth before;
  {
    std::lock_guard<std::mutex> lock(m);
    before = truth;
  }
  const int images_before = images.load();
  ChildProcess drive(with({ROACHLAB_PATH, "drive", "--left", "5", "--right", "5", "--duration", "3",
                           "--wait-ms", "10000"}));
  EXPECT_EQ(drive.wait(20s), 0) << "roachlab drive failed";
  std::this_thread::sleep_for(700ms);  // the gateway's stop reaches the robot
  roach::SimGroundTruth after;
  {
    std::lock_guard<std::mutex> lock(m);
    after = truth;
  }
  const int images_during = images.load() - images_before;

  for (ChildProcess* p : {&mocap, &gateway, &sim}) {
    EXPECT_TRUE(p->running());
    p->kill(SIGTERM);
    EXPECT_EQ(p->wait(5s), 0);
  }

  ASSERT_GT(truths.load(), 100);
  const double walked = std::hypot(after.position_m().x() - before.position_m().x(),
                                   after.position_m().y() - before.position_m().y());
  std::printf("walked %.2f m in 3 s at 5 rev/s; %d telemetry, %d images, %zu poses\n", walked,
              telemetry.load(), images_during, pairs.size());
  EXPECT_GT(walked, 0.3);
  EXPECT_LT(std::abs(after.crank_rate_left_rad_s()), 3.0) << "legs still turning after the stop";
  EXPECT_GE(telemetry.load(), 25);  // 10 Hz while driving and in failsafe
  EXPECT_GE(images_during, 25);     // 10 Hz for ~3.7 s
  ASSERT_GT(pairs.size(), 300u);    // 120 Hz
  // Mocap poses are the simulated robot's (to within the motion between the two samples).
  int close = 0;
  for (const auto& [pose, gt] : pairs) {
    if (!pose.tracking_valid())
      continue;
    const double d = std::hypot(pose.position_m().x() - gt.position_m().x(),
                                pose.position_m().y() - gt.position_m().y());
    close += d < 0.02 ? 1 : 0;
  }
  EXPECT_GT(close, static_cast<int>(pairs.size() * 9 / 10));
}

}  // namespace
