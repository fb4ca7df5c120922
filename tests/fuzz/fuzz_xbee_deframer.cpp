// libFuzzer target: the XBee streaming deframer and single-frame decoder.
//
// Properties checked on every input, in both API modes and with two length limits:
//  - feeding the input whole and byte by byte gives the same frames and the same counters;
//  - every delivered frame is 1..max_frame_length bytes, re-encodes and decodes to itself;
//  - frames_ok equals the number of frames delivered;
//  - after draining partial frames, a valid frame fed next is delivered intact.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "roachlab/protocol/xbee.hpp"

namespace {

using roachlab::protocol::ByteSpan;
namespace xbee = roachlab::protocol::xbee;

void check(bool condition) {
  if (!condition) {
    std::abort();
  }
}

bool same_stats(const xbee::DeframerStats& a, const xbee::DeframerStats& b) {
  return a.frames_ok == b.frames_ok && a.checksum_errors == b.checksum_errors &&
         a.truncated_frames == b.truncated_frames && a.oversize_length == b.oversize_length &&
         a.zero_length == b.zero_length && a.escape_errors == b.escape_errors &&
         a.bytes_discarded == b.bytes_discarded;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const ByteSpan input(data, size);
  for (const xbee::ApiMode mode : {xbee::ApiMode::unescaped, xbee::ApiMode::escaped}) {
    for (const std::size_t max_length : {xbee::kDefaultMaxFrameLength, std::size_t{16}}) {
      const xbee::DeframerSettings config{mode, max_length};
      xbee::Deframer whole(config);
      xbee::Deframer bytewise(config);
      std::vector<xbee::Frame> a = whole.feed(input);
      std::vector<xbee::Frame> b;
      for (std::size_t i = 0; i < size; ++i) {
        bytewise.feed(input.subspan(i, 1), b);
      }
      check(a.size() == b.size());
      check(same_stats(whole.stats(), bytewise.stats()));
      check(whole.stats().frames_ok == a.size());
      for (std::size_t i = 0; i < a.size(); ++i) {
        check(a[i].data == b[i].data);
        check(!a[i].data.empty() && a[i].data.size() <= max_length);
        const auto wire = xbee::encode_frame(a[i].data, mode);
        check(wire.ok());
        const auto back = xbee::decode_frame(*wire, mode);
        check(back.ok() && *back == a[i].data);
        (void)xbee::parse_tx_request16(a[i].data);
        (void)xbee::parse_rx_packet16(a[i].data);
        (void)xbee::parse_tx_status(a[i].data);
        (void)xbee::parse_at_command(a[i].data);
        (void)xbee::parse_at_response(a[i].data);
      }
      // Drain and resynchronise: a valid frame afterwards must come through.
      std::vector<xbee::Frame> rest;
      std::size_t guard = 0;
      while (whole.in_frame()) {
        whole.abandon_partial(rest);
        check(++guard <= size + 1);
      }
      const std::vector<std::uint8_t> probe{0x01, 0x7E, 0x7D, 0x11, 0x13};
      rest.clear();
      whole.feed(xbee::encode_frame(probe, mode).value(), rest);
      check(rest.size() == 1 && rest[0].data == probe);
    }
  }
  (void)xbee::decode_frame(input, xbee::ApiMode::unescaped);
  (void)xbee::decode_frame(input, xbee::ApiMode::escaped);
  return 0;
}
