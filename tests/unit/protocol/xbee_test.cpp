// XBee API frame codec and streaming deframer.
#include "roachlab/protocol/xbee.hpp"

#include <gtest/gtest.h>

#include <random>

#include "protocol_test_util.hpp"

namespace roachlab::protocol::xbee {
namespace {

using test::Bytes;
using test::hex;

// Digi's classic example: TX request 16-bit, frame id 1, destination 0x5001, options 0,
// RF data "Hello". Checksum: 01+01+50+01+00+48+65+6C+6C+6F = 0x247, low byte 0x47,
// 0xFF - 0x47 = 0xB8.
const Bytes kDigiHello = hex("7E 00 0A 01 01 50 01 00 48 65 6C 6C 6F B8");

TEST(XbeeChecksum, DigiExample) {
  const Bytes data = hex("01 01 50 01 00 48 65 6C 6C 6F");
  EXPECT_EQ(checksum(data), 0xB8);
  // Receiver check: data + checksum sums to 0xFF.
  unsigned sum = 0xB8;
  for (auto b : data) {
    sum += b;
  }
  EXPECT_EQ(sum & 0xFFU, 0xFFU);
}

TEST(XbeeEncode, TxRequestMatchesDigiExample) {
  TxRequest16 req;
  req.frame_id = 0x01;
  req.destination = 0x5001;
  req.options = 0;
  req.rf_data = {'H', 'e', 'l', 'l', 'o'};
  const auto wire = encode_tx_request16(req);
  ASSERT_TRUE(wire.ok()) << wire.error().to_string();
  EXPECT_EQ(*wire, kDigiHello);
}

TEST(XbeeDecode, DigiExampleRoundTrip) {
  const auto data = decode_frame(kDigiHello);
  ASSERT_TRUE(data.ok()) << data.error().to_string();
  const auto req = parse_tx_request16(*data);
  ASSERT_TRUE(req.ok());
  EXPECT_EQ(req->frame_id, 1);
  EXPECT_EQ(req->destination, 0x5001);
  EXPECT_EQ(req->options, 0);
  EXPECT_EQ(req->rf_data, (Bytes{'H', 'e', 'l', 'l', 'o'}));
}

TEST(XbeeDecode, Errors) {
  const Bytes bad = hex("7E 00 0A 01 01 50 01 00 48 65 6C 6C 6F B9");  // checksum off by one
  EXPECT_EQ(decode_frame(bad).code(), Errc::bad_checksum);
  EXPECT_EQ(decode_frame(Bytes(kDigiHello.begin(), kDigiHello.end() - 1)).code(), Errc::truncated);
  Bytes extra = kDigiHello;
  extra.push_back(0);
  EXPECT_EQ(decode_frame(extra).code(), Errc::trailing_bytes);
  Bytes no_start = kDigiHello;
  no_start[0] = 0x7F;
  EXPECT_EQ(decode_frame(no_start).code(), Errc::bad_start_byte);
  EXPECT_EQ(decode_frame(hex("7E 00 00 FF")).code(), Errc::bad_length);
  EXPECT_EQ(decode_frame(Bytes{}).code(), Errc::truncated);
  EXPECT_EQ(encode_frame(Bytes{}).code(), Errc::bad_length);
  // Every prefix of a valid frame is an error, never a crash.
  for (std::size_t n = 0; n < kDigiHello.size(); ++n) {
    EXPECT_FALSE(decode_frame(ByteSpan(kDigiHello.data(), n)).ok()) << n;
  }
}

// Mode 2: TX request, frame id 0, destination 0x7D11, options 0, RF data 7E 13.
// Frame data 01 00 7D 11 00 7E 13: sum 0x120, low byte 0x20, checksum 0xFF - 0x20 = 0xDF.
// Escaped: 7D -> 7D 5D, 11 -> 7D 31, 7E -> 7D 5E, 13 -> 7D 33; the start byte is not escaped.
TEST(XbeeEscaping, Mode2EscapesDataBytes) {
  TxRequest16 req;
  req.frame_id = 0;
  req.destination = 0x7D11;
  req.rf_data = {0x7E, 0x13};
  const auto unescaped = encode_tx_request16(req, ApiMode::unescaped);
  ASSERT_TRUE(unescaped.ok());
  EXPECT_EQ(*unescaped, hex("7E 00 07 01 00 7D 11 00 7E 13 DF"));
  const auto escaped = encode_tx_request16(req, ApiMode::escaped);
  ASSERT_TRUE(escaped.ok());
  EXPECT_EQ(*escaped, hex("7E 00 07 01 00 7D 5D 7D 31 00 7D 5E 7D 33 DF"));
  const auto back = decode_frame(*escaped, ApiMode::escaped);
  ASSERT_TRUE(back.ok()) << back.error().to_string();
  EXPECT_EQ(*back, hex("01 00 7D 11 00 7E 13"));
}

// Length and checksum are escaped too: 17 bytes of frame data -> length 00 11 -> 00 7D 31.
// Frame data {0x81} alone has checksum 0xFF - 0x81 = 0x7E -> 7D 5E.
TEST(XbeeEscaping, LengthAndChecksumEscaped) {
  const Bytes seventeen(17, 0x00);  // checksum 0xFF
  const auto a = encode_frame(seventeen, ApiMode::escaped);
  ASSERT_TRUE(a.ok());
  ASSERT_GE(a->size(), 4U);
  EXPECT_EQ(Bytes(a->begin(), a->begin() + 4), hex("7E 00 7D 31"));
  EXPECT_EQ(a->back(), 0xFF);

  const auto b = encode_frame(Bytes{0x81}, ApiMode::escaped);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(*b, hex("7E 00 01 81 7D 5E"));
  const auto back = decode_frame(*b, ApiMode::escaped);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, Bytes{0x81});
  // Invalid escape (7D 00 -> 0x20 is not an escapable byte).
  EXPECT_EQ(decode_frame(hex("7E 00 01 7D 00 7E"), ApiMode::escaped).code(), Errc::bad_escape);
}

TEST(XbeeFrames, RxPacketTxStatusAt) {
  // RX packet from the robot: source 0x0001, RSSI 40 (-40 dBm), options 0, RF data 00 8E 41.
  // Frame data 81 00 01 28 00 00 8E 41: sum 0x81+0x01+0x28+0x8E+0x41 = 0x179 -> 0xFF-0x79 = 0x86.
  const Bytes wire = hex("7E 00 08 81 00 01 28 00 00 8E 41 86");
  Deframer d;
  const auto frames = d.feed(wire);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].type(), 0x81);
  const auto rx = parse_rx_packet16(frames[0].data);
  ASSERT_TRUE(rx.ok());
  EXPECT_EQ(rx->source, 0x0001);
  EXPECT_EQ(rx->rssi, 40);
  EXPECT_EQ(rx->rssi_dbm(), -40);
  EXPECT_FALSE(rx->address_broadcast());
  EXPECT_EQ(rx->rf_data, hex("00 8E 41"));
  RxPacket16 again = *rx;
  const auto re = encode_rx_packet16(again);
  ASSERT_TRUE(re.ok());
  EXPECT_EQ(*re, wire);

  // TX status: frame id 5, status 1 (no ACK). 89 05 01: sum 0x8F -> 0x70.
  const auto status_frame = decode_frame(hex("7E 00 03 89 05 01 70"));
  ASSERT_TRUE(status_frame.ok());
  const auto st = parse_tx_status(*status_frame);
  ASSERT_TRUE(st.ok());
  EXPECT_EQ(st->frame_id, 5);
  EXPECT_EQ(st->status, static_cast<std::uint8_t>(TxStatusCode::no_ack));
  EXPECT_FALSE(st->success());
  EXPECT_EQ(build_tx_status(*st), hex("89 05 01"));
  EXPECT_EQ(parse_tx_status(hex("89 05 01 00")).code(), Errc::bad_length);
  EXPECT_EQ(parse_tx_status(hex("89 05")).code(), Errc::truncated);
  EXPECT_EQ(parse_tx_status(hex("81 05 01")).code(), Errc::wrong_type);
  EXPECT_EQ(parse_rx_packet16(hex("81 00 01 28")).code(), Errc::truncated);
  EXPECT_EQ(parse_tx_request16(hex("81 00 01 28 00")).code(), Errc::wrong_type);
  EXPECT_EQ(parse_rx_packet16(Bytes{}).code(), Errc::truncated);

  // AT command "CH" = 0x0F (set channel), then the response.
  AtCommand at;
  at.frame_id = 0x52;
  at.command = {{'C', 'H'}};
  at.parameter = {0x0F};
  const auto at_data = build_at_command(at);
  ASSERT_TRUE(at_data.ok());
  EXPECT_EQ(*at_data, hex("08 52 43 48 0F"));
  const auto at_back = parse_at_command(*at_data);
  ASSERT_TRUE(at_back.ok());
  EXPECT_EQ(at_back->command[0], 'C');
  EXPECT_EQ(at_back->parameter, Bytes{0x0F});
  const auto resp = parse_at_response(hex("88 52 4D 59 00 00 01"));
  ASSERT_TRUE(resp.ok());
  EXPECT_EQ(resp->command[0], 'M');
  EXPECT_EQ(resp->command[1], 'Y');
  EXPECT_EQ(resp->status, 0);
  EXPECT_EQ(resp->data, hex("00 01"));
  const auto resp_bytes = build_at_response(*resp);
  ASSERT_TRUE(resp_bytes.ok());
  EXPECT_EQ(*resp_bytes, hex("88 52 4D 59 00 00 01"));
}

