#include "roachlab/vision/image_sequence.hpp"

#include <cctype>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>
#include <vector>

namespace roachlab::vision {

namespace {

// Number of integer conversions (%d, %0Nd, %Nd, %i, %u); -1 for any other conversion.
int integer_conversions(const std::string& p) {
  int count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%')
      continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < p.size() && (std::isdigit(static_cast<unsigned char>(p[j])) != 0))
      ++j;
    if (j >= p.size() || (p[j] != 'd' && p[j] != 'i' && p[j] != 'u'))
      return -1;
    ++count;
    i = j;
  }
  return count;
}

}  // namespace

ImageSequence::ImageSequence(std::string pattern) : pattern_(std::move(pattern)) {
  if (integer_conversions(pattern_) != 1)
    throw std::invalid_argument("image pattern '" + pattern_ +
                                "' needs exactly one integer conversion such as %04d");
  std::error_code ec;
  if (std::filesystem::exists(path(0), ec))
    index_ = 0;
  else if (std::filesystem::exists(path(1), ec))
    index_ = 1;
  else
    throw std::runtime_error("no image " + path(0) + " or " + path(1));
}

std::string ImageSequence::path(int index) const {
  std::vector<char> buf(pattern_.size() + 32);
  std::snprintf(buf.data(), buf.size(), pattern_.c_str(), index);
  return buf.data();
}

bool ImageSequence::next(cv::Mat& bgr) {
  const std::string p = path(index_);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(p, ec))
    return false;
  ++index_;
  bgr = cv::imread(p, cv::IMREAD_COLOR);
  if (bgr.empty())
    throw std::runtime_error("cannot decode image " + p);
  return true;
}

}  // namespace roachlab::vision
