// The mocap service's conversion on real Motive packets (../shared/data/natnet-captures): the
// Y-up -> Z-up change of frame, names from MODELDEF, latency from the high-resolution clock,
// and the counters for frame gaps and untracked bodies.
#include "roachlab/mocap/frame_converter.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "roachlab/core/robot_constants.hpp"
#include "shared_data.hpp"

namespace {

namespace natnet = roachlab::protocol::natnet;
using roachlab::mocap::ConverterSettings;
using roachlab::mocap::FrameConverter;
using roachlab::mocap::UpAxis;

natnet::Version v30() {
  natnet::Version v;
  v.major = 3;
  v.minor = 0;
  return v;
}

natnet::FrameOfData real_frame(const std::string& file) {
  const auto bytes = roachlab::test::read_shared_bytes("data/natnet-captures/" + file);
  auto msg = natnet::split_message(bytes);
  EXPECT_TRUE(msg.ok());
  auto frame = natnet::decode_frame_of_data(msg->payload, v30());
  EXPECT_TRUE(frame.ok()) << file;
  return frame.value();
}

natnet::ModelDef real_model() {
  const auto bytes =
      roachlab::test::read_shared_bytes("data/natnet-captures/modeldef_packet_v3.bin");
  auto msg = natnet::split_message(bytes);
  EXPECT_TRUE(msg.ok());
  auto model = natnet::decode_modeldef(msg->payload, v30());
  EXPECT_TRUE(model.ok());
  return model.value();
}

TEST(FrameConverter, RealMotiveFrameInTheZUpWorld) {
  ConverterSettings cfg;
  cfg.up = UpAxis::kY;
  cfg.clock_frequency_hz = 3312787.0;  // from the real SERVERINFO capture
  FrameConverter conv(cfg);
  conv.set_model(real_model());
  const std::int64_t rx = 1'000'000'000'000LL;
  const auto poses = conv.convert(real_frame("mocapframe_packet_v3.bin"), rx);
  ASSERT_EQ(poses.size(), 1u);
  const auto& p = poses[0];
  EXPECT_EQ(p.body_id(), 2);
  EXPECT_EQ(p.name(), "RaceQuad");
  EXPECT_EQ(p.frame_number(), 162734u);
  EXPECT_TRUE(p.tracking_valid());
  EXPECT_EQ(p.frame(), roach::FRAME_WORLD_Z_UP);
  // EXPECTED.md: Y-up position (0.1744466, 1.4471314, -0.7343040) -> world (x, -z, y).
  EXPECT_NEAR(p.position_m().x(), 0.1744466, 1e-6);
  EXPECT_NEAR(p.position_m().y(), 0.7343040, 1e-6);
  EXPECT_NEAR(p.position_m().z(), 1.4471314, 1e-6);  // height above the floor
  // Orientation (-0.05459423, 0.5099482, 0.04370357, -0.8573577) rotated the same way.
  EXPECT_NEAR(p.orientation().x(), -0.05459423, 1e-6);
  EXPECT_NEAR(p.orientation().y(), -0.04370357, 1e-6);
  EXPECT_NEAR(p.orientation().z(), 0.5099482, 1e-6);
  EXPECT_NEAR(p.orientation().w(), -0.8573577, 1e-6);
  EXPECT_NEAR(p.mean_marker_error_m(), 0.0005152203, 1e-9);
  // System latency 5.495 ms (EXPECTED.md) and the mid-exposure time it implies.
  EXPECT_NEAR(p.system_latency_s(), 0.005495, 2e-6);
  EXPECT_NEAR(static_cast<double>(rx - p.camera_mid_exposure_time_ns()), 5.495e6, 2e3);
  EXPECT_EQ(p.receive_time_ns(), rx);
}

TEST(FrameConverter, RotationPreservesNormAndMapsMotiveYawToWorldYaw) {
  // A body yawed by 30 degrees about Motive's up axis (Y) is yawed 30 degrees about world Z.
  const double a = 30.0 * roachlab::kPi / 180.0;
  natnet::Quat q;
  q.x = 0;
  q.y = static_cast<float>(std::sin(a / 2));
  q.z = 0;
  q.w = static_cast<float>(std::cos(a / 2));
  const auto w = roachlab::mocap::to_world(q, UpAxis::kY);
  EXPECT_NEAR(w.x(), 0.0, 1e-7);
  EXPECT_NEAR(w.y(), 0.0, 1e-7);
  EXPECT_NEAR(w.z(), std::sin(a / 2), 1e-7);
  EXPECT_NEAR(w.w(), std::cos(a / 2), 1e-7);
  const auto real = real_frame("mocapframe_packet_v3.bin").rigid_bodies.at(0).orientation;
  const auto r = roachlab::mocap::to_world(real, UpAxis::kY);
  EXPECT_NEAR(r.x() * r.x() + r.y() * r.y() + r.z() * r.z() + r.w() * r.w(), 1.0, 1e-6);
  // Z-up input passes unchanged.
  const auto z = roachlab::mocap::to_world(real, UpAxis::kZ);
  EXPECT_FLOAT_EQ(static_cast<float>(z.y()), real.y);
}

TEST(FrameConverter, OccludedRealFrameReportsThePacketsTrackingFlag) {
  FrameConverter conv;
  const auto frame = real_frame("mocapframe_packet_occluded_v3.bin");
  ASSERT_FALSE(frame.rigid_bodies.empty());
  const auto poses = conv.convert(frame, 0);
  ASSERT_EQ(poses.size(), frame.rigid_bodies.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_EQ(poses[i].tracking_valid(), frame.rigid_bodies[i].tracking_valid());
    EXPECT_FLOAT_EQ(poses[i].mean_marker_error_m(), frame.rigid_bodies[i].mean_error);
  }
}

TEST(FrameConverter, UntrackedBodyIsPublishedInvalidNotHeld) {
  FrameConverter conv;
  natnet::FrameOfData f;
  f.frame_number = 10;
  natnet::RigidBodyData b;
  b.id = 4;
  b.position = {1.0F, 2.0F, 3.0F};
  f.rigid_bodies.push_back(b);
  ASSERT_TRUE(conv.convert(f, 0).at(0).tracking_valid());
  f.frame_number = 11;
  f.rigid_bodies[0].params = 0;  // tracking lost
  auto p = conv.convert(f, 0).at(0);
  EXPECT_FALSE(p.tracking_valid());
  EXPECT_EQ(p.position_m().x(), 0.0);  // not the last good pose
  f.frame_number = 12;
  f.rigid_bodies[0].params = 1;
  f.rigid_bodies[0].position.x = std::nanf("");
  EXPECT_FALSE(conv.convert(f, 0).at(0).tracking_valid());
  EXPECT_EQ(conv.counters().invalid_bodies, 2u);
  EXPECT_EQ(conv.counters().bodies_published, 3u);
}

TEST(FrameConverter, CountsFrameGapsAndReordering) {
  FrameConverter conv;
  natnet::FrameOfData f;
  for (int n : {100, 101, 102, 106, 107, 105, 108}) {
    f.frame_number = n;
    conv.convert(f, 0);
  }
  EXPECT_EQ(conv.counters().frames, 7u);
  EXPECT_EQ(conv.counters().dropped_frames, 3u + 2u);  // 103-105 missing, then 105 late; 106->108
  EXPECT_EQ(conv.counters().out_of_order, 1u);
}

TEST(FrameConverter, OnlyConfiguredBodiesArePublished) {
  ConverterSettings cfg;
  cfg.body_ids = {7};
  FrameConverter conv(cfg);
  natnet::FrameOfData f;
  for (int id : {3, 7, 9}) {
    natnet::RigidBodyData b;
    b.id = id;
    f.rigid_bodies.push_back(b);
  }
  const auto poses = conv.convert(f, 0);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].body_id(), 7);
}

}  // namespace
