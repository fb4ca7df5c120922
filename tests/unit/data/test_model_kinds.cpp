// The model-kind table: names, conditioning, constructors and their errors.
#include <gtest/gtest.h>

#include <string>

#include "roachlab/data/model_kinds.hpp"

namespace rd = roachlab::data;
namespace rl = roachlab::learning;

TEST(DataModelKinds, EveryKindBuildsItsModelWithItsConditioning) {
  EXPECT_EQ(rd::model_kind_names(), (std::vector<std::string>{"plain", "onehot", "image"}));
  rd::DatasetInfo info;
  info.feature_dim = 9;
  for (const auto& e : rd::model_kind_table()) {
    const auto m = e.make(info, 7);
    ASSERT_NE(m, nullptr) << e.name;
    EXPECT_EQ(m->kind(), e.kind) << e.name;
    EXPECT_EQ(rd::conditioning_of(*m), e.conditioning) << e.name;
    EXPECT_EQ(&rd::model_kind(e.name), &rd::model_kind(e.kind));
  }
  EXPECT_EQ(rd::model_kind("image").make(info, 1)->conditioning_dim(), 9);  // the data's features
  EXPECT_EQ(rd::model_kind("onehot").make(info, 1)->conditioning_dim(),
            static_cast<int>(info.terrain_names.size()));
  EXPECT_EQ(rd::model_kind("plain").make(info, 1)->conditioning_dim(), 0);
  // The seed is the initialisation's: two seeds, two different first layers.
  const auto a = rd::model_kind("plain").make(info, 1), b = rd::model_kind("plain").make(info, 2);
  EXPECT_FALSE(a->layers().front().weight.isApprox(b->layers().front().weight));
}

TEST(DataModelKinds, DataThatCannotFeedAKindIsAClearError) {
  rd::DatasetInfo info;  // no features
  try {
    rd::model_kind("image").make(info, 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("features"), std::string::npos);
  }
  info.terrain_names.clear();
  EXPECT_THROW(rd::model_kind("onehot").make(info, 1), std::invalid_argument);
  try {
    rd::model_kind("gru");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plain, onehot, image"), std::string::npos);
  }
}
