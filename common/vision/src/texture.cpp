#include "roachlab/vision/texture.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace roachlab::vision {
namespace {

constexpr int kScales = 4;
constexpr int kLbpBins = 10;
constexpr int kLbpFirstScale = 1;
constexpr int kLbpScales = 2;
constexpr float kLbpTolerance = 1e-4f;
static_assert(9 + 3 * kScales + kLbpBins * kLbpScales == TextureExtractor::kDim,
              "descriptor layout");

// Rotation-invariant uniform LBP (riu2): a pattern with at most 2 circular 0/1 transitions maps
// to its number of set bits (0..8), every other pattern to bin 9.
std::array<std::uint8_t, 256> make_riu2_table() {
  std::array<std::uint8_t, 256> table{};
  for (int code = 0; code < 256; ++code) {
    int transitions = 0;
    int ones = 0;
    for (int b = 0; b < 8; ++b) {
      const int bit = (code >> b) & 1;
      const int next = (code >> ((b + 1) % 8)) & 1;
      transitions += bit != next ? 1 : 0;
      ones += bit;
    }
    table[code] = static_cast<std::uint8_t>(transitions <= 2 ? ones : 9);
  }
  return table;
}

// Mean, standard deviation and skewness of each channel of a CV_32FC3 image.
void channel_moments(const cv::Mat& img, float* out) {
  std::array<double, 3> s1{}, s2{}, s3{};
  double n = 0.0;
  // Two passes: means first, then central moments (numerically stable).
  for (int y = 0; y < img.rows; ++y) {
    const float* p = img.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        s1[c] += p[3 * x + c];
      }
    }
  }
  n = static_cast<double>(img.rows) * img.cols;
  std::array<double, 3> mean{};
  for (int c = 0; c < 3; ++c) {
    mean[c] = s1[c] / n;
  }
  for (int y = 0; y < img.rows; ++y) {
    const float* p = img.ptr<float>(y);
    for (int x = 0; x < img.cols; ++x) {
      for (int c = 0; c < 3; ++c) {
        const double d = p[3 * x + c] - mean[c];
        const double d2 = d * d;
        s2[c] += d2;
        s3[c] += d2 * d;
      }
    }
  }
  for (int c = 0; c < 3; ++c) {
    const double var = s2[c] / n;
    const double sd = std::sqrt(var);
    const double skew = sd > 1e-6 ? (s3[c] / n) / (var * sd) : 0.0;
    out[3 * c + 0] = static_cast<float>(mean[c]);
    out[3 * c + 1] = static_cast<float>(sd);
    out[3 * c + 2] = static_cast<float>(skew);
  }
}

// riu2 LBP histogram (radius 1, 8 neighbours) over the interior pixels of a CV_32F image,
// normalised to sum 1.
void lbp_histogram(const cv::Mat& img, const std::array<std::uint8_t, 256>& table, float* out) {
  std::array<int, kLbpBins> hist{};
  for (int y = 1; y + 1 < img.rows; ++y) {
    const float* up = img.ptr<float>(y - 1);
    const float* mid = img.ptr<float>(y);
    const float* dn = img.ptr<float>(y + 1);
    for (int x = 1; x + 1 < img.cols; ++x) {
      // Levels are in units of the grey standard deviation; the tolerance keeps float rounding
      // (e.g. in flat or saturated regions after pyrDown) from flipping bits.
      const float c = mid[x] - kLbpTolerance;
      const int code = (up[x - 1] >= c ? 1 : 0) | (up[x] >= c ? 2 : 0) | (up[x + 1] >= c ? 4 : 0) |
                       (mid[x + 1] >= c ? 8 : 0) | (dn[x + 1] >= c ? 16 : 0) |
                       (dn[x] >= c ? 32 : 0) | (dn[x - 1] >= c ? 64 : 0) |
                       (mid[x - 1] >= c ? 128 : 0);
      ++hist[table[code]];
    }
  }
  const double n = static_cast<double>(img.rows - 2) * (img.cols - 2);
  for (int b = 0; b < kLbpBins; ++b) {
    out[b] = n > 0 ? static_cast<float>(hist[b] / n) : 0.0f;
  }
}

}  // namespace

