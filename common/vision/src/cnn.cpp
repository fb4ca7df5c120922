#include "roachlab/vision/cnn.hpp"

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace roachlab::vision {

OnnxModel::OnnxModel(const std::string& model_path) : path_(model_path) {
  if (!std::filesystem::is_regular_file(model_path)) {
    throw std::runtime_error("ONNX model '" + model_path + "' does not exist");
  }
  try {
    net_ = cv::dnn::readNetFromONNX(model_path);
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot load ONNX model '" + model_path + "': " + e.what());
  }
  if (net_.empty()) {
    throw std::runtime_error("cannot load ONNX model '" + model_path + "': empty network");
  }
  net_.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
  net_.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
}

std::vector<std::string> OnnxModel::layer_names() const {
  return net_.getLayerNames();
}

cv::Mat OnnxModel::forward(const std::vector<std::pair<std::string, cv::Mat>>& inputs,
                           const std::string& output_layer) {
  try {
    for (const auto& [name, blob] : inputs) {
      net_.setInput(blob, name);
    }
    return net_.forward(output_layer).clone();
  } catch (const cv::Exception& e) {
    throw std::runtime_error(
        "ONNX model '" + path_ + "' forward failed" +
        (output_layer.empty() ? "" : " (output layer '" + output_layer + "')") + ": " + e.what());
  }
}

cv::Mat OnnxModel::forward(const cv::Mat& input, const std::string& output_layer) {
  return forward({{std::string(), input}}, output_layer);
}

CnnExtractor::CnnExtractor(CnnSettings options)
    : options_(std::move(options)), model_(options_.model_path) {
  if (options_.input_width < 1 || options_.input_height < 1 || options_.input_width > 4096 ||
      options_.input_height > 4096) {
    throw std::invalid_argument("cnn input size must be within 1..4096 pixels");
  }
  for (int c = 0; c < 3; ++c) {
    if (!(options_.std_rgb[c] > 0.0)) {
      throw std::invalid_argument("cnn.std_rgb values must be positive");
    }
  }
  const cv::Mat zero(options_.input_height, options_.input_width, CV_8UC3, cv::Scalar::all(0));
  const cv::Mat out = model_.forward(preprocess(zero), options_.output_layer);
  dim_ = static_cast<int>(out.total());
  if (dim_ <= 0) {
    throw std::runtime_error("ONNX model '" + options_.model_path + "' produced an empty output");
  }
}

std::string CnnExtractor::version() const {
  std::string v = "cnn/1:" + std::filesystem::path(options_.model_path).filename().string();
  if (!options_.output_layer.empty()) {
    v += ":" + options_.output_layer;
  }
  return v;
}

cv::Mat CnnExtractor::preprocess(const cv::Mat& image) const {
  const cv::Mat bgr = resize_to(to_bgr8(image), options_.input_width, options_.input_height);
  const int h = bgr.rows;
  const int w = bgr.cols;
  const int sizes[4] = {1, 3, h, w};
  cv::Mat blob(4, sizes, CV_32F);
  // Blob channel k takes image channel src[k] (image is B,G,R) with RGB-indexed mean/std.
  const int src[3] = {options_.swap_rb ? 2 : 0, 1, options_.swap_rb ? 0 : 2};
  for (int k = 0; k < 3; ++k) {
    const int rgb = 2 - src[k];  // image channel 0 (B) is RGB index 2
    const double scale = options_.scale / options_.std_rgb[rgb];
    const double offset = -options_.mean_rgb[rgb] / options_.std_rgb[rgb];
    float* plane = blob.ptr<float>(0, k);
    for (int y = 0; y < h; ++y) {
      const std::uint8_t* p = bgr.ptr<std::uint8_t>(y);
      for (int x = 0; x < w; ++x) {
        plane[y * w + x] = static_cast<float>(p[3 * x + src[k]] * scale + offset);
      }
    }
  }
  return blob;
}

void CnnExtractor::extract(const cv::Mat& image, std::vector<float>& out) {
  const cv::Mat result = model_.forward(preprocess(image), options_.output_layer);
  if (static_cast<int>(result.total()) != dim_) {
    throw std::runtime_error("ONNX model '" + options_.model_path + "' output size changed");
  }
  const cv::Mat flat = result.isContinuous() ? result : result.clone();
  out.assign(flat.ptr<float>(), flat.ptr<float>() + dim_);
}

}  // namespace roachlab::vision
