// The cnn path on convolutional models from Debian's libonnx-testdata: our TensorProto reader,
// OpenCV 4.6's ONNX importer against the reference outputs, and the image preprocessing.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>

#include "roachlab/vision/cnn.hpp"
#include "roachlab/vision/onnx_tensor.hpp"
#include "roachlab/vision/pipeline.hpp"
#include "vision_test_util.hpp"

namespace roachlab::vision {
namespace {

namespace fs = std::filesystem;
using test::onnx_testdata_root;

// Convolutional models (relative to the test data root) that OpenCV 4.6 imports and runs.
const std::vector<std::string> kWorkingModels = {
    "pytorch-converted/test_Conv2d",
    "pytorch-converted/test_Conv2d_depthwise",
    "pytorch-converted/test_Conv2d_depthwise_padded",
    "pytorch-converted/test_Conv2d_depthwise_strided",
    "pytorch-converted/test_Conv2d_depthwise_with_multiplier",
    "pytorch-converted/test_Conv2d_dilated",
    "pytorch-converted/test_Conv2d_groups",
    "pytorch-converted/test_Conv2d_groups_thnn",
    "pytorch-converted/test_Conv2d_no_bias",
    "pytorch-converted/test_Conv2d_padding",
    "pytorch-converted/test_Conv2d_strided",
    "pytorch-converted/test_Conv1d",
    "pytorch-converted/test_Conv3d",
    "pytorch-converted/test_ConvTranspose2d",
    "pytorch-converted/test_MaxPool2d",
    "pytorch-converted/test_AvgPool2d",
    "pytorch-converted/test_BatchNorm2d_eval",
    "pytorch-converted/test_PReLU_2d_multiparam",
    "pytorch-operator/test_operator_conv",
    "node/test_basic_conv_with_padding",  // x and W both inputs
    "node/test_conv_with_strides_and_asymmetric_padding",
    "node/test_maxpool_2d_default",
    "node/test_globalaveragepool",
};

std::vector<std::pair<std::string, cv::Mat>> reference_inputs(const fs::path& dir) {
  std::vector<std::pair<std::string, cv::Mat>> inputs;
  for (int k = 0;; ++k) {
    const fs::path p = dir / "test_data_set_0" / ("input_" + std::to_string(k) + ".pb");
    if (!fs::exists(p)) {
      break;
    }
    const FloatTensor t = read_tensor_proto(p.string());
    inputs.emplace_back(k == 0 && !fs::exists(dir / "test_data_set_0/input_1.pb") ? "" : t.name,
                        t.to_mat());
  }
  return inputs;
}

TEST(OnnxTensor, ReaderMatchesOpenCvsOwnReader) {
  const fs::path root = onnx_testdata_root();
  for (const char* rel : {"pytorch-converted/test_Conv2d/test_data_set_0/input_0.pb",
                          "pytorch-converted/test_Conv2d/test_data_set_0/output_0.pb",
                          "pytorch-operator/test_operator_conv/test_data_set_0/input_0.pb",
                          "node/test_basic_conv_with_padding/test_data_set_0/input_1.pb"}) {
    const FloatTensor t = read_tensor_proto((root / rel).string());
    const cv::Mat ours = t.to_mat();
    const cv::Mat theirs = cv::dnn::readTensorFromONNX((root / rel).string());
    ASSERT_EQ(ours.dims, theirs.dims) << rel;
    for (int d = 0; d < ours.dims; ++d) {
      EXPECT_EQ(ours.size[d], theirs.size[d]) << rel;
    }
    EXPECT_EQ(cv::norm(ours.reshape(1, 1), theirs.reshape(1, 1), cv::NORM_INF), 0.0) << rel;
  }
  const FloatTensor x = read_tensor_proto(
      (root / "pytorch-converted/test_Conv2d/test_data_set_0/input_0.pb").string());
  EXPECT_EQ(x.dims, (std::vector<std::int64_t>{2, 3, 7, 5}));
  EXPECT_EQ(x.values.size(), 210u);
}

TEST(OnnxTensor, ParsesPackedAndUnpackedEncodings) {
  // dims [2, 3] (unpacked varints), data_type 1, name "t", float_data packed 1..6.
  std::vector<std::uint8_t> b = {0x08, 2, 0x08, 3, 0x10, 1, 0x42, 1, 't', 0x22, 24};
  for (int i = 1; i <= 6; ++i) {
    const float f = static_cast<float>(i);
    std::uint32_t u;
    std::memcpy(&u, &f, 4);
    for (int k = 0; k < 4; ++k) {
      b.push_back(static_cast<std::uint8_t>(u >> (8 * k)));
    }
  }
  FloatTensor t = parse_tensor_proto(b.data(), b.size());
  EXPECT_EQ(t.name, "t");
  EXPECT_EQ(t.dims, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(t.values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  // The same with packed dims (field 1, length 2) and raw_data (field 9).
  std::vector<std::uint8_t> c = {0x0a, 2, 2, 3, 0x10, 1, 0x4a, 24};
  c.insert(c.end(), b.begin() + 11, b.end());
  t = parse_tensor_proto(c.data(), c.size());
  EXPECT_EQ(t.dims, (std::vector<std::int64_t>{2, 3}));
  EXPECT_EQ(t.values, (std::vector<float>{1, 2, 3, 4, 5, 6}));
  // Errors: truncated, wrong element count, wrong type.
  EXPECT_THROW(parse_tensor_proto(c.data(), c.size() - 3), TensorError);
  std::vector<std::uint8_t> wrong_count = c;
  wrong_count[3] = 4;  // dims [2, 4] but 6 values
  EXPECT_THROW(parse_tensor_proto(wrong_count.data(), wrong_count.size()), TensorError);
  std::vector<std::uint8_t> int_type = c;
  int_type[5] = 7;  // INT64
  try {
    parse_tensor_proto(int_type.data(), int_type.size(), "x.pb");
    FAIL() << "no error for an INT64 tensor";
  } catch (const TensorError& e) {
    EXPECT_NE(std::string(e.what()).find("x.pb: only FLOAT tensors"), std::string::npos);
  }
  EXPECT_THROW(read_tensor_proto("/nonexistent/input_0.pb"), TensorError);
}

TEST(OnnxModels, OpenCvOutputsMatchTheReferenceWithin1e4) {
  const fs::path root = onnx_testdata_root();
  std::printf("\n| model | input | max abs error |\n|---|---|---|\n");
  for (const auto& rel : kWorkingModels) {
    const fs::path dir = root / rel;
    OnnxModel model((dir / "model.onnx").string());
    const auto inputs = reference_inputs(dir);
    ASSERT_FALSE(inputs.empty()) << rel;
    const FloatTensor ref = read_tensor_proto((dir / "test_data_set_0" / "output_0.pb").string());
    const cv::Mat out = model.forward(inputs);
    ASSERT_EQ(out.total(), ref.element_count()) << rel;
    const double err = cv::norm(out.reshape(1, 1), ref.to_mat().reshape(1, 1), cv::NORM_INF);
    std::string shape;
    for (int d = 0; d < inputs[0].second.dims; ++d) {
      shape += (d ? "x" : "") + std::to_string(inputs[0].second.size[d]);
    }
    std::printf("| %s | %s%s | %.3g |\n", rel.c_str(), shape.c_str(),
                inputs.size() > 1 ? " (+W)" : "", err);
    EXPECT_LE(err, 1e-4) << rel;
  }
  std::fflush(stdout);
}

TEST(OnnxModels, UnsupportedModelsAreReportedNotHidden) {
  const fs::path root = onnx_testdata_root();
  // ConvInteger is not implemented by OpenCV 4.6's importer: a clear error naming the file.
  const std::string path = (root / "node/test_basic_convinteger/model.onnx").string();
  try {
    OnnxModel m(path);
    FAIL() << "ConvInteger unexpectedly imported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
  EXPECT_THROW(OnnxModel("/nonexistent/model.onnx"), std::runtime_error);
}

float at4(const cv::Mat& blob, int c, int y, int x) {
  const int idx[4] = {0, c, y, x};
  return blob.at<float>(idx);
}

CnnSettings conv2d_options() {
  CnnSettings o;
  o.model_path = (onnx_testdata_root() / "pytorch-converted/test_Conv2d/model.onnx").string();
  o.input_width = 5;  // the model's 7 x 5 input (conv 3x2 -> 4 channels, 5 x 4)
  o.input_height = 7;
  return o;
}

TEST(CnnExtractor, PreprocessingAppliesScaleMeanStdAndChannelOrder) {
  CnnSettings o = conv2d_options();
  const cv::Mat img(7, 5, CV_8UC3, cv::Scalar(10, 20, 30));  // B, G, R
  {
    CnnExtractor ex(o);  // defaults: BGR order, ImageNet means, scale 1, std 1
    const cv::Mat blob = ex.preprocess(img);
    ASSERT_EQ(blob.dims, 4);
    EXPECT_EQ(blob.size[1], 3);
    EXPECT_FLOAT_EQ(at4(blob, 0, 3, 2), static_cast<float>(10 - 103.939));
    EXPECT_FLOAT_EQ(at4(blob, 1, 0, 0), static_cast<float>(20 - 116.779));
    EXPECT_FLOAT_EQ(at4(blob, 2, 6, 4), static_cast<float>(30 - 123.68));
  }
  o.swap_rb = true;
  o.scale = 1.0 / 255.0;
  o.mean_rgb = {0.485, 0.456, 0.406};
  o.std_rgb = {0.229, 0.224, 0.225};
  CnnExtractor ex(o);
  const cv::Mat blob = ex.preprocess(img);
  EXPECT_NEAR(at4(blob, 0, 1, 1), (30 / 255.0 - 0.485) / 0.229, 1e-5);  // R first
  EXPECT_NEAR(at4(blob, 1, 1, 1), (20 / 255.0 - 0.456) / 0.224, 1e-5);
  EXPECT_NEAR(at4(blob, 2, 1, 1), (10 / 255.0 - 0.406) / 0.225, 1e-5);
}

TEST(CnnExtractor, ExtractEqualsTheNetworkOnOpenCvsOwnBlob) {
  CnnExtractor ex(conv2d_options());
  EXPECT_EQ(ex.id(), "cnn");
  EXPECT_EQ(ex.dim(), 4 * 5 * 4);
  EXPECT_EQ(ex.version(), "cnn/1:model.onnx");
  cv::RNG rng(5);
  cv::Mat img(40, 30, CV_8UC3);  // resized to 5 x 7 first
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
  std::vector<float> f;
  ex.extract(img, f);
  ASSERT_EQ(f.size(), 80u);
  // Independent preprocessing: cv::dnn::blobFromImage subtracts the (B, G, R) mean.
  cv::Mat small;
  cv::resize(img, small, cv::Size(5, 7), 0, 0, cv::INTER_AREA);
  const cv::Mat blob = cv::dnn::blobFromImage(small, 1.0, cv::Size(5, 7),
                                              cv::Scalar(103.939, 116.779, 123.68), false, false);
  cv::dnn::Net net = cv::dnn::readNetFromONNX(conv2d_options().model_path);
  net.setInput(blob);
  const cv::Mat expect = net.forward();
  ASSERT_EQ(expect.total(), 80u);
  for (int k = 0; k < 80; ++k) {
    EXPECT_NEAR(f[k], expect.ptr<float>()[k], 1e-4) << k;
  }
}

TEST(CnnExtractor, NamedOutputLayerAndBadLayerName) {
  CnnSettings o = conv2d_options();
  CnnExtractor whole(o);
  const auto layers = whole.model().layer_names();
  ASSERT_FALSE(layers.empty());
  o.output_layer = layers.back();
  CnnExtractor named(o);
  EXPECT_EQ(named.dim(), whole.dim());
  o.output_layer = "no_such_layer";
  EXPECT_THROW(CnnExtractor{o}, std::runtime_error);
}

TEST(CnnPipeline, FitSaveLoadWithARelativeModelPath) {
  const fs::path dir =
      fs::temp_directory_path() / ("roachlab_vision_cnn_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::copy_file(conv2d_options().model_path, dir / "net.onnx",
                fs::copy_options::overwrite_existing);
  VisionSettings cfg = default_config("cnn");
  cfg.cnn = conv2d_options();
  cfg.cnn.model_path = (dir / "net.onnx").string();
  FeaturePipeline p(cfg);
  EXPECT_EQ(p.label(), "cnn/1:net.onnx+proj5");
  std::vector<cv::Mat> images;
  cv::RNG rng(9);
  for (int i = 0; i < 6; ++i) {
    cv::Mat img(7, 5, CV_8UC3);
    rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(255));
    images.push_back(img);
  }
  p.fit_normalisation(images);
  EXPECT_TRUE(p.config().raw_norm.empty());  // paper: fc8 projected without standardisation
  VisionSettings saved = p.config();
  saved.cnn.model_path = "net.onnx";  // stored relative to the file
  save_config(saved, (dir / "features.cfg").string());
  FeaturePipeline q = FeaturePipeline::load((dir / "features.cfg").string());
  for (const auto& img : images) {
    const auto a = p.features(img);
    EXPECT_EQ(a.size(), 6u);
    EXPECT_EQ(a, q.features(img));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace roachlab::vision
