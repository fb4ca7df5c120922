// The vision_features binary on the simulator's camera (sim --no-natnet, CameraImage at 10 Hz),
// with its normalisation fitted on the real lab photos, first over gravel, then over carpet:
// TerrainFeatures arrive at the camera rate with the paper's shape (5 projected values + a
// constant 1), every value finite; the projected values change from frame to frame (the camera's
// noise) and tell the two terrains apart (their means differ by over 5 within-terrain standard
// deviations); malformed images published alongside are counted and dropped, and the service
// keeps going.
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
#include "shared_data.hpp"

namespace {
using namespace std::chrono_literals;
using roachlab::test::ChildProcess;
constexpr int kDomain = 79;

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

  const std::string dir = "/tmp/roachlab_vision_test_" + std::to_string(getpid());
  ChildProcess vision(
      roachlab::test::service_argv({VISION_FEATURES_PATH, "--fit-images", photos}, kDomain));
  auto sim_on = [&](const std::string& terrain) {
    return roachlab::test::service_argv({SIM_PATH, "--arena", terrain, "--no-natnet",
                                         "--radio-link", dir + "/" + terrain + "/radio0"},
                                        kDomain);
  };
  // Gravel first, with the malformed images.
  std::size_t gravel_end = 0;
  {
    ChildProcess sim(sim_on("gravel"));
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
    sim.kill(SIGTERM);
    EXPECT_EQ(sim.wait(5s), 0);
    std::this_thread::sleep_for(500ms);  // the last gravel frame processed
    gravel_end = features.size();
  }
  {
    ChildProcess sim(sim_on("carpet"));
    std::this_thread::sleep_for(4s);
    sim.kill(SIGTERM);
    EXPECT_EQ(sim.wait(5s), 0);
  }
  vision.kill(SIGTERM);
  EXPECT_EQ(vision.wait(5s), 0);
  std::filesystem::remove_all(dir);

  const auto got = features.samples();
  ASSERT_GE(gravel_end, 30u);  // ~10 Hz for > 4 s
  ASSERT_GE(got.size() - gravel_end, 20u);
  for (const auto& f : got) {
    ASSERT_EQ(f.features().size(), 6u);
    for (float v : f.features())
      ASSERT_TRUE(std::isfinite(v)) << "frame " << f.frame_number() << ": a feature is " << v;
    EXPECT_FLOAT_EQ(f.features().back(), 1.0f);
    EXPECT_EQ(f.extractor(), "texture/1+proj5");
    EXPECT_LE(f.capture_time_ns(), f.publish_time_ns());
  }
  // Per terrain: the mean and standard deviation of each projected value over the frames.
  constexpr int kProjected = 5;
  struct Moments {
    std::array<double, kProjected> mean{}, sd{};
  };
  auto moments = [&](std::size_t from, std::size_t to) {
    Moments m;
    const double n = static_cast<double>(to - from);
    for (std::size_t i = from; i < to; ++i)
      for (int k = 0; k < kProjected; ++k)
        m.mean[k] += got[i].features()[k] / n;
    for (std::size_t i = from; i < to; ++i)
      for (int k = 0; k < kProjected; ++k)
        m.sd[k] += std::pow(got[i].features()[k] - m.mean[k], 2) / (n - 1);
    for (int k = 0; k < kProjected; ++k)
      m.sd[k] = std::sqrt(m.sd[k]);
    return m;
  };
  const Moments gravel = moments(0, gravel_end);
  const Moments carpet = moments(gravel_end, got.size());
  // Not constant: every projected value varies from frame to frame on each terrain.
  for (int k = 0; k < kProjected; ++k) {
    EXPECT_GT(gravel.sd[k], 0.01) << "feature " << k << " constant over the gravel frames";
    EXPECT_GT(carpet.sd[k], 0.01) << "feature " << k << " constant over the carpet frames";
  }
  // Terrain-dependent: the distance of the two means, in units of the pooled within-terrain sd.
  double separation = 0.0;
  for (int k = 0; k < kProjected; ++k) {
    const double pooled =
        std::sqrt((gravel.sd[k] * gravel.sd[k] + carpet.sd[k] * carpet.sd[k]) / 2);
    separation = std::max(separation, std::abs(gravel.mean[k] - carpet.mean[k]) / pooled);
    std::printf("feature %d: gravel %+.3f sd %.3f, carpet %+.3f sd %.3f\n", k, gravel.mean[k],
                gravel.sd[k], carpet.mean[k], carpet.sd[k]);
  }
  std::printf("%zu gravel and %zu carpet frames; largest separation %.1f sd\n", gravel_end,
              got.size() - gravel_end, separation);
  EXPECT_GT(separation, 5.0) << "the features do not tell gravel from carpet";
  const auto status = roachlab::test::latest_status(statuses.samples(), "vision_features");
  EXPECT_EQ(roachlab::test::counter_of(status, "bad_frames"), 3u);
}

}  // namespace
