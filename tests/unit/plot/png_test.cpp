// roachlab_plot's PNG encoder: what it writes, OpenCV's own decoder (libpng) reads back pixel for
// pixel, for colour and grey images with padded rows; bad sizes are refused and an unwritable
// file is an error naming it. The charts drawn with it are tested in tests/unit/experiments.
#include "roachlab/plot/png.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

namespace {

namespace rp = roachlab::plot;

cv::Mat decode(const std::vector<std::uint8_t>& png, int flags) {
  return cv::imdecode(
      cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<std::uint8_t*>(png.data())),
      flags);
}

TEST(Png, ColourImageWithPaddedRowsDecodesToTheSamePixels) {
  const int w = 37, h = 23;
  const std::size_t stride = 3 * w + 5;  // padded rows, as a cv::Mat ROI has
  std::vector<std::uint8_t> px(stride * h, 0xEE);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        px[y * stride + 3 * x + c] = static_cast<std::uint8_t>((x * 7 + y * 13 + c * 101) & 0xFF);
  const auto png = rp::encode_png(px.data(), w, h, 3, stride);
  ASSERT_GE(png.size(), 8u);
  EXPECT_EQ(png[1], 'P');
  const cv::Mat back = decode(png, cv::IMREAD_COLOR);  // BGR, as the input
  ASSERT_EQ(back.cols, w);
  ASSERT_EQ(back.rows, h);
  int differ = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        differ += back.at<cv::Vec3b>(y, x)[c] != px[y * stride + 3 * x + c];
  EXPECT_EQ(differ, 0);
}

TEST(Png, GreyImageDecodesToTheSamePixels) {
  const int w = 16, h = 9;
  std::vector<std::uint8_t> px(w * h);
  for (int i = 0; i < w * h; ++i)
    px[i] = static_cast<std::uint8_t>(i * 3);
  const cv::Mat back = decode(rp::encode_png(px.data(), w, h, 1, w), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(back.type(), CV_8UC1);
  ASSERT_EQ(back.cols, w);
  for (int i = 0; i < w * h; ++i)
    ASSERT_EQ(back.at<std::uint8_t>(i / w, i % w), px[i]) << "pixel " << i;
}

TEST(Png, BadSizesAreRefusedAndAnUnwritableFileIsNamed) {
  std::vector<std::uint8_t> px(12);
  EXPECT_THROW(rp::encode_png(px.data(), 0, 1, 3, 12), std::invalid_argument);
  EXPECT_THROW(rp::encode_png(px.data(), 2, 2, 4, 8), std::invalid_argument);
  EXPECT_THROW(rp::encode_png(px.data(), 4, 1, 3, 11), std::invalid_argument);  // stride < row
  EXPECT_THROW(rp::encode_png(nullptr, 1, 1, 1, 1), std::invalid_argument);
  try {
    rp::write_png_file("/nonexistent-dir/x.png", px.data(), 2, 2, 3, 6);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.png"), std::string::npos);
  }
  const auto dir =
      std::filesystem::temp_directory_path() / ("png_test_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  rp::write_png_file((dir / "a.png").string(), px.data(), 2, 2, 3, 6);
  EXPECT_FALSE(cv::imread((dir / "a.png").string()).empty());
  EXPECT_FALSE(std::filesystem::exists(dir / "a.png.tmp"));
  std::filesystem::remove_all(dir);
}

}  // namespace
