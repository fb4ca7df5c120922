// "cnn": any ONNX image model run through OpenCV's dnn module (cv::dnn::readNetFromONNX), e.g.
// AlexNet with the 1000-value fc8 output as in the paper.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "roachlab/vision/feature_extractor.hpp"

namespace roachlab::vision {

// A loaded ONNX network (OpenCV backend, CPU target). Thin wrapper that turns OpenCV exceptions
// into std::runtime_error naming the model file.
class OnnxModel {
 public:
  explicit OnnxModel(const std::string& model_path);

  const std::string& path() const { return path_; }
  // Names of the layers (for choosing an output layer).
  std::vector<std::string> layer_names() const;
  // Sets the named inputs (name "" = the first input) and returns a copy of `output_layer`'s
  // output ("" = the network's default output).
  cv::Mat forward(const std::vector<std::pair<std::string, cv::Mat>>& inputs,
                  const std::string& output_layer = "");
  cv::Mat forward(const cv::Mat& input, const std::string& output_layer = "");

 private:
  std::string path_;
  cv::dnn::Net net_;
};

struct CnnSettings {
  std::string model_path;    // cnn.model: the .onnx file
  std::string output_layer;  // cnn.output_layer: layer whose output is the descriptor ("" = the
                             // network's output; AlexNet exports usually name fc8's output)
  int input_width = 227;     // cnn.input_width: the image is resized to this size (no crop)
  int input_height = 227;    // cnn.input_height
  // Preprocessing per channel c: x = (pixel_c * scale - mean_c) / std_c, pixels 0..255.
  double scale = 1.0;                                        // cnn.scale
  std::array<double, 3> mean_rgb{123.68, 116.779, 103.939};  // cnn.mean_rgb (ImageNet means)
  std::array<double, 3> std_rgb{1.0, 1.0, 1.0};              // cnn.std_rgb
  // Channel order of the network input: false = B,G,R (Caffe-converted models such as
  // bvlc_alexnet), true = R,G,B (torchvision models).
  bool swap_rb = false;  // cnn.swap_rb
};

class CnnExtractor final : public FeatureExtractor {
 public:
  // Loads the model and runs one forward pass on a zero image to learn dim(). Throws
  // std::runtime_error (naming the file) when the model cannot be loaded or does not accept a
  // 1 x 3 x input_height x input_width input.
  explicit CnnExtractor(CnnSettings options);

  std::string id() const override { return "cnn"; }
  std::string version() const override;  // "cnn/1:<model file name>[:<output layer>]"
  int dim() const override { return dim_; }
  void extract(const cv::Mat& image, std::vector<float>& out) override;

  // The 1 x 3 x H x W CV_32F blob that extract() feeds to the network.
  cv::Mat preprocess(const cv::Mat& image) const;
  const CnnSettings& options() const { return options_; }
  OnnxModel& model() { return model_; }

 private:
  CnnSettings options_;
  OnnxModel model_;
  int dim_ = 0;
};

}  // namespace roachlab::vision
