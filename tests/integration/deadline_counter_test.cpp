// The readers' deadline counter over real DDS (loopback, in process) with the control-command
// QoS (120 ms deadline, liveliness by every write, lost after 300 ms): a live writer that writes
// too slowly is counted; once the writer has left, or gone silent past its lease, the count stays
// flat (issue 18: the gateway's command_deadline_misses rose ~12 per second forever while idle).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "loopback_config.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/topics.hpp"

namespace {
using namespace std::chrono_literals;

roachlab::dds::ParticipantSettings config(const std::string& service) {
  return roachlab::test::loopback_config(service, 74, ROACHLAB_QOS_FILE_PATH, "hostA");
}

roach::MotorCommand command(int i) {
  roach::MotorCommand c;
  c.robot_id(1);
  c.sequence_number(static_cast<std::uint32_t>(i));
  return c;
}

TEST(DeadlineCounter, CountsSlowLiveWritersButNotWritersThatLeft) {
  roachlab::dds::Participant gateway(config("radio_gateway"));
  auto reader =
      gateway.create_reader(roachlab::dds::topics::kMotorCommand,
                            [](const roach::MotorCommand&, const roachlab::dds::SampleMeta&) {});
  const auto& c = reader->counters();
  {
    roachlab::dds::Participant planner(config("planner"));
    auto writer = planner.create_writer(roachlab::dds::topics::kMotorCommand);
    const auto until = std::chrono::steady_clock::now() + 5s;
    while (c.current_matches.load() < 1 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(10ms);
    ASSERT_EQ(c.current_matches.load(), 1);
    // 10 Hz: within the deadline.
    for (int i = 0; i < 10; ++i) {
      writer->write(command(i));
      std::this_thread::sleep_for(100ms);
    }
    EXPECT_EQ(c.deadline_missed.load(), 0u);
    // 5 Hz: every 200 ms gap passes the 120 ms deadline with the writer still alive.
    for (int i = 10; i < 20; ++i) {
      writer->write(command(i));
      std::this_thread::sleep_for(200ms);
    }
    EXPECT_GE(c.deadline_missed.load(), 7u);
    EXPECT_LE(c.deadline_missed.load(), 12u);
    // Silent but still matched: liveliness is lost after 300 ms, after which nothing counts.
    const auto before_silence = c.deadline_missed.load();
    std::this_thread::sleep_for(1500ms);
    EXPECT_LE(c.deadline_missed.load() - before_silence, 3u);
    EXPECT_GE(c.liveliness_lost.load(), 1u);
    writer->write(command(20));  // back: alive again
    std::this_thread::sleep_for(100ms);
  }  // the planner leaves
  std::this_thread::sleep_for(500ms);
  const auto after_leaving = c.deadline_missed.load();
  std::this_thread::sleep_for(2s);
  EXPECT_EQ(c.deadline_missed.load(), after_leaving) << "an idle reader counts no misses";
  EXPECT_EQ(c.current_matches.load(), 0);
}

}  // namespace

namespace {

// A topic with AUTOMATIC liveliness (the pose: deadline 50 ms): a live writer that writes too
// slowly is counted as well.
TEST(DeadlineCounter, CountsSlowWritersOfAutomaticLivelinessTopics) {
  roachlab::dds::Participant planner(config("planner"));
  auto reader =
      planner.create_reader(roachlab::dds::topics::kRigidBodyPose,
                            [](const roach::RigidBodyPose&, const roachlab::dds::SampleMeta&) {});
  const auto& c = reader->counters();
  roachlab::dds::Participant mocap(config("mocap"));
  auto writer = mocap.create_writer(roachlab::dds::topics::kRigidBodyPose);
  const auto until = std::chrono::steady_clock::now() + 5s;
  while (c.current_matches.load() < 1 && std::chrono::steady_clock::now() < until)
    std::this_thread::sleep_for(10ms);
  ASSERT_EQ(c.current_matches.load(), 1);
  roach::RigidBodyPose p;
  p.body_id(1);
  for (int i = 0; i < 10; ++i) {  // 10 Hz against a 50 ms deadline
    writer->write(p);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GE(c.deadline_missed.load(), 7u) << "alive writers " << c.alive_writers.load();
}

}  // namespace
