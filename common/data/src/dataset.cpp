// The in-memory data set and its algebra: rows, rollout ranges, selection, concatenation, joins.

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_set>

#include "dataset_format.hpp"

namespace roachlab::data {
namespace fs = std::filesystem;
using namespace detail;

// ---- public ---------------------------------------------------------------------------------

DatasetError::DatasetError(Reason reason, const std::filesystem::path& file,
                           const std::string& problem)
    : std::runtime_error(file.string() + ": " + problem),
      reason_(reason),
      file_(file),
      problem_(problem) {}

std::vector<std::string> default_terrain_names() {
  return {"carpet", "styrofoam", "gravel", "turf"};
}

void Dataset::reserve(std::size_t rows) {
  t.reserve(rows);
  rollout.reserve(rows);
  step.reserve(rows);
  terrain.reserve(rows);
  states.reserve(rows);
  actions.reserve(rows);
  features.reserve(rows * static_cast<std::size_t>(info.feature_dim));
}

void Dataset::add_row(double time, std::int32_t rollout_id, std::int32_t step_index,
                      std::int32_t terrain_label, const state::State& s, const state::Action& a,
                      const float* row_features) {
  if (terrain_label < kUnknownTerrain ||
      terrain_label >= static_cast<std::int32_t>(info.terrain_names.size()))
    throw std::invalid_argument("Dataset::add_row: terrain label " + std::to_string(terrain_label) +
                                " outside [-1, " + std::to_string(info.terrain_names.size()) + ")");
  if (info.feature_dim > 0 && !row_features)
    throw std::invalid_argument("Dataset::add_row: features missing");
  t.push_back(time);
  rollout.push_back(rollout_id);
  step.push_back(step_index);
  terrain.push_back(terrain_label);
  states.push_back(s);
  actions.push_back(a);
  if (info.feature_dim > 0)
    features.insert(features.end(), row_features, row_features + info.feature_dim);
}

std::vector<RolloutRange> rollout_ranges(const Dataset& ds) {
  std::vector<RolloutRange> r;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (i == 0 || ds.rollout[i] != ds.rollout[i - 1])
      r.push_back({ds.rollout[i], i, i});
    r.back().end = i + 1;
  }
  return r;
}

std::vector<std::size_t> transition_rows(const Dataset& ds) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i + 1 < ds.size(); ++i)
    if (ds.rollout[i + 1] == ds.rollout[i] && ds.step[i + 1] == ds.step[i] + 1)
      rows.push_back(i);
  return rows;
}

std::vector<std::int32_t> rollout_ids(const Dataset& ds) {
  std::set<std::int32_t> s(ds.rollout.begin(), ds.rollout.end());
  return {s.begin(), s.end()};
}

Dataset select_rollouts(const Dataset& ds, const std::vector<std::int32_t>& ids) {
  const std::unordered_set<std::int32_t> keep(ids.begin(), ids.end());
  Dataset out;
  out.info = ds.info;
  out.info.rollout_names.clear();
  for (const auto& [id, name] : ds.info.rollout_names)
    if (keep.count(id))
      out.info.rollout_names[id] = name;
  for (std::size_t i = 0; i < ds.size(); ++i)
    if (keep.count(ds.rollout[i]))
      out.add_row(ds.t[i], ds.rollout[i], ds.step[i], ds.terrain[i], ds.states[i], ds.actions[i],
                  ds.features_of(i));
  return out;
}

Dataset select_terrain(const Dataset& ds, const std::string& name) {
  const auto& names = ds.info.terrain_names;
  const auto it = std::find(names.begin(), names.end(), name);
  if (it == names.end()) {
    std::string known;
    for (const auto& n : names)
      known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("terrain '" + name + "' is not in this data set (" +
                                (known.empty() ? std::string("it has no terrain names") : known) +
                                ")");
  }
  const auto label = static_cast<std::int32_t>(it - names.begin());
  std::vector<std::int32_t> ids;
  for (const RolloutRange& r : rollout_ranges(ds))
    if (ds.terrain[r.begin] == label)
      ids.push_back(r.id);
  if (ids.empty())
    throw std::invalid_argument("no rollout of this data set is on terrain '" + name + "'");
  return select_rollouts(ds, ids);
}

void check_terrain_labels(const Dataset& ds) {
  const auto n = static_cast<std::int32_t>(ds.info.terrain_names.size());
  std::size_t bad = 0;
  for (const std::int32_t t : ds.terrain)
    if (t < 0 || t >= n)
      ++bad;
  if (bad > 0)
    throw std::invalid_argument(std::to_string(bad) + " of " + std::to_string(ds.size()) +
                                " rows have no terrain label (a one-hot model needs one on every "
                                "row; record with --terrain or import the lab logs)");
}

namespace {

// concat_datasets / join_datasets: with `renumber`, part k's rollout ids are shifted past every
// id used so far instead of having to be distinct.
Dataset concat_parts(const std::vector<const Dataset*>& parts, bool renumber) {
  Dataset out;
  if (parts.empty())
    return out;
  for (const Dataset* p : parts)
    if (p == nullptr)
      throw std::invalid_argument("concat_datasets: null data set");
  out.info = parts.front()->info;
  out.info.rollout_names.clear();
  out.info.source.clear();
  std::unordered_set<std::int32_t> seen;
  std::size_t rows = 0;
  for (const Dataset* p : parts)
    rows += p->size();
  out.reserve(rows);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Dataset& d = *parts[k];
    const DatasetInfo& a = parts.front()->info;
    const char* what = renumber ? "join_datasets" : "concat_datasets";
    if (d.info.feature_dim != a.feature_dim || d.info.feature_extractor != a.feature_extractor ||
        d.info.terrain_names != a.terrain_names || d.info.control_period != a.control_period)
      throw std::invalid_argument(std::string(what) + ": part " + std::to_string(k) +
                                  " differs from part 0 in features, terrain names or period");
    const std::vector<std::int32_t> ids = rollout_ids(d);
    std::int64_t shift = 0;
    if (renumber && !seen.empty() && !ids.empty()) {
      const std::int32_t used = *std::max_element(seen.begin(), seen.end());
      shift = static_cast<std::int64_t>(used) + 1 - ids.front();
      if (static_cast<std::int64_t>(ids.back()) + shift > std::numeric_limits<std::int32_t>::max())
        throw std::invalid_argument(std::string(what) + ": too many rollout ids to renumber");
    }
    auto id_of = [shift](std::int32_t id) { return static_cast<std::int32_t>(id + shift); };
    for (const std::int32_t id : ids)
      if (!seen.insert(id_of(id)).second)
        throw std::invalid_argument(std::string(what) + ": rollout " + std::to_string(id) +
                                    " appears in two parts");
    for (const auto& [id, name] : d.info.rollout_names)
      out.info.rollout_names[id_of(id)] = name;
    if (!d.info.source.empty())
      out.info.source += (out.info.source.empty() ? "" : "; ") + d.info.source;
    for (std::size_t i = 0; i < d.size(); ++i)
      out.add_row(d.t[i], id_of(d.rollout[i]), d.step[i], d.terrain[i], d.states[i], d.actions[i],
                  d.features_of(i));
  }
  return out;
}

}  // namespace

Dataset concat_datasets(const std::vector<const Dataset*>& parts) {
  return concat_parts(parts, false);
}

Dataset join_datasets(const std::vector<const Dataset*>& parts) {
  return concat_parts(parts, true);
}

std::vector<std::string> field_names(int feature_dim) {
  std::vector<std::string> n;
  for (const Field& f : fields_for(feature_dim))
    n.push_back(f.name);
  return n;
}

}  // namespace roachlab::data
