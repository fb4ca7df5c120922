// VelociRoACH payload codec: commands (host -> robot), replies (robot -> host), unit helpers.
#include "roachlab/protocol/robot_payload.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "protocol_test_util.hpp"

namespace roachlab::protocol::robot {
namespace {

using test::Bytes;
using test::hex;

TelemetrySample sample() {
  TelemetrySample t;
  t.index = 0x01020304;
  t.time_us = 123456789;
  t.pos_l = 65536 * 3 + 100;
  t.pos_r = -65536 * 2 - 7;
  t.compos_l = 200000;
  t.compos_r = -200000;
  t.dc_l = 3800;
  t.dc_r = -3800;
  t.gyro_x = 164;
  t.gyro_y = -1640;
  t.gyro_z = 32767;
  t.acc_x = 4096;
  t.acc_y = -4096;
  t.acc_z = -32768;
  t.bemf_l = 512;
  t.bemf_r = -300;
  t.vbatt = 880;
  return t;
}

TEST(RobotTelemetry, LayoutIsPackedLittleEndian) {
  const Bytes p = encode_telemetry(sample());
  ASSERT_EQ(p.size(), 2U + 46U);
  EXPECT_EQ(p[0], 0x00);                                               // status
  EXPECT_EQ(p[1], 0x20);                                               // telemetry type
  EXPECT_EQ(Bytes(p.begin() + 2, p.begin() + 6), hex("04 03 02 01"));  // index LE
  // posL at data offset 8: 3*65536+100 = 0x00030064
  EXPECT_EQ(Bytes(p.begin() + 10, p.begin() + 14), hex("64 00 03 00"));
  // dcL at data offset 24: 3800 = 0x0ED8; Vbatt last: 880 = 0x0370
  EXPECT_EQ(Bytes(p.begin() + 26, p.begin() + 28), hex("D8 0E"));
  EXPECT_EQ(Bytes(p.end() - 2, p.end()), hex("70 03"));
}

TEST(RobotTelemetry, RoundTripAndSiUnits) {
  const TelemetrySample t = sample();
  const auto back = decode_telemetry(encode_telemetry(t, 7));
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(back->index, t.index);
  EXPECT_EQ(back->time_us, t.time_us);
  EXPECT_EQ(back->pos_l, t.pos_l);
  EXPECT_EQ(back->pos_r, t.pos_r);
  EXPECT_EQ(back->compos_l, t.compos_l);
  EXPECT_EQ(back->compos_r, t.compos_r);
  EXPECT_EQ(back->dc_l, t.dc_l);
  EXPECT_EQ(back->dc_r, t.dc_r);
  EXPECT_EQ(back->gyro_x, t.gyro_x);
  EXPECT_EQ(back->gyro_y, t.gyro_y);
  EXPECT_EQ(back->gyro_z, t.gyro_z);
  EXPECT_EQ(back->acc_x, t.acc_x);
  EXPECT_EQ(back->acc_y, t.acc_y);
  EXPECT_EQ(back->acc_z, t.acc_z);
  EXPECT_EQ(back->bemf_l, t.bemf_l);
  EXPECT_EQ(back->bemf_r, t.bemf_r);
  EXPECT_EQ(back->vbatt, t.vbatt);

  const double pi = units::kPi;
  EXPECT_NEAR(units::counts_to_rad(back->pos_l), 2 * pi * (3 + 100.0 / 65536), 1e-12);
  EXPECT_NEAR(units::gyro_to_rad_per_s(back->gyro_x), 10.0 * pi / 180.0, 1e-12);  // 164 LSB
  EXPECT_NEAR(units::gyro_to_rad_per_s(back->gyro_y), -100.0 * pi / 180.0, 1e-12);
  EXPECT_NEAR(units::accel_to_m_per_s2(back->acc_x), 9.80665, 1e-12);
  EXPECT_NEAR(units::accel_to_m_per_s2(back->acc_z), -8 * 9.80665, 1e-12);
  EXPECT_NEAR(units::pwm_to_fraction(back->dc_l), 0.95, 1e-12);

  // Through the generic reply decoder as well.
  const auto reply = decode_reply(encode_telemetry(t, 7));
  ASSERT_TRUE(reply.ok());
  EXPECT_EQ(reply->status, 7);
  ASSERT_TRUE(std::holds_alternative<TelemetrySample>(reply->reply));
  EXPECT_EQ(std::get<TelemetrySample>(reply->reply).vbatt, 880);
}

TEST(RobotTelemetry, WrongLengthOrType) {
  Bytes p = encode_telemetry(sample());
  p.pop_back();
  EXPECT_EQ(decode_telemetry(p).code(), Errc::bad_length);
  EXPECT_EQ(decode_reply(p).code(), Errc::bad_length);
  p.push_back(0);
  p.push_back(0);
  EXPECT_EQ(decode_telemetry(p).code(), Errc::bad_length);
  EXPECT_EQ(decode_telemetry(hex("00 96 00 00 00 00")).code(), Errc::wrong_type);
  EXPECT_EQ(decode_telemetry(hex("00")).code(), Errc::truncated);
}

TEST(RobotUnits, Conversions) {
  using namespace units;
  EXPECT_DOUBLE_EQ(counts_to_rad(65536), 2 * kPi);
  EXPECT_DOUBLE_EQ(counts_to_rad(-16384), -kPi / 2);
  EXPECT_EQ(rad_to_counts(kPi), 32768);
  EXPECT_EQ(rad_to_counts(1e30), std::numeric_limits<std::int32_t>::max());
  // The paper's action range: 2 rev/s = 131.072 -> 131, 9 rev/s = 589.824 -> 590.
  EXPECT_EQ(rev_per_s_to_counts_per_ms(2.0), 131);
  EXPECT_EQ(rev_per_s_to_counts_per_ms(9.0), 590);
  EXPECT_EQ(rev_per_s_to_counts_per_ms(-9.0), -590);
  EXPECT_EQ(rev_per_s_to_counts_per_ms(1000.0), 32767);  // saturates
  EXPECT_EQ(rev_per_s_to_counts_per_ms(-1000.0), -32768);
  EXPECT_EQ(rev_per_s_to_counts_per_ms(std::nan("")), 0);
  EXPECT_EQ(rev_per_s_to_counts_per_ms(std::numeric_limits<double>::infinity()), 32767);
  EXPECT_DOUBLE_EQ(counts_per_ms_to_rev_per_s(65.536), 1.0);
  EXPECT_NEAR(counts_per_ms_to_rad_per_s(65.536), 2 * kPi, 1e-12);
  EXPECT_EQ(fraction_to_pwm(0.5), 2000);
  EXPECT_EQ(fraction_to_pwm(1.0), 3800);  // firmware clip
  EXPECT_EQ(fraction_to_pwm(-2.0), -3800);
  EXPECT_EQ(fraction_to_pwm(std::nan("")), 0);
  EXPECT_DOUBLE_EQ(pwm_to_fraction(4000), 1.0);
  EXPECT_DOUBLE_EQ(pwm_to_fraction(-1000), -0.25);
}

TEST(RobotCommands, SetVelGetImuBytes) {
  const auto p = encode_command(SetVelGetImu{300, -300});
  ASSERT_TRUE(p.ok());
  // status 0, type 0x96, 300 = 0x012C, -300 = 0xFED4
  EXPECT_EQ(*p, hex("00 96 2C 01 D4 FE"));
  const auto back = decode_command(*p);
  ASSERT_TRUE(back.ok());
  const auto* c = std::get_if<SetVelGetImu>(&back->command);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->left, 300);
  EXPECT_EQ(c->right, -300);
}

TEST(RobotCommands, PaperPidGains) {
  SetPidGains g;
  g.left = PidGains{1800, 200, 100, 0, 0};
  g.right = g.left;
  const auto p = encode_command(g);
  ASSERT_TRUE(p.ok());
  ASSERT_EQ(p->size(), 22U);
  EXPECT_EQ(Bytes(p->begin(), p->begin() + 8), hex("00 82 08 07 C8 00 64 00"));
  const auto back = decode_command(*p);
  ASSERT_TRUE(back.ok());
  const auto& gains = std::get<SetPidGains>(back->command);
  EXPECT_EQ(gains.left, g.left);
  EXPECT_EQ(gains.right, g.right);
}

TEST(RobotCommands, EveryCommandRoundTrips) {
  SetVelProfile profile;
  profile.left = VelProfileSide{100, {{0x1000, 0x1000, 0x1000, 0x1000}}, 1};
  profile.right = VelProfileSide{120, {{0x800, 0x1800, 0x1000, 0x1000}}, 0};
  const std::vector<Command> commands = {Echo{{1, 2, 3}},
                                         SetThrustOpenLoop{1, -2000},
                                         PidStartMotors{},
                                         SetPidGains{{1, 2, 3, 4, 5}, {6, 7, 8, 9, 10}},
                                         GetAmsPos{},
                                         profile,
                                         WhoAmI{},
                                         StartTelemetry{5000},
                                         ZeroPos{},
                                         StartTimedRun{3000},
                                         PidStopMotors{},
                                         SetPhase{0x8000},
                                         SetThrustGetImu{1500, -1500},
                                         SetVelGetImu{131, 590},
                                         SetPidOutputChannel{2}};
  const std::vector<std::size_t> sizes = {5, 6, 2, 22, 2, 26, 2, 6, 2, 4, 2, 6, 6, 6, 4};
  ASSERT_EQ(commands.size(), sizes.size());
  for (std::size_t i = 0; i < commands.size(); ++i) {
    const auto p = encode_command(commands[i]);
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->size(), sizes[i]) << command_name((*p)[1]);
    EXPECT_EQ((*p)[1], static_cast<std::uint8_t>(command_code(commands[i])));
    const auto back = decode_command(*p);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_EQ(back->command.index(), commands[i].index());
    const auto again = encode_command(back->command);
    ASSERT_TRUE(again.ok());
    EXPECT_EQ(*again, *p);
  }
  const auto decoded = decode_command(*encode_command(profile));
  ASSERT_TRUE(decoded.ok());
  const auto& prof = std::get<SetVelProfile>(decoded->command);
  EXPECT_EQ(prof.left, profile.left);
  EXPECT_EQ(prof.right, profile.right);
}

