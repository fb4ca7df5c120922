#include "roachlab/data/model_kinds.hpp"

#include <stdexcept>

namespace roachlab::data {

namespace {

std::unique_ptr<learning::DynamicsModel> make_plain(const DatasetInfo&, std::uint64_t seed,
                                                    learning::Frame frame) {
  learning::PlainModelSettings s;
  s.seed = seed;
  s.layout.frame = frame;
  return std::make_unique<learning::PlainModel>(s);
}

std::unique_ptr<learning::DynamicsModel> make_onehot(const DatasetInfo& ds, std::uint64_t seed,
                                                     learning::Frame frame) {
  if (ds.terrain_names.empty())
    throw std::invalid_argument("a one-hot model needs a data set with terrain names");
  learning::OneHotModelSettings s;
  s.conditioning_dim = static_cast<int>(ds.terrain_names.size());
  s.seed = seed;
  s.layout.frame = frame;
  return std::make_unique<learning::OneHotConditionedModel>(s);
}

std::unique_ptr<learning::DynamicsModel> make_image(const DatasetInfo& ds, std::uint64_t seed,
                                                    learning::Frame frame) {
  if (ds.feature_dim <= 0)
    throw std::invalid_argument(
        "an image model needs a data set with terrain features (none in this one)");
  learning::ImageModelSettings s;
  s.conditioning_dim = ds.feature_dim;
  s.seed = seed;
  s.layout.frame = frame;
  return std::make_unique<learning::ImageConditionedModel>(s);
}

std::string joined() {
  std::string s;
  for (const auto& e : model_kind_table())
    s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

}  // namespace

const std::vector<ModelKindEntry>& model_kind_table() {
  static const std::vector<ModelKindEntry> table{
      {"plain", learning::ModelKind::kPlain, Conditioning::kNone, "the paper's naive MLP",
       &make_plain},
      {"onehot", learning::ModelKind::kOneHotConditioned, Conditioning::kOneHot,
       "conditioned on a one-hot terrain label", &make_onehot},
      {"image", learning::ModelKind::kImageConditioned, Conditioning::kFeatures,
       "conditioned on image features", &make_image},
  };
  return table;
}

std::vector<std::string> model_kind_names() {
  std::vector<std::string> v;
  for (const auto& e : model_kind_table())
    v.emplace_back(e.name);
  return v;
}

const ModelKindEntry& model_kind(const std::string& name) {
  for (const auto& e : model_kind_table())
    if (name == e.name)
      return e;
  throw std::invalid_argument("unknown model kind '" + name + "' (" + joined() + ")");
}

const ModelKindEntry& model_kind(learning::ModelKind kind) {
  for (const auto& e : model_kind_table())
    if (kind == e.kind)
      return e;
  throw std::invalid_argument("unknown model kind " + std::to_string(static_cast<unsigned>(kind)));
}

learning::Frame frame_from_name(const std::string& name) {
  for (learning::Frame f : {learning::Frame::kWorld, learning::Frame::kHeading})
    if (name == learning::to_string(f))
      return f;
  throw std::invalid_argument("unknown model frame '" + name + "' (world, heading)");
}

Conditioning conditioning_of(const learning::DynamicsModel& model) {
  return model_kind(model.kind()).conditioning;
}

}  // namespace roachlab::data
