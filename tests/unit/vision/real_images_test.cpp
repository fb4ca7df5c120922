// The real onboard-camera photos of carpet, gravel, styrofoam and turf must be told apart by the
// default (texture) features: nearest-centroid leave-one-out accuracy >= 90%.
// Every normalisation is fitted on the training fold only (the held-out photo never leaks).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/core.hpp>
#include <set>

#include "roachlab/vision/evaluation.hpp"
#include "roachlab/vision/pipeline.hpp"
#include "vision_test_util.hpp"

namespace roachlab::vision {
namespace {

using test::load_real_images;
using test::RealImage;
using test::terrain_names;
using Rows = std::vector<std::vector<float>>;

struct Dataset {
  std::vector<RealImage> images;
  Rows raw;
  std::vector<int> labels;
};

const Dataset& dataset() {
  static const Dataset d = [] {
    cv::setNumThreads(1);
    Dataset out;
    out.images = load_real_images();
    TextureExtractor tex;
    for (const auto& img : out.images) {
      std::vector<float> r;
      tex.extract(img.bgr, r);
      out.raw.push_back(r);
      out.labels.push_back(img.label);
    }
    return out;
  }();
  return d;
}

// Raw descriptor, standardised with statistics of the training fold.
void standardise_fold(const Rows& train, const std::vector<float>& held, Rows& train_out,
                      std::vector<float>& held_out) {
  const Standardisation s = Standardisation::fit(train);
  train_out = train;
  for (auto& r : train_out) {
    s.apply(r);
  }
  held_out = held;
  s.apply(held_out);
}

// The full pipeline (raw standardisation + projection to d + normalisation, constant 1 dropped
// since it does not affect distances), fitted on the training fold.
FoldTransform pipeline_fold(int d, std::uint32_t seed = 0) {
  return [d, seed](const Rows& train, const std::vector<float>& held, Rows& train_out,
                   std::vector<float>& held_out) {
    VisionSettings cfg = default_config("texture");
    cfg.projection_dim = d;
    cfg.projection_seed = seed;
    FeaturePipeline p(cfg);
    p.fit_normalisation_raw(train);
    train_out.resize(train.size());
    for (std::size_t i = 0; i < train.size(); ++i) {
      p.features_from_raw(train[i], train_out[i]);
      train_out[i].pop_back();
    }
    p.features_from_raw(held, held_out);
    held_out.pop_back();
  };
}

void print(const std::string& title, const ConfusionMatrix& cm) {
  std::printf("\n%s\n%s", title.c_str(), cm.to_markdown().c_str());
  std::fflush(stdout);
}

// Indices of the photos whose bytes are not an exact copy of an earlier photo.
std::vector<std::size_t> unique_indices(const std::vector<RealImage>& images) {
  std::vector<std::size_t> keep;
  std::set<std::vector<unsigned char>> seen;
  for (std::size_t i = 0; i < images.size(); ++i) {
    if (seen.insert(images[i].bytes).second) {
      keep.push_back(i);
    }
  }
  return keep;
}

TEST(RealImages, AllPhotosAre227AndTheDescriptorIsFinite) {
  const Dataset& d = dataset();
  ASSERT_EQ(d.images.size(), 40u);
  for (std::size_t i = 0; i < d.images.size(); ++i) {
    EXPECT_EQ(d.images[i].bgr.cols, 227) << d.images[i].name;
    EXPECT_EQ(d.images[i].bgr.rows, 227) << d.images[i].name;
    ASSERT_EQ(d.raw[i].size(), static_cast<std::size_t>(TextureExtractor::kDim));
    for (float v : d.raw[i]) {
      ASSERT_TRUE(std::isfinite(v)) << d.images[i].name;
    }
  }
}

TEST(RealImages, RawTextureDescriptorStandardisedLooAtLeast90Percent) {
  const Dataset& d = dataset();
  const ConfusionMatrix cm =
      leave_one_out_nearest_centroid(d.raw, d.labels, terrain_names(), standardise_fold);
  print("LOO nearest centroid, raw texture descriptor (41), standardised, 40 photos:", cm);
  EXPECT_EQ(cm.total(), 40);
  EXPECT_GE(cm.accuracy(), 0.90);
}

TEST(RealImages, ProjectedD5NormalisedLooAtLeast90Percent) {
  const Dataset& d = dataset();
  const ConfusionMatrix cm =
      leave_one_out_nearest_centroid(d.raw, d.labels, terrain_names(), pipeline_fold(5));
  print(
      "LOO nearest centroid, texture -> projection d=5 -> normalised (paper default), "
      "40 photos:",
      cm);
  EXPECT_GE(cm.accuracy(), 0.90);
}

TEST(RealImages, DeduplicatedSetStillAtLeast90Percent) {
  const Dataset& d = dataset();
  const auto keep = unique_indices(d.images);
  // The data README lists 7 byte-identical copies (gravel 0=1=2, 3=4, 5=6; carpet 4=5, 6=7;
  // turf 4=5): 33 distinct photos remain.
  ASSERT_EQ(keep.size(), 33u);
  Rows raw;
  std::vector<int> labels;
  for (std::size_t i : keep) {
    raw.push_back(d.raw[i]);
    labels.push_back(d.labels[i]);
  }
  const ConfusionMatrix std_cm =
      leave_one_out_nearest_centroid(raw, labels, terrain_names(), standardise_fold);
  print("LOO nearest centroid, raw texture descriptor standardised, 33 distinct photos:", std_cm);
  const ConfusionMatrix proj_cm =
      leave_one_out_nearest_centroid(raw, labels, terrain_names(), pipeline_fold(5));
  print("LOO nearest centroid, projection d=5 + normalised, 33 distinct photos:", proj_cm);
  EXPECT_GE(std_cm.accuracy(), 0.90);
  EXPECT_GE(proj_cm.accuracy(), 0.90);
}

// The projection is one random draw: print the accuracy for seed 0 (the paper's) and its spread
// over seeds 0..9, for several d.
TEST(RealImages, AccuracyAgainstProjectionDimAndSeed) {
  const Dataset& d = dataset();
  const auto keep = unique_indices(d.images);
  Rows raw;
  std::vector<int> labels;
  for (std::size_t i : keep) {
    raw.push_back(d.raw[i]);
    labels.push_back(d.labels[i]);
  }
  std::printf(
      "\n| d | seed 0, 40 photos | seed 0, 33 distinct | seeds 0-9 mean (min), 40 | seeds 0-9 "
      "mean (min), 33 |\n|---|---|---|---|---|\n");
  std::map<int, double> mean40;
  for (int dim : {2, 3, 4, 5, 8, 12, 16, 24, 32}) {
    double sum40 = 0, sum33 = 0, min40 = 1, min33 = 1, seed0_40 = 0, seed0_33 = 0;
    for (std::uint32_t seed = 0; seed < 10; ++seed) {
      const double a40 =
          leave_one_out_nearest_centroid(d.raw, d.labels, terrain_names(), pipeline_fold(dim, seed))
              .accuracy();
      const double a33 =
          leave_one_out_nearest_centroid(raw, labels, terrain_names(), pipeline_fold(dim, seed))
              .accuracy();
      if (seed == 0) {
        seed0_40 = a40;
        seed0_33 = a33;
      }
      sum40 += a40;
      sum33 += a33;
      min40 = std::min(min40, a40);
      min33 = std::min(min33, a33);
    }
    std::printf("| %d | %.1f%% | %.1f%% | %.1f%% (%.1f%%) | %.1f%% (%.1f%%) |\n", dim,
                100 * seed0_40, 100 * seed0_33, 10 * sum40, 100 * min40, 10 * sum33, 100 * min33);
    mean40[dim] = sum40 / 10;
  }
  std::fflush(stdout);
  // A large enough projection keeps the standardised descriptor's separation for any seed.
  EXPECT_GE(mean40[32], 0.90);
  EXPECT_GT(mean40[32], mean40[2]);
}

// Brightness robustness: centroids from the original photos, queries scaled in brightness by
// 0.8 and 1.2 (and offset by -20 / +20 grey levels) are still classified correctly.
TEST(RealImages, ModerateBrightnessChangeKeepsTheClass) {
  const Dataset& d = dataset();
  VisionSettings cfg = default_config("texture");
  FeaturePipeline p(cfg);
  p.fit_normalisation_raw(d.raw);
  Rows feats(d.raw.size());
  for (std::size_t i = 0; i < d.raw.size(); ++i) {
    p.features_from_raw(d.raw[i], feats[i]);
  }
  const auto centroids = class_centroids(feats, d.labels, 4);
  for (const auto& [alpha, beta] : std::vector<std::pair<double, double>>{
           {1.0, 0.0}, {0.8, 0.0}, {1.2, 0.0}, {1.0, -20.0}, {1.0, 20.0}}) {
    int correct = 0;
    double max_shift = 0.0;
    for (std::size_t i = 0; i < d.images.size(); ++i) {
      cv::Mat changed;
      d.images[i].bgr.convertTo(changed, -1, alpha, beta);
      const std::vector<float> f = p.features(changed);
      correct += nearest_centroid(centroids, f) == d.labels[i] ? 1 : 0;
      double shift = 0.0;
      for (std::size_t k = 0; k < f.size(); ++k) {
        shift += (f[k] - feats[i][k]) * (f[k] - feats[i][k]);
      }
      max_shift = std::max(max_shift, std::sqrt(shift));
    }
    std::printf("brightness x%.1f %+.0f: %d/40 classified correctly, max feature shift %.2f\n",
                alpha, beta, correct, max_shift);
    EXPECT_GE(correct, 36) << "alpha " << alpha << " beta " << beta;
  }
}

}  // namespace
}  // namespace roachlab::vision