TEST(RobotCommands, Errors) {
  EXPECT_EQ(decode_command(Bytes{}).code(), Errc::truncated);
  EXPECT_EQ(decode_command(hex("00")).code(), Errc::truncated);
  EXPECT_EQ(decode_command(hex("00 55")).code(), Errc::unknown_type);
  EXPECT_EQ(decode_command(hex("00 20")).code(), Errc::unknown_type);  // telemetry is a reply
  EXPECT_EQ(decode_command(hex("00 96 2C 01 D4")).code(), Errc::bad_length);
  EXPECT_EQ(decode_command(hex("00 96 2C 01 D4 FE 00")).code(), Errc::bad_length);
  EXPECT_EQ(decode_command(hex("00 82 00 00")).code(), Errc::bad_length);
  EXPECT_EQ(decode_command(hex("00 93 00 80 00")).code(), Errc::bad_length);
  const auto err = decode_command(hex("00 96 01"));
  EXPECT_NE(err.error().to_string().find("bad_length"), std::string::npos);
  // Hosts send filler text with WHO_AM_I / ZERO_POS; the firmware ignores it.
  const Bytes who =
      test::concat({hex("00 8E"), Bytes{'R', 'o', 'b', 'o', 't', ' ', 'E', 'c', 'h', 'o'}});
  const auto w = decode_command(who);
  ASSERT_TRUE(w.ok());
  EXPECT_TRUE(std::holds_alternative<WhoAmI>(w->command));
  EXPECT_EQ(encode_command(Echo{Bytes(99, 0)}).code(), Errc::payload_too_large);
}

