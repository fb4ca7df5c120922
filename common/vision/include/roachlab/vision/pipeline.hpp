// Extractor -> (optional raw standardisation) -> fixed random projection (raw_dim x d) ->
// per-dimension normalisation -> constant 1 appended: d + 1 values, as in the paper.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "roachlab/vision/config.hpp"
#include "roachlab/vision/feature_extractor.hpp"
#include "roachlab/vision/projection.hpp"

namespace roachlab::vision {

class FeaturePipeline {
 public:
  // Validates the config and builds its extractor (loads the ONNX model for "cnn"). If the config
  // carries fitted statistics, raw_dim must match the extractor's dim().
  explicit FeaturePipeline(VisionSettings config);

  static FeaturePipeline load(const std::string& path);
  // Saves config() (with the fitted statistics, if any) to `path`.
  void save(const std::string& path) const;

  const VisionSettings& config() const { return config_; }
  FeatureExtractor& extractor() { return *extractor_; }
  const RandomProjection& projection() const { return projection_; }
  int raw_dim() const { return extractor_->dim(); }
  int projected_dim() const { return config_.projection_dim; }
  int output_dim() const { return config_.projection_dim + 1; }
  bool fitted() const { return config_.fitted(); }
  // e.g. "texture/1+proj5" (fits TerrainFeatures.extractor).
  std::string label() const;

  // Fits the raw standardisation (if standardise_raw) and the projected normalisation on the
  // given images (at least 2).
  void fit_normalisation(const std::vector<cv::Mat>& images);
  // The same from raw descriptors already computed with extract_raw().
  void fit_normalisation_raw(const std::vector<std::vector<float>>& raw);

  void extract_raw(const cv::Mat& image, std::vector<float>& raw);
  // raw -> d projected values (raw standardisation applied if configured; needs fitting then).
  void project(const std::vector<float>& raw, std::vector<float>& projected) const;
  // raw -> d + 1 features (normalised, last value 1). Throws std::logic_error if not fitted.
  void features_from_raw(const std::vector<float>& raw, std::vector<float>& out) const;
  void features(const cv::Mat& image, std::vector<float>& out);
  std::vector<float> features(const cv::Mat& image);

 private:
  VisionSettings config_;
  std::unique_ptr<FeatureExtractor> extractor_;
  RandomProjection projection_;
  std::vector<float> raw_scratch_;
  mutable std::vector<float> std_scratch_;
};

}  // namespace roachlab::vision
