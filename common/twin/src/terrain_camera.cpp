#include "roachlab/twin/terrain_camera.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

#include "roachlab/core/robot_constants.hpp"

namespace roachlab::twin {
namespace {

constexpr int N = TerrainCamera::kTextureSize;

cv::Mat grain(std::mt19937& rng, double mean, double sigma, double blur) {
  cv::Mat g(N, N, CV_32F);
  std::normal_distribution<float> d(static_cast<float>(mean), static_cast<float>(sigma));
  for (int r = 0; r < N; ++r) {
    auto* p = g.ptr<float>(r);
    for (int c = 0; c < N; ++c)
      p[c] = d(rng);
  }
  if (blur > 0) {
    // Blur with wrap-around so the texture tiles seamlessly (GaussianBlur has no BORDER_WRAP).
    const int pad = static_cast<int>(std::ceil(4 * blur));
    cv::Mat padded, blurred;
    cv::copyMakeBorder(g, padded, pad, pad, pad, pad, cv::BORDER_WRAP);
    cv::GaussianBlur(padded, blurred, cv::Size(0, 0), blur);
    g = blurred(cv::Rect(pad, pad, N, N)).clone();
  }
  return g;
}

cv::Mat to_bgr(const cv::Mat& grey, cv::Scalar tint) {
  cv::Mat g8;
  grey.convertTo(g8, CV_8U);
  cv::Mat bgr;
  cv::cvtColor(g8, bgr, cv::COLOR_GRAY2BGR);
  bgr.convertTo(bgr, CV_8UC3);
  cv::Mat tinted;
  cv::add(bgr, tint, tinted, cv::noArray(), CV_8UC3);
  return tinted;
}

}  // namespace

cv::Mat make_terrain_texture(sim::Terrain terrain, std::uint32_t seed) {
  std::mt19937 rng(seed * 7919u + static_cast<std::uint32_t>(terrain) * 104729u);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  switch (terrain) {
    case sim::Terrain::kCarpet: {
      // Dense fine fibres: strong 1-2 mm grain over a slowly varying pile.
      cv::Mat g = grain(rng, 0.0, 48.0, 0.7) + grain(rng, 128.0, 10.0, 12.0);
      return to_bgr(g, cv::Scalar(4, 4, 0));
    }
    case sim::Terrain::kStyrofoam: {
      // Light, smooth, faint bead structure (3-5 mm beads).
      cv::Mat g = grain(rng, 0.0, 14.0, 1.8) + grain(rng, 168.0, 6.0, 25.0);
      cv::Mat beads = cv::Mat::zeros(N, N, CV_32F);
      for (int i = 0; i < 30000; ++i) {
        const cv::Point c(static_cast<int>(u(rng) * N), static_cast<int>(u(rng) * N));
        cv::circle(beads, c, 2 + static_cast<int>(u(rng) * 2), cv::Scalar(u(rng) * 10 - 5), -1);
      }
      return to_bgr(g + beads, cv::Scalar(0, 2, 0));
    }
    case sim::Terrain::kGravel: {
      // Pebbles 10-25 mm, light grey with shading, dark gaps between them.
      cv::Mat g(N, N, CV_32F, cv::Scalar(55));
      for (int i = 0; i < 9000; ++i) {
        const cv::Point c(static_cast<int>(u(rng) * N), static_cast<int>(u(rng) * N));
        const cv::Size axes(5 + static_cast<int>(u(rng) * 8), 4 + static_cast<int>(u(rng) * 6));
        const double tone = 120 + u(rng) * 100;
        cv::ellipse(g, c, axes, u(rng) * 180, 0, 360, cv::Scalar(tone), -1, cv::LINE_AA);
        cv::ellipse(g, c - cv::Point(1, 1), axes / 2, u(rng) * 180, 0, 360,
                    cv::Scalar(std::min(255.0, tone + 25)), -1, cv::LINE_AA);
      }
      g += grain(rng, 0.0, 12.0, 0.6);
      return to_bgr(g, cv::Scalar(0, 2, 6));
    }
    case sim::Terrain::kTurf: {
      // Dark base with thin bright blades 10-35 mm long in all directions.
      cv::Mat g = grain(rng, 95.0, 18.0, 1.0);
      for (int i = 0; i < 14000; ++i) {
        const cv::Point a(static_cast<int>(u(rng) * N), static_cast<int>(u(rng) * N));
        const double ang = u(rng) * 2 * roachlab::kPi, len = 10 + u(rng) * 25;
        const cv::Point b(a.x + static_cast<int>(len * std::cos(ang)),
                          a.y + static_cast<int>(len * std::sin(ang)));
        cv::line(g, a, b, cv::Scalar(110 + u(rng) * 120), 1, cv::LINE_AA);
      }
      return to_bgr(g, cv::Scalar(0, 8, 0));
    }
  }
  return cv::Mat(N, N, CV_8UC3, cv::Scalar(128, 128, 128));
}

TerrainCamera::TerrainCamera(sim::ArenaSettings arena, CameraSettings config)
    : arena_(std::move(arena)), config_(config) {
  for (int t = 0; t < sim::kTerrainCount; ++t) {
    textures_[t] = make_terrain_texture(static_cast<sim::Terrain>(t), config_.texture_seed);
  }
  // Pinhole camera looking forward, tilted down; ray-ground intersection per pixel.
  ground_fwd_.create(config_.height, config_.width, CV_64F);
  ground_left_.create(config_.height, config_.width, CV_64F);
  const double f = (config_.width / 2.0) / std::tan(config_.hfov / 2.0);
  const double ct = std::cos(config_.tilt), st = std::sin(config_.tilt);
  for (int r = 0; r < config_.height; ++r) {
    for (int c = 0; c < config_.width; ++c) {
      const double xc = (c - config_.width / 2.0 + 0.5) / f;   // right
      const double yc = (r - config_.height / 2.0 + 0.5) / f;  // down
      // Camera frame (forward, left, up) of the ray, tilted down by `tilt`.
      const double fwd = ct - yc * st;
      const double up = -st - yc * ct;
      const double left = -xc;
      if (up >= -1e-3) {
        ground_fwd_.at<double>(r, c) = NAN;
        ground_left_.at<double>(r, c) = NAN;
        continue;
      }
      const double k = config_.mount_height / -up;
      ground_fwd_.at<double>(r, c) = 0.05 + k * fwd;  // camera 5 cm ahead of the body centre
      ground_left_.at<double>(r, c) = k * left;
    }
  }
}

cv::Mat TerrainCamera::render(const sim::GroundTruth& truth, std::uint64_t noise_seed) const {
  cv::Mat out(config_.height, config_.width, CV_8UC3);
  const double cy = std::cos(truth.yaw), sy = std::sin(truth.yaw);
  std::mt19937_64 rng(noise_seed);
  std::normal_distribution<double> noise(0.0, config_.noise_sigma);
  const double inv = 1.0 / kMetresPerTexel;
  for (int r = 0; r < config_.height; ++r) {
    auto* row = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < config_.width; ++c) {
      const double fwd = ground_fwd_.at<double>(r, c), left = ground_left_.at<double>(r, c);
      cv::Vec3d colour;
      if (std::isnan(fwd) || fwd > 3.0) {
        colour = cv::Vec3d(70, 72, 70);  // the lab beyond the floor
      } else {
        const double wx = truth.position[0] + cy * fwd - sy * left;
        const double wy = truth.position[1] + sy * fwd + cy * left;
        const cv::Mat& tex = textures_[static_cast<int>(arena_.terrain_at(wx, wy))];
        const double tx = wx * inv, ty = wy * inv;
        const double fx = std::floor(tx), fy = std::floor(ty);
        const int x0 = ((static_cast<int>(fx) % N) + N) % N,
                  y0 = ((static_cast<int>(fy) % N) + N) % N;
        const int x1 = (x0 + 1) % N, y1 = (y0 + 1) % N;
        const double ax = tx - fx, ay = ty - fy;
        const cv::Vec3d p00 = tex.at<cv::Vec3b>(y0, x0), p01 = tex.at<cv::Vec3b>(y0, x1),
                        p10 = tex.at<cv::Vec3b>(y1, x0), p11 = tex.at<cv::Vec3b>(y1, x1);
        colour = (p00 * (1 - ax) + p01 * ax) * (1 - ay) + (p10 * (1 - ax) + p11 * ax) * ay;
      }
      double gain = 1.0;
      if (config_.vignette) {
        const double dx = (c - config_.width / 2.0) / config_.width;
        const double dy = (r - config_.height * 0.6) / config_.height;
        gain = 1.25 - 1.1 * (dx * dx + dy * dy);
      }
      const double n = config_.noise_sigma > 0 ? noise(rng) : 0.0;
      for (int k = 0; k < 3; ++k) {
        row[c][k] = cv::saturate_cast<unsigned char>(colour[k] * gain + n);
      }
    }
  }
  if (config_.blur_sigma > 0) {
    cv::GaussianBlur(out, out, cv::Size(0, 0), config_.blur_sigma);
  }
  return out;
}

}  // namespace roachlab::twin
