// Raw image descriptors. Every extractor takes an 8-bit image (BGR, grey or BGRA, any size; it is
// resized to the extractor's input size first) and writes a fixed-length float vector.
//
// Extractors are deterministic (same image -> bit-identical output) but not thread-safe: use one
// instance per thread (the cnn extractor holds a cv::dnn::Net, whose forward() is stateful).
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace roachlab::vision {

struct VisionSettings;

// Thrown for images an extractor cannot use (empty, wrong depth or channel count).
class ImageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class FeatureExtractor {
 public:
  virtual ~FeatureExtractor() = default;
  FeatureExtractor() = default;
  FeatureExtractor(const FeatureExtractor&) = delete;
  FeatureExtractor& operator=(const FeatureExtractor&) = delete;

  // Short name used in configuration files: "texture" or "cnn".
  virtual std::string id() const = 0;
  // Name and descriptor version, e.g. "texture/1"; changes whenever the values change.
  virtual std::string version() const = 0;
  // Length of the raw descriptor written by extract().
  virtual int dim() const = 0;
  // Writes dim() values to `out` (resized as needed). Throws ImageError for unusable images.
  virtual void extract(const cv::Mat& image, std::vector<float>& out) = 0;
};

// Converts CV_8UC1 / CV_8UC3 (BGR) / CV_8UC4 (BGRA) to CV_8UC3 BGR (no copy for CV_8UC3);
// anything else throws ImageError.
cv::Mat to_bgr8(const cv::Mat& image);

// Resizes to width x height (INTER_AREA when shrinking, INTER_LINEAR otherwise; no copy when the
// size already matches).
cv::Mat resize_to(const cv::Mat& image, int width, int height);

// Builds the extractor named by config.extractor ("texture" or "cnn"). Throws ConfigError for an
// unknown name and std::runtime_error when the cnn model cannot be loaded.
std::unique_ptr<FeatureExtractor> make_extractor(const VisionSettings& config);

}  // namespace roachlab::vision
