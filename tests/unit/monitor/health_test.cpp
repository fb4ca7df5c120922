// assess_health on synthetic topic reports: a deadline being missed, a silent writer after its
// grace time, readers left without a writer, expected and ignored topics, incompatible pairs.
#include <gtest/gtest.h>

#include "roachlab/monitor/monitor.hpp"

namespace {
using namespace roachlab::monitor;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kNow = 1'700'000'000'000'000'000LL;

TopicReport topic(const std::string& name, int writers, int readers, std::int64_t deadline_ns) {
  TopicReport t;
  t.topic = name;
  t.known = t.subscribed = true;
  t.writers = writers;
  t.readers = readers;
  t.oldest_writer_ns = writers > 0 ? kNow - 10'000 * kMs : 0;
  TopicStats s(deadline_ns);
  if (writers > 0) {
    for (int i = 0; i < 20; ++i)
      s.add_sample(kNow - (2000 - i * 100) * kMs, kNow - (2000 - i * 100) * kMs);
  }
  t.stats = s.summarize(kNow - 50 * kMs, 2000 * kMs);  // newest sample 50 ms before "now - 50"
  return t;
}

std::vector<std::string> kinds(const std::vector<HealthProblem>& p) {
  std::vector<std::string> out;
  for (const auto& x : p)
    out.push_back(x.topic + ":" + x.kind);
  return out;
}
using V = std::vector<std::string>;

TEST(Health, FlowingTopicsAreHealthy) {
  auto t = topic("roach/motor_command", 1, 1, 120 * kMs);
  EXPECT_FALSE(t.stats.deadline_being_missed);
  EXPECT_TRUE(assess_health({t}, {}, kNow, {}).empty());
}

TEST(Health, ANewestSampleOlderThanTheDeadlineIsAProblem) {
  auto t = topic("roach/motor_command", 1, 1, 120 * kMs);
  TopicStats s(120 * kMs);
  s.add_sample(kNow - 400 * kMs, kNow - 400 * kMs);
  t.stats = s.summarize(kNow, 2000 * kMs);
  const auto p = assess_health({t}, {}, kNow, {});
  EXPECT_EQ(kinds(p), V{"roach/motor_command:deadline"});
  EXPECT_EQ(p[0].detail, "newest sample 400 ms old > deadline 120 ms");
}

TEST(Health, AWriterThatNeverSentIsAProblemOnlyAfterItsGrace) {
  auto t = topic("roach/rigid_body_pose", 1, 0, 50 * kMs);
  t.stats = TopicStats(50 * kMs).summarize(kNow, 2000 * kMs);
  t.oldest_writer_ns = kNow - 300 * kMs;  // 300 < 50 + 500 grace
  EXPECT_TRUE(assess_health({t}, {}, kNow, {}).empty());
  t.oldest_writer_ns = kNow - 3000 * kMs;
  EXPECT_EQ(kinds(assess_health({t}, {}, kNow, {})), V{"roach/rigid_body_pose:deadline"});
}

TEST(Health, ReadersWithADeadlineAndNoWriterAreAProblemOthersAreNot) {
  auto cmd = topic("roach/motor_command", 0, 1, 120 * kMs);
  auto ctl = topic("roach/sim/control", 0, 1, kInfinite);  // no deadline: commands come rarely
  auto unused = topic("roach/camera_image", 0, 0, 200 * kMs);
  EXPECT_EQ(kinds(assess_health({cmd, ctl, unused}, {}, kNow, {})),
            V{"roach/motor_command:no-writer"});
  HealthOptions o;
  o.ignore = {"roach/motor_command"};
  o.expect = {"roach/camera_image"};
  EXPECT_EQ(kinds(assess_health({cmd, ctl, unused}, {}, kNow, o)),
            V{"roach/camera_image:no-writer"});
}

TEST(Health, IncompatiblePairsAreProblems) {
  QosMismatch m;
  m.writer.topic = "roach/rigid_body_pose";
  m.writer.guid = "w";
  m.reader.guid = "r";
  m.reasons = {{"RELIABILITY", "writer BEST_EFFORT < reader RELIABLE"}};
  const auto p = assess_health({}, {m}, kNow, {});
  EXPECT_EQ(kinds(p), V{"roach/rigid_body_pose:incompatible-qos"});
  EXPECT_NE(p[0].detail.find("RELIABILITY"), std::string::npos);
}

}  // namespace
