// Per-frame cost of roachlab_vision on one core (cv::setNumThreads(1)):
//   BM_TextureRaw          texture descriptor only, one real 227x227 photo
//   BM_TexturePipeline     texture + standardisation + projection (d = 5) + normalisation
//   BM_TexturePipeline640  the same from a 640x480 frame (includes the resize to 227x227)
//   BM_CnnConv2d           cnn path (preprocess + forward) on libonnx-testdata's test_Conv2d
//   BM_CnnOperatorConv     OpenCV forward of test_operator_conv (20x16x50x40 input, 13 filters)
// Photos come from ROACHLAB_SHARED_DIR (compiled in); ONNX models from
// /usr/share/libonnx-testdata/data. Run: build-vision/tests/bench/vision/vision_bench
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "roachlab/vision/cnn.hpp"
#include "roachlab/vision/onnx_tensor.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace {

using namespace roachlab::vision;
namespace fs = std::filesystem;

const fs::path kOnnx = "/usr/share/libonnx-testdata/data";

cv::Mat photo(const std::string& name) {
  const fs::path p = fs::path(ROACHLAB_SHARED_DIR) / "data/velociroach-lab/images" / name;
  cv::Mat img = cv::imread(p.string(), cv::IMREAD_COLOR);
  if (img.empty()) {
    throw std::runtime_error("cannot read " + p.string());
  }
  return img;
}

FeaturePipeline fitted_texture_pipeline() {
  FeaturePipeline p(default_config("texture"));
  std::vector<cv::Mat> images;
  for (const char* t : {"carpet", "gravel", "styrofoam", "turf"}) {
    for (int k : {0, 3, 8}) {
      images.push_back(photo(std::string(t) + "_images_" + std::to_string(k) + ".jpg"));
    }
  }
  p.fit_normalisation(images);
  return p;
}

void BM_TextureRaw(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat img = photo("gravel_images_7.jpg");
  TextureExtractor tex;
  std::vector<float> out;
  for (auto _ : state) {
    tex.extract(img, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_TextureRaw)->Unit(benchmark::kMillisecond);

void BM_TexturePipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  const cv::Mat img = photo("turf_images_1.jpg");
  FeaturePipeline p = fitted_texture_pipeline();
  std::vector<float> out;
  for (auto _ : state) {
    p.features(img, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_TexturePipeline)->Unit(benchmark::kMillisecond);

void BM_TexturePipeline640(benchmark::State& state) {
  cv::setNumThreads(1);
  cv::Mat img;
  cv::resize(photo("carpet_images_9.jpg"), img, cv::Size(640, 480));
  FeaturePipeline p = fitted_texture_pipeline();
  std::vector<float> out;
  for (auto _ : state) {
    p.features(img, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_TexturePipeline640)->Unit(benchmark::kMillisecond);

void BM_CnnConv2d(benchmark::State& state) {
  cv::setNumThreads(1);
  CnnSettings o;
  o.model_path = (kOnnx / "pytorch-converted/test_Conv2d/model.onnx").string();
  o.input_width = 5;
  o.input_height = 7;
  CnnExtractor ex(o);
  const cv::Mat img = photo("styrofoam_images_2.jpg");
  std::vector<float> out;
  for (auto _ : state) {
    ex.extract(img, out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_CnnConv2d)->Unit(benchmark::kMicrosecond);

void BM_CnnOperatorConv(benchmark::State& state) {
  cv::setNumThreads(1);
  const fs::path dir = kOnnx / "pytorch-operator/test_operator_conv";
  OnnxModel model((dir / "model.onnx").string());
  const cv::Mat input = read_tensor_proto((dir / "test_data_set_0/input_0.pb").string()).to_mat();
  for (auto _ : state) {
    cv::Mat out = model.forward(input);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_CnnOperatorConv)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