TextureExtractor::TextureExtractor(TextureSettings options) : options_(options) {
  if (options_.width < 16 || options_.height < 16 || options_.width > 4096 ||
      options_.height > 4096) {
    throw std::invalid_argument("texture input size must be within 16..4096 pixels, got " +
                                std::to_string(options_.width) + "x" +
                                std::to_string(options_.height));
  }
}

void TextureExtractor::extract(const cv::Mat& image, std::vector<float>& out) {
  static const std::array<std::uint8_t, 256> kRiu2 = make_riu2_table();
  out.assign(kDim, 0.0f);
  float* f = out.data();

  bgr_ = resize_to(to_bgr8(image), options_.width, options_.height);

  // ---- colour moments in Lab (L 0..100, a and b roughly -100..100) ----
  bgr_.convertTo(bgr_f_, CV_32F, 1.0 / 255.0);
  cv::cvtColor(bgr_f_, lab_, cv::COLOR_BGR2Lab);
  channel_moments(lab_, f);
  f += 9;

  // ---- grey pyramid, each level divided by the mean grey level (gain-invariant) ----
  cv::cvtColor(bgr_f_, grey_, cv::COLOR_BGR2GRAY);
  cv::Scalar grey_mean, grey_sd;
  cv::meanStdDev(grey_, grey_mean, grey_sd);
  const double inv_sd = 1.0 / std::max(grey_sd[0], 1.0 / 255.0);
  grey_.convertTo(level_[0], CV_32F, inv_sd, -grey_mean[0] * inv_sd);
  for (int s = 1; s < kScales; ++s) {
    cv::pyrDown(level_[s - 1], level_[s]);
  }

  // log-energies are additive under a contrast change and closer to Gaussian within a class.
  auto log_energy = [](double v) { return static_cast<float>(std::log(v + 1e-6)); };
  for (int s = 0; s < kScales; ++s) {
    const cv::Mat& lv = level_[s];
    cv::Sobel(lv, dx_, CV_32F, 1, 0, 3, 1.0 / 8.0);
    cv::Sobel(lv, dy_, CV_32F, 0, 1, 3, 1.0 / 8.0);
    cv::magnitude(dx_, dy_, mag_);
    cv::Scalar mag_mean, mag_sd;
    cv::meanStdDev(mag_, mag_mean, mag_sd);
    cv::GaussianBlur(lv, blur_, cv::Size(7, 7), 1.0, 1.0, cv::BORDER_REFLECT_101);
    cv::Laplacian(blur_, lap_, CV_32F, 1);
    const double log_response = cv::norm(lap_, cv::NORM_L1) / static_cast<double>(lap_.total());
    f[0] = log_energy(mag_mean[0]);
    f[1] = log_energy(mag_sd[0]);
    f[2] = log_energy(log_response);
    f += 3;
  }
  for (int s = kLbpFirstScale; s < kLbpFirstScale + kLbpScales; ++s) {
    lbp_histogram(level_[s], kRiu2, f);
    f += kLbpBins;
  }
}

std::vector<std::string> TextureExtractor::value_names() {
  std::vector<std::string> names;
  for (const char* ch : {"L", "a", "b"}) {
    for (const char* m : {"mean", "std", "skew"}) {
      names.push_back(std::string("lab_") + ch + "_" + m);
    }
  }
  for (int s = 0; s < kScales; ++s) {
    const std::string p = "s" + std::to_string(s) + "_";
    names.push_back(p + "log_grad_mean");
    names.push_back(p + "log_grad_std");
    names.push_back(p + "log_abs_log");
  }
  for (int s = kLbpFirstScale; s < kLbpFirstScale + kLbpScales; ++s) {
    for (int b = 0; b < kLbpBins; ++b) {
      names.push_back("lbp_s" + std::to_string(s) + "_" + std::to_string(b));
    }
  }
  return names;
}

}  // namespace roachlab::vision
