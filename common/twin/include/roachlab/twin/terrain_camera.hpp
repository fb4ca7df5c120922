// The simulator twin's onboard camera: renders what the robot's forward- and down-looking camera
// sees of the terrain around it, from the robot's true pose, so that the vision pipeline gets
// terrain images the way it does on the real robot. Each terrain has its own procedural texture
// (carpet: fine grain; styrofoam: light and smooth; gravel: pebbles; turf: grass blades), grey
// with little colour like the real onboard photos; above the horizon the camera sees a wall.
#pragma once

#include <cstdint>
#include <opencv2/core.hpp>

#include "roachlab/sim/simulator.hpp"
#include "roachlab/sim/terrain.hpp"

namespace roachlab::twin {

struct CameraSettings {
  int width = 227;  // [px] (the paper's AlexNet input)
  int height = 227;
  double mount_height = 0.035;  // [m] above the ground
  double tilt = 0.45;           // [rad] optical axis below the horizontal
  double hfov = 1.7;            // [rad] horizontal field of view (a wide-angle board camera)
  double noise_sigma = 10.0;    // [grey levels] sensor noise
  double blur_sigma = 0.0;      // [px] optional defocus blur
  bool vignette = true;
  std::uint32_t texture_seed = 1;  // the textures (a terrain always looks the same for a seed)
};

class TerrainCamera {
 public:
  TerrainCamera(sim::ArenaSettings arena, CameraSettings config = {});

  // BGR8 image of the terrain seen from `truth`'s pose; `noise_seed` draws the sensor noise.
  cv::Mat render(const sim::GroundTruth& truth, std::uint64_t noise_seed) const;
  // The tileable texture of one terrain (1 mm per pixel, kTextureSize x kTextureSize).
  const cv::Mat& texture(sim::Terrain t) const { return textures_[static_cast<int>(t)]; }

  static constexpr int kTextureSize = 1024;
  static constexpr double kMetresPerTexel = 0.001;

 private:
  sim::ArenaSettings arena_;
  CameraSettings config_;
  cv::Mat textures_[sim::kTerrainCount];
  // Per pixel: ground point in the robot frame (forward, left) [m], or NaN above the horizon.
  cv::Mat ground_fwd_, ground_left_;
};

// A terrain's procedural texture (exposed for tests and for fitting feature normalisation).
cv::Mat make_terrain_texture(sim::Terrain terrain, std::uint32_t seed);

}  // namespace roachlab::twin
