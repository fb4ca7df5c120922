// "texture": a colour + texture statistics descriptor computed with OpenCV, needing no weights.
//
// Layout (41 values, version texture/1); see docs/vision.md for the reasoning:
//   [0, 9)    colour moments in CIE Lab (L, a, b) x (mean, std, skewness)
//   [9, 21)   per scale s = 0..3 (grey image divided by its mean grey level, pyrDown'ed s times:
//             227, 114, 57, 29 px): log of the mean gradient magnitude (Sobel), log of its
//             standard deviation, log of the mean |LoG| (Laplacian of a sigma = 1 Gaussian)
//   [21, 41)  rotation-invariant uniform LBP histograms (8 neighbours, radius 1; 10 bins each,
//             summing to 1) at scales 1 and 2
// The grey statistics are divided by the mean grey level and LBP codes depend only on the order
// of grey levels, so mainly the 3 L moments respond to a change of brightness. Nothing depends on
// the image orientation except through the (isotropic) filters' pixel grid.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "roachlab/vision/feature_extractor.hpp"

namespace roachlab::vision {

struct TextureSettings {
  int width = 227;   // texture.width: the image is resized to width x height first
  int height = 227;  // texture.height
};

class TextureExtractor final : public FeatureExtractor {
 public:
  static constexpr int kDim = 41;
  static constexpr const char* kVersion = "texture/1";

  explicit TextureExtractor(TextureSettings options = {});

  std::string id() const override { return "texture"; }
  std::string version() const override { return kVersion; }
  int dim() const override { return kDim; }
  void extract(const cv::Mat& image, std::vector<float>& out) override;

  // Names of the 49 values in order (for reports and debugging).
  static std::vector<std::string> value_names();

 private:
  TextureSettings options_;
  // Scratch buffers reused between frames.
  cv::Mat bgr_, bgr_f_, lab_, grey_, level_[4], dx_, dy_, mag_, blur_, lap_;
};

}  // namespace roachlab::vision
