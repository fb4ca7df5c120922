#include "roachlab/vision/feature_extractor.hpp"

#include <opencv2/imgproc.hpp>

#include "roachlab/vision/cnn.hpp"
#include "roachlab/vision/config.hpp"
#include "roachlab/vision/texture.hpp"

namespace roachlab::vision {

cv::Mat to_bgr8(const cv::Mat& image) {
  if (image.empty()) {
    throw ImageError("image is empty");
  }
  if (image.depth() != CV_8U) {
    throw ImageError("image must have 8-bit depth (got OpenCV depth " +
                     std::to_string(image.depth()) + ")");
  }
  cv::Mat bgr;
  switch (image.channels()) {
    case 3:
      return image;
    case 1:
      cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
      return bgr;
    case 4:
      cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
      return bgr;
    default:
      throw ImageError("image must have 1, 3 (BGR) or 4 (BGRA) channels, got " +
                       std::to_string(image.channels()));
  }
}

cv::Mat resize_to(const cv::Mat& image, int width, int height) {
  if (image.cols == width && image.rows == height) {
    return image;
  }
  const bool shrinking = width < image.cols && height < image.rows;
  cv::Mat out;
  cv::resize(image, out, cv::Size(width, height), 0.0, 0.0,
             shrinking ? cv::INTER_AREA : cv::INTER_LINEAR);
  return out;
}

std::unique_ptr<FeatureExtractor> make_extractor(const VisionSettings& config) {
  if (config.extractor == "texture") {
    return std::make_unique<TextureExtractor>(config.texture);
  }
  if (config.extractor == "cnn") {
    return std::make_unique<CnnExtractor>(config.cnn);
  }
  throw ConfigError("unknown extractor '" + config.extractor + "' (expected texture or cnn)");
}

}  // namespace roachlab::vision