TEST(RobotReplies, EveryReplyRoundTrips) {
  const std::vector<Reply> replies = {sample(),
                                      EchoReply{{9, 8, 7}},
                                      WhoAmIReply{"VR v1.2 roach"},
                                      PidGainsReply{{1800, 200, 100, 0, 0}, {1800, 200, 100, 0, 0}},
                                      AmsPosReply{12345, -54321},
                                      ZeroPosReply{-1, 65536}};
  const std::vector<std::size_t> sizes = {48, 5, 15, 22, 10, 10};
  for (std::size_t i = 0; i < replies.size(); ++i) {
    const auto p = encode_reply(replies[i], 0);
    ASSERT_TRUE(p.ok());
    EXPECT_EQ(p->size(), sizes[i]);
    const auto back = decode_reply(*p);
    ASSERT_TRUE(back.ok()) << back.error().to_string();
    EXPECT_EQ(back->reply.index(), replies[i].index());
    EXPECT_EQ(*encode_reply(back->reply, 0), *p);
  }
  const auto who = decode_reply(hex("00 8E 56 52 00 00"));  // "VR" + NUL padding
  ASSERT_TRUE(who.ok());
  EXPECT_EQ(std::get<WhoAmIReply>(who->reply).version, "VR");
  const auto zero = decode_reply(hex("00 90 01 00 00 00 FF FF FF FF"));
  ASSERT_TRUE(zero.ok());
  EXPECT_EQ(std::get<ZeroPosReply>(zero->reply).left, 1);
  EXPECT_EQ(std::get<ZeroPosReply>(zero->reply).right, -1);
}

TEST(RobotReplies, Errors) {
  EXPECT_EQ(decode_reply(hex("00 96 00 00 00 00")).code(), Errc::unknown_type);
  EXPECT_EQ(decode_reply(hex("00 84 00 00 00 00")).code(), Errc::bad_length);
  EXPECT_EQ(decode_reply(hex("00 90")).code(), Errc::bad_length);
  EXPECT_EQ(decode_reply(hex("00 82 01")).code(), Errc::bad_length);
  EXPECT_EQ(encode_reply(WhoAmIReply{std::string(99, 'x')}).code(), Errc::payload_too_large);
}

// Every type byte with every data length up to 60: a value or an error, never UB (run under
// ASan/UBSan with -DROACHLAB_SANITIZE=ON).
TEST(RobotPayload, ExhaustiveTypesAndLengths) {
  std::size_t commands_ok = 0;
  std::size_t replies_ok = 0;
  for (int type = 0; type < 256; ++type) {
    for (std::size_t n = 0; n <= 60; ++n) {
      Bytes p(2 + n, 0x5A);
      p[1] = static_cast<std::uint8_t>(type);
      commands_ok += decode_command(p).ok() ? 1 : 0;
      replies_ok += decode_reply(p).ok() ? 1 : 0;
    }
  }
  // ECHO and the 5 data-less commands accept every length, the 9 fixed-size commands one length
  // each: (1 + 5) * 61 + 9.
  EXPECT_EQ(commands_ok, 6U * 61U + 9U);
  // ECHO and WHO_AM_I replies: any length; telemetry, gains, AMS, ZERO_POS: one each (46 <= 60).
  EXPECT_EQ(replies_ok, 2U * 61U + 4U);
}

}  // namespace
}  // namespace roachlab::protocol::robot
