// Extractor -> projection -> normalisation -> constant 1, fitting, and save/load.
#include "roachlab/vision/pipeline.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "roachlab/vision/evaluation.hpp"

namespace roachlab::vision {
namespace {

namespace fs = std::filesystem;

// Synthetic "terrains": blurred noise with varying brightness, contrast and grain.
std::vector<cv::Mat> synthetic_images(int n) {
  std::vector<cv::Mat> out;
  cv::RNG rng(1234);
  for (int i = 0; i < n; ++i) {
    cv::Mat img(227, 227, CV_8UC3);
    const double lo = rng.uniform(0.0, 100.0);
    rng.fill(img, cv::RNG::UNIFORM, cv::Scalar(lo, lo * 0.8, lo * 1.1),
             cv::Scalar::all(lo + rng.uniform(50.0, 150.0)));
    const int k = 1 + 2 * (i % 4);
    cv::GaussianBlur(img, img, cv::Size(k, k), 0.0);
    out.push_back(img);
  }
  return out;
}

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() /
         ("roachlab_vision_pipeline_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Pipeline, FeaturesAreDPlusOneNormalisedOnTheFitSetWithAConstantOne) {
  FeaturePipeline p(default_config("texture"));
  EXPECT_FALSE(p.fitted());
  EXPECT_EQ(p.raw_dim(), TextureExtractor::kDim);
  EXPECT_EQ(p.output_dim(), 6);
  EXPECT_EQ(p.label(), "texture/1+proj5");
  const auto images = synthetic_images(12);
  EXPECT_THROW(p.features(images[0]), std::logic_error);
  p.fit_normalisation(images);
  ASSERT_TRUE(p.fitted());
  EXPECT_EQ(p.config().raw_dim, TextureExtractor::kDim);
  std::vector<std::vector<float>> feats;
  for (const auto& img : images) {
    feats.push_back(p.features(img));
    ASSERT_EQ(feats.back().size(), 6u);
    EXPECT_EQ(feats.back()[5], 1.0f);
  }
  for (int j = 0; j < 5; ++j) {
    double sum = 0, sq = 0;
    for (const auto& f : feats) {
      sum += f[j];
      sq += f[j] * f[j];
    }
    EXPECT_NEAR(sum / 12, 0.0, 1e-4) << j;
    EXPECT_NEAR(sq / 12, 1.0, 1e-3) << j;
  }
}

TEST(Pipeline, ProjectionMatchesTheDocumentedComputation) {
  FeaturePipeline p(default_config("texture"));
  const auto images = synthetic_images(6);
  p.fit_normalisation(images);
  std::vector<float> raw, out;
  p.extract_raw(images[2], raw);
  p.features_from_raw(raw, out);
  const VisionSettings& c = p.config();
  const RandomProjection w(TextureExtractor::kDim, 5, 0);
  for (int j = 0; j < 5; ++j) {
    double z = 0;
    for (int i = 0; i < TextureExtractor::kDim; ++i) {
      z += (raw[i] - c.raw_norm.mean[i]) / c.raw_norm.stddev[i] * w.weight(i, j);
    }
    EXPECT_NEAR(out[j], (z - c.projected_norm.mean[j]) / c.projected_norm.stddev[j], 1e-4);
  }
}

TEST(Pipeline, SavedAndLoadedPipelineGivesIdenticalFeatures) {
  VisionSettings cfg = default_config("texture");
  cfg.projection_dim = 12;
  FeaturePipeline p(cfg);
  const auto images = synthetic_images(8);
  p.fit_normalisation(images);
  const fs::path path = temp_file("saved.cfg");
  p.save(path.string());
  FeaturePipeline q = FeaturePipeline::load(path.string());
  fs::remove(path);
  EXPECT_EQ(q.output_dim(), 13);
  EXPECT_EQ(q.label(), "texture/1+proj12");
  for (const auto& img : images) {
    EXPECT_EQ(p.features(img), q.features(img));
  }
}

TEST(Pipeline, WithoutRawStandardisationTheRawDescriptorIsProjectedDirectly) {
  VisionSettings cfg = default_config("texture");
  cfg.standardise_raw = false;
  FeaturePipeline p(cfg);
  const auto images = synthetic_images(5);
  std::vector<float> raw, projected;
  p.extract_raw(images[0], raw);
  p.project(raw, projected);  // needs no fitting
  std::vector<float> expect;
  RandomProjection(TextureExtractor::kDim, 5, 0).apply(raw, expect);
  EXPECT_EQ(projected, expect);
  p.fit_normalisation(images);
  EXPECT_TRUE(p.config().raw_norm.empty());
  EXPECT_EQ(p.features(images[0]).size(), 6u);
}

TEST(Pipeline, RejectsInconsistentConfigsAndInputs) {
  VisionSettings cfg = default_config("texture");
  cfg.raw_dim = 7;  // fitted for another extractor
  cfg.raw_norm.mean.assign(7, 0.0f);
  cfg.raw_norm.stddev.assign(7, 1.0f);
  cfg.projected_norm.mean.assign(5, 0.0f);
  cfg.projected_norm.stddev.assign(5, 1.0f);
  EXPECT_THROW(FeaturePipeline{cfg}, ConfigError);
  FeaturePipeline p(default_config("texture"));
  EXPECT_THROW(p.fit_normalisation(synthetic_images(1)), std::invalid_argument);
  EXPECT_THROW(p.fit_normalisation_raw({{1.0f, 2.0f}, {3.0f, 4.0f}}), std::invalid_argument);
  std::vector<float> out;
  EXPECT_THROW(p.project(std::vector<float>(TextureExtractor::kDim, 0.0f), out), std::logic_error);
}

}  // namespace
}  // namespace roachlab::vision

TEST(VisionEvaluation, NearestRowAndLeaveOneOutNearestNeighbour) {
  const std::vector<std::vector<float>> rows{{0, 0}, {0, 1}, {5, 5}, {5, 6}};
  const std::vector<int> labels{0, 0, 1, 1};
  double d = 0;
  EXPECT_EQ(roachlab::vision::nearest_row(rows, {4.9f, 5.2f}, -1, &d), 2);
  EXPECT_NEAR(d, std::hypot(0.1, 0.2), 1e-6);
  EXPECT_EQ(roachlab::vision::nearest_row(rows, {5, 5}, 2), 3);  // itself skipped
  const auto cm = roachlab::vision::leave_one_out_nearest_neighbour(rows, labels, {"a", "b"});
  EXPECT_EQ(cm.correct(), 4);
  // a sample whose nearest other sample is of the other class counts as wrong
  const auto bad = roachlab::vision::leave_one_out_nearest_neighbour(
      {{0, 0}, {10, 10}, {0.5f, 0}, {11, 10}}, {0, 0, 1, 1}, {"a", "b"});
  EXPECT_EQ(bad.correct(), 0);
  EXPECT_THROW(roachlab::vision::distance({1, 2}, {1}), std::invalid_argument);
}