TEST(XbeeFrames, RfDataLimit) {
  TxRequest16 req;
  req.rf_data.assign(kMaxRfData, 0xAA);
  EXPECT_TRUE(build_tx_request16(req).ok());
  req.rf_data.push_back(0);
  EXPECT_EQ(build_tx_request16(req).code(), Errc::payload_too_large);
}

TEST(XbeeDeframer, GarbageBeforeFrameIsDiscarded) {
  Deframer d;
  const Bytes stream = test::concat({hex("00 42 FF 13"), kDigiHello, hex("01 02")});
  const auto frames = d.feed(stream);
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].data, hex("01 01 50 01 00 48 65 6C 6C 6F"));
  EXPECT_EQ(d.stats().frames_ok, 1U);
  EXPECT_EQ(d.stats().bytes_discarded, 6U);
  EXPECT_EQ(d.stats().checksum_errors, 0U);
}

TEST(XbeeDeframer, ByteByByteFeedsGiveTheSameFrames) {
  for (const ApiMode mode : {ApiMode::unescaped, ApiMode::escaped}) {
    Bytes stream;
    std::vector<Bytes> expected;
    for (int i = 0; i < 5; ++i) {
      TxRequest16 req;
      req.frame_id = static_cast<std::uint8_t>(i);
      req.destination = 0x7D11;
      req.rf_data = {0x7E, 0x7D, 0x11, 0x13, static_cast<std::uint8_t>(i)};
      const auto data = build_tx_request16(req);
      ASSERT_TRUE(data.ok());
      expected.push_back(*data);
      const auto wire = encode_frame(*data, mode);
      ASSERT_TRUE(wire.ok());
      stream.insert(stream.end(), wire->begin(), wire->end());
    }
    Deframer d(DeframerSettings{mode, kDefaultMaxFrameLength});
    std::vector<Frame> frames;
    for (const auto b : stream) {
      d.feed(ByteSpan(&b, 1), frames);
    }
    ASSERT_EQ(frames.size(), expected.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      EXPECT_EQ(frames[i].data, expected[i]);
    }
    EXPECT_EQ(d.stats().frames_ok, 5U);
    EXPECT_EQ(d.stats().bytes_discarded, 0U);
    EXPECT_FALSE(d.in_frame());
  }
}

