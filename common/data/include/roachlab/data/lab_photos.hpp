// Terrain features for the real lab logs from the lab's terrain photos (README "Images":
// <dir>/<terrain>_images_<k>.jpg). The photos are not synchronised with the rollouts, so each
// rollout gets the features of one photo of its terrain, chosen by a seeded hash of its id: what
// `roachlab import-lab --images DIR` attaches so the image-conditioned model trains from the logs,
// and what real_data_eval uses.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <opencv2/core.hpp>
#include <vector>

#include "roachlab/data/dataset.hpp"
#include "roachlab/vision/pipeline.hpp"

namespace roachlab::data {

// The photos of every terrain of `terrain_names` found in `dir` (<terrain>_images_<k>.jpg or
// .png, in order of k), decoded with cv::imread, by terrain label. Throws std::runtime_error for a
// missing folder or a photo that does not decode.
std::map<std::int32_t, std::vector<cv::Mat>> read_lab_photos(
    const std::filesystem::path& dir, const std::vector<std::string>& terrain_names);

// Fits `pipeline`'s normalisation on all the photos, then gives every rollout of `ds` the
// features of photo splitmix64(rollout ^ (seed << 32)) % n of its terrain's n photos
// (set_rollout_features). Throws std::invalid_argument when a terrain of ds has no photo.
void attach_photo_features(Dataset& ds, const std::map<std::int32_t, std::vector<cv::Mat>>& photos,
                           vision::FeaturePipeline& pipeline, std::uint64_t seed);

}  // namespace roachlab::data
