// The images:<pattern> source: numbered files read with cv::imread (the decoder the feature
// normalisation is fitted with), from index 0 or 1 to the first missing one; a corrupt file is an
// error naming it and the sequence moves past it; patterns with other than one integer
// conversion are refused.
#include "roachlab/vision/image_sequence.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace fs = std::filesystem;
using roachlab::vision::ImageSequence;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("rl_seq_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

cv::Mat frame(int k) {
  cv::Mat m(24, 32, CV_8UC3);
  cv::RNG rng(100 + static_cast<std::uint64_t>(k));  // the same frame for the same k
  rng.fill(m, cv::RNG::UNIFORM, 0, 255);
  m.row(0).setTo(cv::Scalar(k * 40, 0, 0));
  return m;
}

}  // namespace

TEST(VisionImageSequence, ReadsNumberedFilesAsImreadDoesAndStopsAtAGap) {
  const fs::path d = temp_dir();
  for (int k = 1; k <= 3; ++k)  // starts at 1: no frame 0
    ASSERT_TRUE(cv::imwrite((d / cv::format("f%03d.jpg", k)).string(), frame(k)));
  ASSERT_TRUE(cv::imwrite((d / "f005.jpg").string(), frame(5)));  // after a gap: not reached
  ImageSequence seq((d / "f%03d.jpg").string());
  EXPECT_EQ(seq.index(), 1);
  cv::Mat got;
  for (int k = 1; k <= 3; ++k) {
    ASSERT_TRUE(seq.next(got)) << k;
    const cv::Mat ref = cv::imread((d / cv::format("f%03d.jpg", k)).string(), cv::IMREAD_COLOR);
    ASSERT_EQ(got.size(), ref.size());
    EXPECT_EQ(cv::norm(got, ref, cv::NORM_INF), 0.0) << "frame " << k << " decoded differently";
  }
  EXPECT_FALSE(seq.next(got));
  fs::remove_all(d);
}

TEST(VisionImageSequence, ACorruptFileIsNamedAndSkipped) {
  const fs::path d = temp_dir();
  ASSERT_TRUE(cv::imwrite((d / "f0.png").string(), frame(0)));
  std::ofstream(d / "f1.png") << "not a png";
  ASSERT_TRUE(cv::imwrite((d / "f2.png").string(), frame(2)));
  ImageSequence seq((d / "f%d.png").string());
  cv::Mat got;
  ASSERT_TRUE(seq.next(got));
  try {
    seq.next(got);
    ADD_FAILURE() << "a corrupt file decoded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("f1.png"), std::string::npos) << e.what();
  }
  ASSERT_TRUE(seq.next(got));                             // moved past it
  EXPECT_EQ(cv::norm(got, frame(2), cv::NORM_INF), 0.0);  // PNG is lossless
  EXPECT_FALSE(seq.next(got));
  fs::remove_all(d);
}

TEST(VisionImageSequence, RefusesPatternsAndMissingSequences) {
  EXPECT_THROW(ImageSequence("frames/img.jpg"), std::invalid_argument);  // no conversion
  EXPECT_THROW(ImageSequence("f%d_%d.jpg"), std::invalid_argument);      // two
  EXPECT_THROW(ImageSequence("f%s.jpg"), std::invalid_argument);         // not an integer
  EXPECT_THROW(ImageSequence("f%04d%n.jpg"), std::invalid_argument);     // %n refused
  EXPECT_THROW(ImageSequence("/nonexistent/f%04d.jpg"), std::runtime_error);
  const fs::path d = temp_dir();
  ASSERT_TRUE(cv::imwrite((d / "100%_0.png").string(), frame(0)));
  EXPECT_NO_THROW(ImageSequence((d / "100%%_%d.png").string()));  // %% is a literal percent
  fs::remove_all(d);
}