TEST(XbeeDeframer, ChecksumErrorCountedAndNextFrameDelivered) {
  const Bytes bad = hex("7E 00 0A 01 01 50 01 00 48 65 6C 6C 6F B9");  // checksum off by one
  Deframer d;
  const auto frames = d.feed(test::concat({bad, kDigiHello}));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(d.stats().checksum_errors, 1U);
  EXPECT_EQ(d.stats().frames_ok, 1U);
  EXPECT_EQ(d.stats().truncated_frames, 0U);
}

// A frame cut short after 6 bytes, then a complete frame. In mode 1 the deframer consumes the
// second frame's bytes as data of the first (it cannot know), sees the checksum fail with a
// 0x7E inside and rescans from that 0x7E.
TEST(XbeeDeframer, TruncatedFrameThenCompleteFrame) {
  const Bytes cut(kDigiHello.begin(), kDigiHello.begin() + 6);
  for (const ApiMode mode : {ApiMode::unescaped, ApiMode::escaped}) {
    Deframer d(DeframerSettings{mode, kDefaultMaxFrameLength});
    std::vector<Frame> frames;
    for (const auto b : test::concat({cut, kDigiHello, kDigiHello})) {
      d.feed(ByteSpan(&b, 1), frames);
    }
    ASSERT_EQ(frames.size(), 2U) << static_cast<int>(mode);
    EXPECT_EQ(frames[0].data, hex("01 01 50 01 00 48 65 6C 6C 6F"));
    EXPECT_EQ(d.stats().truncated_frames, 1U);
    EXPECT_EQ(d.stats().checksum_errors, 0U);
    EXPECT_EQ(d.stats().frames_ok, 2U);
  }
}

