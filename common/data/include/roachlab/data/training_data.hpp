// Data set -> roachlab_learning training samples, and the conditioning of each row.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "roachlab/data/dataset.hpp"
#include "roachlab/learning/training.hpp"

namespace roachlab::data {

enum class Conditioning {
  kNone,      // plain model: empty conditioning
  kFeatures,  // the rows' terrain features (info.feature_dim values)
  kOneHot,    // one-hot terrain label over info.terrain_names (an unknown label gives zeros)
};

// conditioning_dim x size(): one column per row (0 x size() for kNone).
learning::Matrix conditioning_matrix(const Dataset& ds, Conditioning kind);

// One sample per transition (transition_rows(ds)): state s(t), action a(t), delta s(t+1) - s(t),
// conditioning of row t, rollout id. Throws std::invalid_argument if kFeatures is asked of a data
// set without features.
learning::TrainingData to_training_data(const Dataset& ds, Conditioning kind);

// Gives every row of each rollout the same feature vector (the paper: the image at the start of
// the rollout is used for all of its steps). `features(rollout_id, terrain_label_of_first_row)`
// must return feature_dim values. Replaces ds.features and sets info.feature_dim / extractor.
void set_rollout_features(
    Dataset& ds, int feature_dim, const std::string& extractor,
    const std::function<std::vector<float>(std::int32_t rollout, std::int32_t terrain)>& features);

// Per-output loss weights (learning::TrainSettings::output_weights) from a comma-separated list of
// NAME=W: a state name (state::state_name, e.g. x, cos_yaw, wz), "planar" for the planar motion
// the planner's cost sees (x, y, vx, vy, cos_yaw, sin_yaw, wz) or "rest" for every output not
// named otherwise; outputs not covered weigh 1. Example: "planar=1,rest=0.2". An empty spec gives
// an empty vector (all 1). Throws std::invalid_argument for an unknown name, a malformed entry or
// a weight that is not finite and > 0.
std::vector<float> parse_output_weights(const std::string& spec);

}  // namespace roachlab::data
