// The vision_features binary on the simulator's camera (sim --no-natnet, CameraImage at 10 Hz),
// with its normalisation fitted on the real lab photos: TerrainFeatures arrive at the camera
// rate with the paper's shape (5 projected values + a constant 1); malformed images published
// alongside are counted and dropped, and the service keeps going.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "harness.hpp"
#include "process.hpp"
#include "shared_data.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 129;

TEST(VisionFeatures, FeaturesFromTheSimulatedCameraAndBadFramesCounted) {
  const std::string photos = roachlab::test::shared_path("data/velociroach-lab/images").string();
  roachlab::dds::Participant participant(roachlab::test::loopback_config("vision_test", kDomain));
  roachlab::test::Collector<roach::TerrainFeatures> features;
  roachlab::test::Collector<roach::ServiceStatus> statuses;
  auto reader =
      participant.create_reader(roachlab::dds::topics::kTerrainFeatures, features.callback());
  auto status_reader =
      participant.create_reader(roachlab::dds::topics::kServiceStatus, statuses.callback());
  auto bad_writer = participant.create_writer(roachlab::dds::topics::kCameraImage);

  const std::string link = "/tmp/roachlab_vision_test_" + std::to_string(getpid()) + "/radio0";
  ChildProcess sim(roachlab::test::service_argv(
      {SIM_PATH, "--arena", "gravel", "--no-natnet", "--radio-link", link}, kDomain));
  ChildProcess vision(
      roachlab::test::service_argv({VISION_FEATURES_PATH, "--fit-images", photos}, kDomain));
  std::this_thread::sleep_for(3s);
  // Three malformed images: a step larger than the data, an unknown encoding, a broken JPEG.
  for (int i = 0; i < 3; ++i) {
    roach::CameraImage bad;
    bad.camera_id(1);
    bad.frame_number(90000 + i);
    bad.width(227);
    bad.height(227);
    bad.encoding(i == 0   ? roach::IMAGE_BGR8
                 : i == 1 ? static_cast<roach::ImageEncoding>(9)
                          : roach::IMAGE_JPEG);
    bad.step(227 * 3);
    bad.data(std::vector<std::uint8_t>(i == 2 ? 100 : 1000, 0xAB));
    bad_writer->write(bad);
    std::this_thread::sleep_for(150ms);
  }
  std::this_thread::sleep_for(2500ms);
  ASSERT_TRUE(vision.running()) << "vision_features died on bad input";
  vision.kill(SIGTERM);
  sim.kill(SIGTERM);
  EXPECT_EQ(vision.wait(5s), 0);
  EXPECT_EQ(sim.wait(5s), 0);

  const auto got = features.samples();
  EXPECT_GE(got.size(), 30u);  // ~10 Hz for > 4 s
  for (const auto& f : got) {
    ASSERT_EQ(f.features().size(), 6u);
    EXPECT_FLOAT_EQ(f.features().back(), 1.0f);
    EXPECT_EQ(f.extractor(), "texture/1+proj5");
    EXPECT_LE(f.capture_time_ns(), f.publish_time_ns());
  }
  const auto status = roachlab::test::latest_status(statuses.samples(), "vision_features");
  EXPECT_EQ(roachlab::test::counter_of(status, "bad_frames"), 3u);
}

}  // namespace
