// RobotLink's reply accounting against a scripted byte stream that plays the robot's radio:
// every frame the link reads is either returned as the reply or counted, and a late reply from an
// earlier command is never returned as the answer to a newer one.
#include "roachlab/radio/robot_link.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <deque>
#include <vector>

#include "roachlab/protocol/robot_payload.hpp"
#include "roachlab/protocol/xbee.hpp"

namespace {

namespace robot = roachlab::protocol::robot;
namespace xbee = roachlab::protocol::xbee;
using namespace std::chrono_literals;

// Bytes queued by the test are handed out one chunk per read_some (as the serial driver hands
// out what has arrived); every write_all queues the chunks scripted for that write.
class ScriptedRadio : public roachlab::io::ByteStream {
 public:
  std::size_t read_some(std::uint8_t* buffer, std::size_t capacity,
                        std::chrono::milliseconds) override {
    if (chunks_.empty())
      return 0;
    std::vector<std::uint8_t> c = std::move(chunks_.front());
    chunks_.pop_front();
    const std::size_t n = std::min(capacity, c.size());
    std::copy(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n), buffer);
    return n;
  }
  void write_all(const std::uint8_t*, std::size_t) override {
    ++writes;
    if (!on_write.empty()) {
      for (auto& c : on_write.front())
        chunks_.push_back(std::move(c));
      on_write.pop_front();
    }
  }
  void arrive(std::vector<std::uint8_t> bytes) { chunks_.push_back(std::move(bytes)); }

  std::deque<std::vector<std::vector<std::uint8_t>>> on_write;  // per write: chunks to deliver
  int writes = 0;

 private:
  std::deque<std::vector<std::uint8_t>> chunks_;
};

std::vector<std::uint8_t> telemetry_frame(std::uint32_t index, std::uint16_t source = 0x0001) {
  robot::TelemetrySample t;
  t.index = index;
  t.time_us = index * 1000;
  xbee::RxPacket16 rx;
  rx.source = source;
  rx.rssi = 40;
  rx.rf_data = robot::encode_telemetry(t);
  return xbee::encode_rx_packet16(rx).value();
}

std::vector<std::uint8_t> join(std::vector<std::uint8_t> a, const std::vector<std::uint8_t>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

std::uint32_t index_of(const roachlab::radio::Reply& r) {
  return std::get<robot::TelemetrySample>(r.payload.reply).index;
}

roachlab::radio::LinkSettings fast_timeout() {
  roachlab::radio::LinkSettings c;
  c.reply_timeout = 5ms;
  return c;
}

TEST(RobotLink, ReplyWaitingBeforeTheCommandIsStaleAndNotReturned) {
  ScriptedRadio radio;
  roachlab::radio::RobotLink link(radio, fast_timeout());
  radio.arrive(telemetry_frame(1));  // the late reply to an earlier, timed-out command
  radio.on_write.push_back({telemetry_frame(2)});
  const auto r = link.set_velocity(100, 100);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(index_of(*r), 2u);
  EXPECT_EQ(link.stats().stale_replies, 1u);
  EXPECT_EQ(link.stats().replies_ok, 1u);
}

TEST(RobotLink, OfTwoRepliesInOneReadTheNewestAnswersAndTheOlderIsCounted) {
  ScriptedRadio radio;
  roachlab::radio::RobotLink link(radio, fast_timeout());
  radio.on_write.push_back({join(telemetry_frame(7), telemetry_frame(8))});
  const auto r = link.set_velocity(100, 100);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(index_of(*r), 8u);
  EXPECT_EQ(link.stats().stale_replies, 1u);
  EXPECT_EQ(link.stats().replies_ok, 1u);
}

TEST(RobotLink, EveryFrameReadIsEitherTheReplyOrCounted) {
  ScriptedRadio radio;
  roachlab::radio::RobotLink link(radio, fast_timeout());
  // 1: reply from another radio, then the reply; 2: nothing (timeout); 3: the late reply of 2
  // and the reply of 3 in one read; 4: a WHO_AM_I-type reply (unexpected) and the reply.
  xbee::RxPacket16 who;
  who.source = 0x0001;
  who.rf_data = robot::encode_reply(robot::WhoAmIReply{"VelociRoACH test"}).value();
  radio.on_write.push_back({telemetry_frame(10, 0x0002), telemetry_frame(11)});
  radio.on_write.push_back({});
  radio.on_write.push_back({join(telemetry_frame(12), telemetry_frame(13))});
  radio.on_write.push_back({xbee::encode_rx_packet16(who).value(), telemetry_frame(14)});
  std::vector<std::uint32_t> got;
  for (int i = 0; i < 4; ++i) {
    if (const auto r = link.set_velocity(100, 100))
      got.push_back(index_of(*r));
  }
  EXPECT_EQ(got, (std::vector<std::uint32_t>{11, 13, 14}));
  const auto s = link.stats();
  EXPECT_EQ(s.replies_ok, 3u);
  EXPECT_EQ(s.reply_timeouts, 1u);
  EXPECT_EQ(s.unexpected_source, 1u);
  EXPECT_EQ(s.stale_replies, 1u);
  EXPECT_EQ(s.unexpected_type, 1u);
  // Six robot frames were sent from address 1 and 2: each is accounted for exactly once.
  EXPECT_EQ(s.replies_ok + s.stale_replies + s.unexpected_type + s.unexpected_source, 6u);
}

}  // namespace
