// One name -> factory table for the dynamics-model kinds (the model side of the planner registry):
// `roachlab train --model NAME`, `evaluate-model`, the experiments suite and the planner service
// all map kinds, conditioning and constructors here.
//
//   plain   [s; a] -> MLP -> delta (the paper's naive model)           conditioning: none
//   onehot  Fig. 3 shape, conditioned on a one-hot terrain label        conditioning: kOneHot
//   image   Fig. 3 shape, conditioned on image features e               conditioning: kFeatures
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "roachlab/data/dataset.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/learning/model.hpp"

namespace roachlab::data {

struct ModelKindEntry {
  const char* name;
  learning::ModelKind kind;
  Conditioning conditioning;
  const char* description;
  // A new, untrained model for data set `ds` (the image model takes its feature size from it)
  // seeded with `seed`, in `frame` (learning::Frame). Throws std::invalid_argument when `ds`
  // cannot feed this kind (no features for image, no terrain labels for onehot).
  std::unique_ptr<learning::DynamicsModel> (*make)(const DatasetInfo& ds, std::uint64_t seed,
                                                   learning::Frame frame);
  std::unique_ptr<learning::DynamicsModel> create(
      const DatasetInfo& ds, std::uint64_t seed,
      learning::Frame frame = learning::Frame::kWorld) const {
    return make(ds, seed, frame);
  }
};

// "world" or "heading" -> the frame; throws std::invalid_argument naming both.
learning::Frame frame_from_name(const std::string& name);

const std::vector<ModelKindEntry>& model_kind_table();
std::vector<std::string> model_kind_names();
// Throws std::invalid_argument naming the known kinds.
const ModelKindEntry& model_kind(const std::string& name);
const ModelKindEntry& model_kind(learning::ModelKind kind);
// The conditioning a (trained) model reads.
Conditioning conditioning_of(const learning::DynamicsModel& model);

}  // namespace roachlab::data
