#include "roachlab/data/training_data.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "roachlab/state/state.hpp"

namespace roachlab::data {

learning::Matrix conditioning_matrix(const Dataset& ds, Conditioning kind) {
  const auto n = static_cast<Eigen::Index>(ds.size());
  switch (kind) {
    case Conditioning::kNone:
      return learning::Matrix(0, n);
    case Conditioning::kFeatures: {
      const int f = ds.info.feature_dim;
      if (f <= 0)
        throw std::invalid_argument("conditioning_matrix: the data set has no features");
      learning::Matrix c(f, n);
      for (Eigen::Index i = 0; i < n; ++i)
        for (int j = 0; j < f; ++j)
          c(j, i) = ds.features_of(static_cast<std::size_t>(i))[j];
      return c;
    }
    case Conditioning::kOneHot: {
      const auto classes = static_cast<Eigen::Index>(ds.info.terrain_names.size());
      learning::Matrix c = learning::Matrix::Zero(classes, n);
      for (Eigen::Index i = 0; i < n; ++i) {
        const std::int32_t label = ds.terrain[static_cast<std::size_t>(i)];
        if (label >= 0 && label < classes)
          c(label, i) = 1.0f;
      }
      return c;
    }
  }
  throw std::invalid_argument("conditioning_matrix: unknown kind");
}

learning::TrainingData to_training_data(const Dataset& ds, Conditioning kind) {
  const std::vector<std::size_t> rows = transition_rows(ds);
  const auto n = static_cast<Eigen::Index>(rows.size());
  learning::TrainingData d;
  d.states.resize(state::kStateDim, n);
  d.actions.resize(state::kActionDim, n);
  d.deltas.resize(state::kStateDim, n);
  d.rollout_ids.resize(rows.size());
  d.steps.resize(rows.size());
  const learning::Matrix cond = conditioning_matrix(ds, kind);
  if (kind != Conditioning::kNone)
    d.conditioning.resize(cond.rows(), n);
  for (Eigen::Index c = 0; c < n; ++c) {
    const std::size_t i = rows[static_cast<std::size_t>(c)];
    for (int k = 0; k < state::kStateDim; ++k) {
      d.states(k, c) = static_cast<float>(ds.states[i][k]);
      d.deltas(k, c) = static_cast<float>(ds.states[i + 1][k] - ds.states[i][k]);
    }
    for (int k = 0; k < state::kActionDim; ++k)
      d.actions(k, c) = static_cast<float>(ds.actions[i][k]);
    if (kind != Conditioning::kNone)
      d.conditioning.col(c) = cond.col(static_cast<Eigen::Index>(i));
    d.rollout_ids[static_cast<std::size_t>(c)] = ds.rollout[i];
    d.steps[static_cast<std::size_t>(c)] = ds.step[i];
  }
  return d;
}

void set_rollout_features(
    Dataset& ds, int feature_dim, const std::string& extractor,
    const std::function<std::vector<float>(std::int32_t rollout, std::int32_t terrain)>& features) {
  if (feature_dim < 1 || feature_dim > kMaxFeatureDim)
    throw std::invalid_argument("set_rollout_features: feature_dim outside [1, kMaxFeatureDim]");
  std::vector<float> out(ds.size() * static_cast<std::size_t>(feature_dim));
  for (const RolloutRange& r : rollout_ranges(ds)) {
    const std::vector<float> f = features(r.id, ds.terrain[r.begin]);
    if (f.size() != static_cast<std::size_t>(feature_dim))
      throw std::invalid_argument("set_rollout_features: rollout " + std::to_string(r.id) +
                                  " got " + std::to_string(f.size()) + " features, expected " +
                                  std::to_string(feature_dim));
    for (std::size_t i = r.begin; i < r.end; ++i)
      std::copy(f.begin(), f.end(), out.begin() + static_cast<std::ptrdiff_t>(i * feature_dim));
  }
  ds.features = std::move(out);
  ds.info.feature_dim = feature_dim;
  ds.info.feature_extractor = extractor;
}

std::vector<float> parse_output_weights(const std::string& spec) {
  if (spec.empty())
    return {};
  constexpr int kPlanar[] = {state::kX,      state::kY,      state::kVx, state::kVy,
                             state::kCosYaw, state::kSinYaw, state::kWz};
  std::vector<float> w(state::kStateDim, 1.0F);
  std::vector<bool> named(state::kStateDim, false);
  float rest = 1.0F;
  std::istringstream in(spec);
  std::string item;
  while (std::getline(in, item, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw std::invalid_argument("output weights: expected NAME=W, got '" + item + "'");
    const std::string name = item.substr(0, eq);
    float value = 0.0F;
    try {
      std::size_t used = 0;
      value = std::stof(item.substr(eq + 1), &used);
      if (used != item.size() - eq - 1)
        throw std::invalid_argument("trailing");
    } catch (const std::exception&) {
      throw std::invalid_argument("output weights: '" + item.substr(eq + 1) + "' is not a number");
    }
    if (!(value > 0.0F) || !std::isfinite(value))
      throw std::invalid_argument("output weights: " + name + " needs a finite weight > 0");
    auto set = [&](int i) {
      w[static_cast<std::size_t>(i)] = value;
      named[static_cast<std::size_t>(i)] = true;
    };
    if (name == "rest") {
      rest = value;
    } else if (name == "planar") {
      for (int i : kPlanar)
        set(i);
    } else {
      int found = -1;
      std::string known;
      for (int i = 0; i < state::kStateDim; ++i) {
        known += (i ? ", " : "") + std::string(state::state_name(i));
        if (name == state::state_name(i))
          found = i;
      }
      if (found < 0)
        throw std::invalid_argument("output weights: unknown output '" + name +
                                    "' (planar, rest, " + known + ")");
      set(found);
    }
  }
  for (int i = 0; i < state::kStateDim; ++i)
    if (!named[static_cast<std::size_t>(i)])
      w[static_cast<std::size_t>(i)] = rest;
  return w;
}

}  // namespace roachlab::data
