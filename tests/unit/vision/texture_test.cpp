// Behaviour of the texture descriptor on synthetic images.
#include "roachlab/vision/texture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace roachlab::vision {
namespace {

// Index of a named value in the descriptor.
int index_of(const std::string& name) {
  const auto names = TextureExtractor::value_names();
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) {
      return static_cast<int>(i);
    }
  }
  ADD_FAILURE() << "no value named " << name;
  return 0;
}

cv::Mat noise_image(int w, int h, unsigned seed, double lo, double hi) {
  cv::RNG rng(seed);
  cv::Mat img(h, w, CV_8UC3);
  rng.fill(img, cv::RNG::UNIFORM, cv::Scalar::all(lo), cv::Scalar::all(hi));
  cv::GaussianBlur(img, img, cv::Size(5, 5), 1.0);
  return img;
}

// Vertical stripes of the given period (pixels).
cv::Mat stripes(int period) {
  cv::Mat img(227, 227, CV_8UC3);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const double v = 128 + 60 * std::sin(2 * 3.14159265358979 * x / period);
      img.at<cv::Vec3b>(y, x) = cv::Vec3b::all(cv::saturate_cast<uchar>(v));
    }
  }
  return img;
}

TEST(Texture, LayoutAndNames) {
  TextureExtractor tex;
  EXPECT_EQ(tex.id(), "texture");
  EXPECT_EQ(tex.version(), "texture/1");
  EXPECT_EQ(tex.dim(), 41);
  EXPECT_EQ(TextureExtractor::value_names().size(), 41u);
  std::vector<float> f;
  tex.extract(noise_image(227, 227, 1, 40, 200), f);
  ASSERT_EQ(f.size(), 41u);
  // The LBP histograms each sum to 1.
  for (const char* scale : {"lbp_s1_", "lbp_s2_"}) {
    double sum = 0;
    for (int b = 0; b < 10; ++b) {
      sum += f[index_of(scale + std::to_string(b))];
    }
    EXPECT_NEAR(sum, 1.0, 1e-5) << scale;
  }
}

TEST(Texture, DeterministicAcrossCallsAndInstances) {
  const cv::Mat img = noise_image(300, 200, 7, 0, 255);
  TextureExtractor a, b;
  std::vector<float> fa1, fa2, fb;
  a.extract(img, fa1);
  a.extract(noise_image(100, 100, 9, 0, 255), fa2);  // scratch buffers reused in between
  a.extract(img, fa2);
  b.extract(img, fb);
  EXPECT_EQ(fa1, fa2);
  EXPECT_EQ(fa1, fb);
}

TEST(Texture, FlatImageHasNoGradientAndOneLbpCode) {
  const cv::Mat flat(227, 227, CV_8UC3, cv::Scalar(90, 120, 150));
  TextureExtractor tex;
  std::vector<float> f;
  tex.extract(flat, f);
  EXPECT_LT(f[index_of("s0_log_grad_mean")], -13.0f);  // log(0 + 1e-6)
  EXPECT_FLOAT_EQ(f[index_of("lbp_s1_8")], 1.0f);      // every neighbour >= centre
  EXPECT_NEAR(f[index_of("lab_L_std")], 0.0f, 1e-3);
  EXPECT_GT(f[index_of("lab_L_mean")], 10.0f);
}

TEST(Texture, ResizesToTheInputSizeFirst) {
  // A 2x pixel-replicated copy shrinks back (INTER_AREA averages 2x2 blocks) to the original.
  const cv::Mat img = noise_image(227, 227, 3, 20, 230);
  cv::Mat big;
  cv::resize(img, big, cv::Size(454, 454), 0, 0, cv::INTER_NEAREST);
  TextureExtractor tex;
  std::vector<float> f, g;
  tex.extract(img, f);
  tex.extract(big, g);
  ASSERT_EQ(f.size(), g.size());
  for (std::size_t k = 0; k < f.size(); ++k) {
    EXPECT_NEAR(f[k], g[k], 1e-4) << TextureExtractor::value_names()[k];
  }
  // A configured input size changes what is measured.
  TextureExtractor small(TextureSettings{64, 64});
  std::vector<float> h;
  small.extract(img, h);
  EXPECT_NE(h, f);
}

TEST(Texture, FineAndCoarseTextureDifferAcrossScales) {
  TextureExtractor tex;
  std::vector<float> fine, coarse;
  tex.extract(stripes(3), fine);
  tex.extract(stripes(24), coarse);
  const int s0 = index_of("s0_log_grad_mean");
  const int s3 = index_of("s3_log_grad_mean");
  // Fine stripes are smoothed away by the pyramid; coarse stripes keep (relatively) their
  // gradient at low resolution.
  EXPECT_GT(fine[s0] - fine[s3], coarse[s0] - coarse[s3] + 1.0f);
}

TEST(Texture, GreyStatisticsIgnoreGainAndOffset) {
  const cv::Mat img = noise_image(227, 227, 11, 60, 160);
  cv::Mat brighter;
  img.convertTo(brighter, -1, 1.3, 10.0);  // stays below 255: no clipping
  TextureExtractor tex;
  std::vector<float> f, g;
  tex.extract(img, f);
  tex.extract(brighter, g);
  for (int k = 9; k < 41; ++k) {  // every grey statistic (gradients, LoG, LBP)
    EXPECT_NEAR(f[k], g[k], 0.03) << TextureExtractor::value_names()[k];
  }
  EXPECT_GT(g[index_of("lab_L_mean")], f[index_of("lab_L_mean")] + 5.0f);
}

TEST(Texture, GreyAndBgraInputsMatchTheirBgrEquivalent) {
  const cv::Mat bgr = noise_image(227, 227, 5, 0, 255);
  cv::Mat grey, grey_bgr, bgra;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::cvtColor(grey, grey_bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  TextureExtractor tex;
  std::vector<float> a, b, c, d;
  tex.extract(grey, a);
  tex.extract(grey_bgr, b);
  tex.extract(bgra, c);
  tex.extract(bgr, d);
  EXPECT_EQ(a, b);
  EXPECT_EQ(c, d);
}

TEST(Texture, RejectsUnusableImages) {
  TextureExtractor tex;
  std::vector<float> f;
  EXPECT_THROW(tex.extract(cv::Mat(), f), ImageError);
  EXPECT_THROW(tex.extract(cv::Mat(50, 50, CV_32FC3, cv::Scalar::all(0.5)), f), ImageError);
  EXPECT_THROW(tex.extract(cv::Mat(50, 50, CV_8UC2, cv::Scalar::all(5)), f), ImageError);
  EXPECT_THROW(TextureExtractor(TextureSettings{8, 227}), std::invalid_argument);
}

}  // namespace
}  // namespace roachlab::vision
