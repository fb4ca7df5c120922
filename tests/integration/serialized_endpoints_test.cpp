// Topics by name as CDR bytes (dds/serialized.hpp), over real DDS on loopback: bytes a
// SerializedReader hands out decode to the typed sample that was written; a SerializedWriter
// publishes a typed sample from bytes, with its host-clock fields moved by the shift and nothing
// else changed; bytes that are not the topic's type are refused, not published.
#include <fastdds/rtps/common/SerializedPayload.h>
#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "loopback_config.hpp"
#include "roachlab/dds/serialized.hpp"

namespace {
using namespace std::chrono_literals;
namespace rdds = roachlab::dds;
constexpr int kDomain = 64;

rdds::ParticipantSettings config(const std::string& service) {
  return roachlab::test::loopback_config(service, kDomain, ROACHLAB_QOS_FILE_PATH);
}

template <class T>
struct Inbox {
  std::mutex m;
  std::condition_variable cv;
  std::vector<T> got;
  void add(T v) {
    std::lock_guard<std::mutex> lock(m);
    got.push_back(std::move(v));
    cv.notify_all();
  }
  bool wait_for(std::size_t n, std::chrono::milliseconds t) {
    std::unique_lock<std::mutex> lock(m);
    return cv.wait_for(lock, t, [&] { return got.size() >= n; });
  }
};

template <class W>
void wait_matched(const W& w) {
  for (int i = 0; i < 200 && w.matched() == 0; ++i)
    std::this_thread::sleep_for(20ms);
  ASSERT_GT(w.matched(), 0);
}

roach::RigidBodyPose pose(int i) {
  roach::RigidBodyPose p;
  p.body_id(3);
  p.frame_number(static_cast<std::uint32_t>(100 + i));
  p.position_m().x(0.25 * i);
  p.position_m().y(-1.5);
  p.receive_time_ns(1'700'000'000'000'000'000 + i);
  p.camera_mid_exposure_time_ns(1'699'999'999'990'000'000 + i);
  return p;
}

TEST(SerializedEndpoints, BytesOutDecodeToTheTypedSampleWritten) {
  rdds::Participant a(config("writer")), b(config("reader"));
  Inbox<std::vector<std::uint8_t>> inbox;
  auto reader = rdds::create_serialized_reader(
      b, "roach/rigid_body_pose",
      [&](const std::uint8_t* d, std::size_t n, const rdds::SampleMeta&) {
        inbox.add(std::vector<std::uint8_t>(d, d + n));
      });
  auto writer = a.create_writer(rdds::topics::kRigidBodyPose);
  wait_matched(*writer);
  wait_matched(*reader);  // best effort: both ends must know each other before the first write
  for (int i = 0; i < 3; ++i)
    ASSERT_TRUE(writer->write(pose(i)));
  ASSERT_TRUE(inbox.wait_for(3, 5s));
  roach::RigidBodyPosePubSubType type;
  for (int i = 0; i < 3; ++i) {
    const auto& bytes = inbox.got[i];
    eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(bytes.size()));
    std::copy(bytes.begin(), bytes.end(), payload.data);
    payload.length = static_cast<std::uint32_t>(bytes.size());
    roach::RigidBodyPose got;
    ASSERT_TRUE(type.deserialize(&payload, &got));
    EXPECT_EQ(got, pose(i));
    EXPECT_EQ(bytes[0], 0x00);  // CDR_LE encapsulation, as on the wire
    EXPECT_EQ(bytes[1], 0x01);
  }
}

TEST(SerializedEndpoints, BytesInArePublishedWithHostTimesShifted) {
  rdds::Participant a(config("player")), b(config("listener"));
  Inbox<roach::RigidBodyPose> inbox;
  auto reader = b.create_reader(
      rdds::topics::kRigidBodyPose,
      [&](const roach::RigidBodyPose& p, const rdds::SampleMeta&) { inbox.add(p); });
  auto writer = rdds::create_serialized_writer(a, "roach/rigid_body_pose");
  wait_matched(*writer);
  wait_matched(*reader);

  roach::RigidBodyPosePubSubType type;
  const roach::RigidBodyPose original = pose(7);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.m_typeSize);
  ASSERT_TRUE(type.serialize(const_cast<roach::RigidBodyPose*>(&original), &payload));
  ASSERT_TRUE(writer->write(payload.data, payload.length, 0));
  ASSERT_TRUE(writer->write(payload.data, payload.length, 5'000));
  // Cut short, and garbage: not this type, so nothing goes out.
  EXPECT_FALSE(writer->write(payload.data, payload.length / 2, 0));
  const std::vector<std::uint8_t> junk(3, 0xff);
  EXPECT_FALSE(writer->write(junk.data(), junk.size(), 0));
  ASSERT_TRUE(inbox.wait_for(2, 5s));
  std::this_thread::sleep_for(300ms);
  ASSERT_EQ(inbox.got.size(), 2u);
  EXPECT_EQ(inbox.got[0], original);
  roach::RigidBodyPose shifted = original;
  shifted.receive_time_ns(original.receive_time_ns() + 5'000);
  shifted.camera_mid_exposure_time_ns(original.camera_mid_exposure_time_ns() + 5'000);
  EXPECT_EQ(inbox.got[1], shifted);
}

TEST(SerializedEndpoints, UnknownTopicNamesAreRefused) {
  rdds::Participant a(config("x"));
  EXPECT_THROW(rdds::create_serialized_writer(a, "roach/no_such_topic"), rdds::DdsError);
  EXPECT_THROW(rdds::create_serialized_reader(a, "pose", {}), rdds::DdsError);
  EXPECT_EQ(rdds::find_topic("nope"), nullptr);
  ASSERT_NE(rdds::find_topic("roach/motor_command"), nullptr);
  EXPECT_EQ(rdds::find_topic("roach/motor_command")->type, "roach::MotorCommand");
}

}  // namespace
