// The twin's onboard camera: images follow the pose, differ per terrain, and the default vision
// features tell the four simulated terrains apart as they do the real photos.
#include "roachlab/twin/terrain_camera.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <random>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/vision/evaluation.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace {

using roachlab::sim::ArenaSettings;
using roachlab::sim::GroundTruth;
using roachlab::sim::Terrain;
using roachlab::twin::CameraSettings;
using roachlab::twin::TerrainCamera;

GroundTruth at(double x, double y, double yaw) {
  GroundTruth g;
  g.position = {x, y, 0.05};
  g.yaw = yaw;
  return g;
}

TEST(TerrainCamera, RendersTheConfiguredSizeAndFollowsThePose) {
  CameraSettings cfg;
  cfg.noise_sigma = 0;
  TerrainCamera cam(ArenaSettings::uniform(Terrain::kGravel), cfg);
  const cv::Mat a = cam.render(at(0.5, 0.5, 0.0), 1);
  EXPECT_EQ(a.cols, 227);
  EXPECT_EQ(a.rows, 227);
  EXPECT_EQ(a.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(a, cam.render(at(0.5, 0.5, 0.0), 1), cv::NORM_L1), 0.0);  // deterministic
  // Moving or turning the robot changes what the camera sees.
  EXPECT_GT(cv::norm(a, cam.render(at(0.6, 0.5, 0.0), 1), cv::NORM_L1) / a.total(), 10.0);
  EXPECT_GT(cv::norm(a, cam.render(at(0.5, 0.5, 1.0), 1), cv::NORM_L1) / a.total(), 10.0);
}

TEST(TerrainCamera, PatchArenaShowsTheTerrainUnderTheRobot) {
  CameraSettings cfg;
  cfg.noise_sigma = 0;
  // Two 2 m cells: styrofoam for x < 0, turf for x >= 0 (grid origin at the arena centre).
  const auto arena = ArenaSettings::patches(2, 1, 2.0, {Terrain::kStyrofoam, Terrain::kTurf});
  TerrainCamera cam(arena, cfg);
  TerrainCamera styro(ArenaSettings::uniform(Terrain::kStyrofoam), cfg);
  TerrainCamera turf(ArenaSettings::uniform(Terrain::kTurf), cfg);
  const auto left = at(-1.0, 0.0, roachlab::kPi);  // facing away from the border, so its whole view
                                                   // is styrofoam
  const auto right = at(1.0, 0.0, 0.0);
  EXPECT_EQ(cv::norm(cam.render(left, 1), styro.render(left, 1), cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(cam.render(right, 1), turf.render(right, 1), cv::NORM_L1), 0.0);
}

TEST(TerrainCamera, DefaultVisionFeaturesTellTheSimulatedTerrainsApart) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-1.5, 1.5), yaw(-roachlab::kPi, roachlab::kPi);
  roachlab::vision::FeaturePipeline pipeline(roachlab::vision::default_config("texture"));
  std::vector<std::vector<float>> raw;
  std::vector<int> labels;
  const std::vector<std::string> names = {"carpet", "styrofoam", "gravel", "turf"};
  for (int t = 0; t < 4; ++t) {
    TerrainCamera cam(ArenaSettings::uniform(static_cast<Terrain>(t)));
    for (int i = 0; i < 10; ++i) {
      std::vector<float> r;
      pipeline.extract_raw(cam.render(at(pos(rng), pos(rng), yaw(rng)), rng()), r);
      raw.push_back(r);
      labels.push_back(t);
    }
  }
  // Standardise on the training rows of each fold only, as for the real photos.
  auto standardise = [](const std::vector<std::vector<float>>& train,
                        const std::vector<float>& held, std::vector<std::vector<float>>& train_out,
                        std::vector<float>& held_out) {
    const std::size_t d = held.size();
    std::vector<double> mean(d, 0), sd(d, 0);
    for (const auto& r : train) {
      for (std::size_t k = 0; k < d; ++k)
        mean[k] += r[k] / train.size();
    }
    for (const auto& r : train) {
      for (std::size_t k = 0; k < d; ++k)
        sd[k] += (r[k] - mean[k]) * (r[k] - mean[k]) / train.size();
    }
    auto apply = [&](const std::vector<float>& r) {
      std::vector<float> o(d);
      for (std::size_t k = 0; k < d; ++k) {
        o[k] = static_cast<float>((r[k] - mean[k]) / std::sqrt(sd[k] + 1e-12));
      }
      return o;
    };
    train_out.clear();
    for (const auto& r : train)
      train_out.push_back(apply(r));
    held_out = apply(held);
  };
  const auto cm = roachlab::vision::leave_one_out_nearest_centroid(raw, labels, names, standardise);
  std::printf("simulated terrains, texture features, leave-one-out:\n%s\n",
              cm.to_markdown().c_str());
  EXPECT_GE(cm.accuracy(), 0.9);
}

}  // namespace