TEST(XbeeDeframer, Mode1DataMayContainStartByte) {
  TxRequest16 req;
  req.rf_data = {0x7E, 0x00, 0x7E, 0x7E};
  const auto wire = encode_tx_request16(req);
  ASSERT_TRUE(wire.ok());
  Deframer d;
  const auto frames = d.feed(*wire);
  ASSERT_EQ(frames.size(), 1U);
  const auto back = parse_tx_request16(frames[0].data);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->rf_data, req.rf_data);
}

TEST(XbeeDeframer, OversizeLengthRejected) {
  for (const ApiMode mode : {ApiMode::unescaped, ApiMode::escaped}) {
    Deframer d(DeframerSettings{mode, 32});
    // Declared length 0x0021 = 33 > 32, followed by 5 stray bytes, then a good frame.
    const auto frames = d.feed(test::concat({hex("7E 00 21 01 02 03 04 05"), kDigiHello}));
    ASSERT_EQ(frames.size(), 1U);
    EXPECT_EQ(d.stats().oversize_length, 1U);
    EXPECT_EQ(d.stats().bytes_discarded, 5U);
    EXPECT_EQ(d.stats().frames_ok, 1U);
  }
  // Default limit 256: 256 accepted, 257 not.
  Deframer d;
  const auto ok = encode_frame(Bytes(256, 0x01));
  ASSERT_TRUE(ok.ok());
  EXPECT_EQ(d.feed(*ok).size(), 1U);
  const auto big = encode_frame(Bytes(257, 0x01));
  ASSERT_TRUE(big.ok());
  EXPECT_EQ(d.feed(*big).size(), 0U);
  EXPECT_EQ(d.stats().oversize_length, 1U);
}

TEST(XbeeDeframer, EscapeErrorsAndZeroLength) {
  Deframer d(DeframerSettings{ApiMode::escaped, kDefaultMaxFrameLength});
  // 7D 00: 0x00 ^ 0x20 = 0x20 is not an escapable byte.
  auto frames = d.feed(test::concat({hex("7E 00 03 7D 00 01 02 03"), kDigiHello}));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(d.stats().escape_errors, 1U);
  // An escape interrupted by a start byte.
  frames = d.feed(test::concat({hex("7E 00 03 01 7D"), kDigiHello}));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(d.stats().escape_errors, 2U);
  EXPECT_EQ(d.stats().truncated_frames, 0U);

  Deframer z;
  frames = z.feed(test::concat({hex("7E 00 00 FF"), kDigiHello}));
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(z.stats().zero_length, 1U);
}

