// Lab photo features: every terrain's photos are found in order, each rollout gets the features of
// one photo of its own terrain (the same for every row, the same for the same seed), and a
// terrain without photos is an error.
#include "roachlab/data/lab_photos.hpp"

#include <gtest/gtest.h>

#include "roachlab/vision/config.hpp"
#include "shared_data.hpp"

using namespace roachlab;

TEST(DataLabPhotos, EachRolloutGetsOnePhotoOfItsTerrain) {
  const auto dir =
      test::shared_path("data/velociroach-lab/images/carpet_images_0.jpg").parent_path();
  data::Dataset ds;
  for (int r = 0; r < 12; ++r)
    for (int k = 0; k < 3; ++k)
      ds.add_row(0.1 * k, r, k, r % 4, state::State{}, {1.0, 1.0});
  const auto photos = data::read_lab_photos(dir, ds.info.terrain_names);
  ASSERT_EQ(photos.size(), 4u);
  for (const auto& [label, list] : photos)
    EXPECT_EQ(list.size(), 10u) << label;
  vision::FeaturePipeline pipeline(vision::default_config("texture"));
  data::attach_photo_features(ds, photos, pipeline, 1);
  ASSERT_EQ(ds.info.feature_dim, 6);
  EXPECT_EQ(ds.info.feature_extractor, "texture/1+proj5");
  for (const data::RolloutRange& r : data::rollout_ranges(ds)) {
    const auto row = [&](std::size_t i) {
      const float* p = ds.features_of(i);
      return std::vector<float>(p, p + ds.info.feature_dim);
    };
    const std::vector<float> f = row(r.begin);
    EXPECT_EQ(row(r.begin + 2), f);  // constant over the rollout
    bool own_terrain = false;
    for (const cv::Mat& img : photos.at(ds.terrain[r.begin]))
      own_terrain = own_terrain || pipeline.features(img) == f;
    EXPECT_TRUE(own_terrain) << "rollout " << r.id;
  }
  data::Dataset again = ds;
  vision::FeaturePipeline p2(vision::default_config("texture"));
  data::attach_photo_features(again, photos, p2, 1);
  EXPECT_EQ(again.features, ds.features);
  auto no_turf = photos;
  no_turf.erase(3);
  vision::FeaturePipeline p3(vision::default_config("texture"));
  EXPECT_THROW(data::attach_photo_features(ds, no_turf, p3, 1), std::invalid_argument);
  EXPECT_THROW(data::read_lab_photos("/nonexistent-photos", ds.info.terrain_names),
               std::runtime_error);
}
