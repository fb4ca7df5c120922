// The model-kind table: names, conditioning, constructors and their errors; the output-weight
// specs of `roachlab train --output-weights`.
#include <gtest/gtest.h>

#include <string>

#include "roachlab/data/model_kinds.hpp"
#include "roachlab/data/training_data.hpp"
#include "roachlab/state/state.hpp"

namespace rd = roachlab::data;
namespace rl = roachlab::learning;

TEST(DataModelKinds, EveryKindBuildsItsModelWithItsConditioning) {
  EXPECT_EQ(rd::model_kind_names(), (std::vector<std::string>{"plain", "onehot", "image"}));
  rd::DatasetInfo info;
  info.feature_dim = 9;
  for (const auto& e : rd::model_kind_table()) {
    const auto m = e.create(info, 7);
    ASSERT_NE(m, nullptr) << e.name;
    EXPECT_EQ(m->kind(), e.kind) << e.name;
    EXPECT_EQ(rd::conditioning_of(*m), e.conditioning) << e.name;
    EXPECT_EQ(&rd::model_kind(e.name), &rd::model_kind(e.kind));
  }
  EXPECT_EQ(rd::model_kind("image").create(info, 1)->conditioning_dim(), 9);  // the data's features
  EXPECT_EQ(rd::model_kind("onehot").create(info, 1)->conditioning_dim(),
            static_cast<int>(info.terrain_names.size()));
  EXPECT_EQ(rd::model_kind("plain").create(info, 1)->conditioning_dim(), 0);
  // The seed is the initialisation's: two seeds, two different first layers.
  const auto a = rd::model_kind("plain").create(info, 1), b = rd::model_kind("plain").create(info, 2);
  EXPECT_FALSE(a->layers().front().weight.isApprox(b->layers().front().weight));
}

TEST(DataModelKinds, EveryKindIsMadeInTheAskedFrame) {
  rd::DatasetInfo info;
  info.feature_dim = 6;
  for (const auto& e : rd::model_kind_table()) {
    EXPECT_EQ(e.create(info, 1)->layout().frame, roachlab::learning::Frame::kWorld) << e.name;
    EXPECT_EQ(e.create(info, 1, rd::frame_from_name("heading"))->layout().frame,
              roachlab::learning::Frame::kHeading)
        << e.name;
  }
  EXPECT_THROW(rd::frame_from_name("body"), std::invalid_argument);
}

TEST(DataModelKinds, DataThatCannotFeedAKindIsAClearError) {
  rd::DatasetInfo info;  // no features
  try {
    rd::model_kind("image").create(info, 1);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("features"), std::string::npos);
  }
  info.terrain_names.clear();
  EXPECT_THROW(rd::model_kind("onehot").create(info, 1), std::invalid_argument);
  try {
    rd::model_kind("gru");
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("plain, onehot, image"), std::string::npos);
  }
}

TEST(DataOutputWeights, NamesGroupsAndTheRest) {
  namespace st = roachlab::state;
  EXPECT_TRUE(roachlab::data::parse_output_weights("").empty());
  const auto w = roachlab::data::parse_output_weights("planar=2,rest=0.5,bemf_l=3");
  ASSERT_EQ(w.size(), static_cast<std::size_t>(st::kStateDim));
  for (int i : {st::kX, st::kY, st::kVx, st::kVy, st::kCosYaw, st::kSinYaw, st::kWz})
    EXPECT_EQ(w[static_cast<std::size_t>(i)], 2.0F) << st::state_name(i);
  EXPECT_EQ(w[st::kBemfL], 3.0F);
  EXPECT_EQ(w[st::kZ], 0.5F);
  EXPECT_EQ(w[st::kVbat], 0.5F);
  // Without "rest" the outputs not named weigh 1.
  const auto one = roachlab::data::parse_output_weights("x=4");
  EXPECT_EQ(one[st::kX], 4.0F);
  EXPECT_EQ(one[st::kY], 1.0F);
}

TEST(DataOutputWeights, BadSpecsAreClearErrors) {
  using roachlab::data::parse_output_weights;
  for (const char* bad : {"x", "=1", "x=", "x=abc", "x=1.5q", "x=0", "x=-1", "x=nan", "nope=1"})
    EXPECT_THROW(parse_output_weights(bad), std::invalid_argument) << bad;
  try {
    parse_output_weights("nope=1");
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cos_yaw"), std::string::npos) << e.what();
  }
}