TEST(XbeeDeframer, AbandonPartialRescansInMode1) {
  Deframer d;
  // Noise 7E 00 40 claims a 64-byte frame and swallows a real frame that follows.
  auto frames = d.feed(test::concat({hex("7E 00 40"), kDigiHello}));
  EXPECT_TRUE(frames.empty());
  EXPECT_TRUE(d.in_frame());
  std::vector<Frame> out;
  EXPECT_EQ(d.abandon_partial(out), 1U);
  ASSERT_EQ(out.size(), 1U);
  EXPECT_EQ(out[0].data, hex("01 01 50 01 00 48 65 6C 6C 6F"));
  EXPECT_EQ(d.stats().truncated_frames, 1U);
  EXPECT_FALSE(d.in_frame());
  d.reset();
  EXPECT_EQ(d.stats().frames_ok, 0U);
}

// Random frames with random noise (no 0x7E) between them, fed in random chunk sizes: every
// frame comes out, in order, in both modes.
TEST(XbeeDeframer, RandomChunksAndNoise) {
  std::mt19937 rng(1234);
  for (const ApiMode mode : {ApiMode::unescaped, ApiMode::escaped}) {
    Bytes stream;
    std::vector<Bytes> expected;
    std::size_t noise = 0;
    for (int i = 0; i < 200; ++i) {
      const std::size_t n_noise = rng() % 4;
      for (std::size_t k = 0; k < n_noise; ++k) {
        std::uint8_t b = static_cast<std::uint8_t>(rng());
        if (b == kStartByte) {
          b = 0;
        }
        stream.push_back(b);
      }
      noise += n_noise;
      Bytes data(1 + rng() % 120);
      for (auto& b : data) {
        b = static_cast<std::uint8_t>(rng());
      }
      const auto wire = encode_frame(data, mode);
      ASSERT_TRUE(wire.ok());
      stream.insert(stream.end(), wire->begin(), wire->end());
      expected.push_back(std::move(data));
    }
    Deframer d(DeframerSettings{mode, kDefaultMaxFrameLength});
    std::vector<Frame> frames;
    std::size_t pos = 0;
    while (pos < stream.size()) {
      const std::size_t n = std::min<std::size_t>(1 + rng() % 40, stream.size() - pos);
      d.feed(ByteSpan(stream.data() + pos, n), frames);
      pos += n;
    }
    ASSERT_EQ(frames.size(), expected.size());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      ASSERT_EQ(frames[i].data, expected[i]) << i;
    }
    EXPECT_EQ(d.stats().bytes_discarded, noise);
    EXPECT_EQ(d.stats().checksum_errors + d.stats().truncated_frames, 0U);
  }
}

// Pure noise never crashes, never delivers a frame with a bad checksum and keeps memory bounded
// (the deframer can only ever hold max_frame_length bytes of frame data).
TEST(XbeeDeframer, NoiseIsSurvived) {
  std::mt19937 rng(99);
  for (const ApiMode mode : {ApiMode::unescaped, ApiMode::escaped}) {
    Deframer d(DeframerSettings{mode, 64});
    Bytes noise(200000);
    for (auto& b : noise) {
      b = static_cast<std::uint8_t>(rng() % 8 == 0 ? 0x7E : rng());
    }
    const auto frames = d.feed(noise);
    for (const auto& f : frames) {
      ASSERT_LE(f.data.size(), 64U);
      ASSERT_FALSE(f.data.empty());
    }
    const auto& s = d.stats();
    EXPECT_EQ(s.frames_ok, frames.size());
    EXPECT_GT(s.bytes_discarded + s.checksum_errors + s.oversize_length + s.truncated_frames, 0U);
    // The stream still works afterwards.
    std::vector<Frame> out;
    while (d.in_frame()) {  // each call drops at least the partial frame's start byte
      d.abandon_partial(out);
    }
    out.clear();
    d.feed(encode_frame(Bytes{0x01, 0x02}, mode).value(), out);
    ASSERT_FALSE(out.empty());
    EXPECT_EQ(out.back().data, (Bytes{0x01, 0x02}));
  }
}

}  // namespace
}  // namespace roachlab::protocol::xbee
