// A numbered sequence of image files (the vision-feature service's `images:<pattern>` source),
// decoded with cv::imread, the decoder `--fit-images` and the lab photos' feature fits use.
// (OpenCV's VideoCapture opens such a pattern through FFmpeg, whose JPEG decode differs from
// cv::imread's by a few grey levels: up to 0.31 in the normalised features, enough to move the
// features of the very photos a normalisation was fitted on to mean 0.12, sd 1.03.)
#pragma once

#include <opencv2/core.hpp>
#include <string>

namespace roachlab::vision {

class ImageSequence {
 public:
  // `pattern` holds exactly one printf integer conversion (%d, %04d, ...), e.g. frames/%04d.jpg.
  // The sequence starts at index 0, or 1 when there is no file for 0, and ends at the first
  // missing index. Throws std::invalid_argument for a pattern without exactly one such
  // conversion (or with any other conversion) and std::runtime_error when neither the index 0 nor
  // the index 1 file exists.
  explicit ImageSequence(std::string pattern);

  // The next image (BGR, 8 bit) into `bgr`; false at the end of the sequence. A file that exists
  // but does not decode throws std::runtime_error naming it (a corrupt frame is the caller's to
  // count and skip: next() moves past it).
  bool next(cv::Mat& bgr);

  int index() const { return index_; }  // of the image next() returns next
  std::string path(int index) const;

 private:
  std::string pattern_;
  int index_ = 0;
};

}  // namespace roachlab::vision
