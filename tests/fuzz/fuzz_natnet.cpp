// libFuzzer target: every NatNet decoder, for every stream version 2.0 .. 4.1.
//
// The input is one UDP payload (header + message), so the real Motive captures are valid seeds.
// The bytes after the 4-byte header are handed to every decoder whatever the header says.
// Properties: a decoded FRAMEOFDATA re-encodes to the same bytes (the end-of-data tag, which is
// not kept, aside); a decoded MODELDEF re-encodes to exactly the same bytes; handshake
// messages survive decode -> encode -> decode.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "roachlab/protocol/natnet.hpp"

namespace {

using roachlab::protocol::ByteSpan;
namespace natnet = roachlab::protocol::natnet;

void check(bool condition) {
  if (!condition) {
    std::abort();
  }
}

constexpr natnet::Version kVersions[] = {{2, 0, 0, 0},  {2, 1, 0, 0}, {2, 3, 0, 0}, {2, 5, 0, 0},
                                         {2, 6, 0, 0},  {2, 7, 0, 0}, {2, 9, 0, 0}, {2, 10, 0, 0},
                                         {2, 11, 0, 0}, {3, 0, 0, 0}, {3, 1, 0, 0}, {4, 0, 0, 0},
                                         {4, 1, 0, 0}};

bool payload_equals(const std::vector<std::uint8_t>& packet, ByteSpan payload,
                    std::size_t skip_tail) {
  if (packet.size() != payload.size() + natnet::kHeaderSize) {
    return false;
  }
  const std::size_t n = payload.size() - skip_tail;
  return n == 0 || std::memcmp(packet.data() + natnet::kHeaderSize, payload.data(), n) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const ByteSpan packet(data, size);
  (void)natnet::split_message(packet);
  const ByteSpan payload = packet.subspan(size < natnet::kHeaderSize ? size : natnet::kHeaderSize);

  for (const natnet::Version v : kVersions) {
    if (const auto f = natnet::decode_frame_of_data(payload, v); f.ok()) {
      const auto again = natnet::encode_frame_of_data(*f, v);
      check(again.ok());
      // A pre-2.7 float timestamp widened to double and narrowed back may change a NaN payload.
      const bool nan_float_time = !v.at_least(2, 7) && std::isnan(f->timestamp);
      check(nan_float_time || payload_equals(*again, payload, 4));
      const auto back =
          natnet::decode_frame_of_data(ByteSpan(*again).subspan(natnet::kHeaderSize), v);
      check(back.ok() && back->rigid_bodies.size() == f->rigid_bodies.size() &&
            back->labeled_markers.size() == f->labeled_markers.size());
      (void)natnet::system_latency_seconds(*f, 3312787);
    }
    if (const auto m = natnet::decode_modeldef(payload, v); m.ok()) {
      const auto again = natnet::encode_modeldef(*m, v);
      check(again.ok() && payload_equals(*again, payload, 0));
    }
  }

  if (const auto c = natnet::decode_connect(payload); c.ok()) {
    const auto again = natnet::encode_connect(*c);
    check(again.ok());
    const auto back = natnet::decode_connect(ByteSpan(*again).subspan(natnet::kHeaderSize));
    check(back.ok() && back->client_name == c->client_name && back->style == c->style &&
          back->natnet_version == c->natnet_version);
  }
  if (const auto s = natnet::decode_server_info(payload); s.ok()) {
    const auto again = natnet::encode_server_info(*s);
    check(again.ok());
    const auto back = natnet::decode_server_info(ByteSpan(*again).subspan(natnet::kHeaderSize));
    check(back.ok() && back->app_name == s->app_name &&
          back->clock_frequency == s->clock_frequency && back->data_port == s->data_port &&
          back->multicast_address == s->multicast_address);
  }
  if (const auto e = natnet::decode_echo_request(payload); e.ok()) {
    check(payload_equals(natnet::encode_echo_request(*e), payload, 0));
  }
  if (const auto e = natnet::decode_echo_response(payload); e.ok()) {
    check(payload_equals(natnet::encode_echo_response(*e), payload, 0));
  }
  if (const auto s = natnet::decode_string_payload(payload); s.ok()) {
    const auto again = natnet::encode_string_message(natnet::MessageId::request, *s);
    check(again.ok() && payload_equals(*again, payload, 0));
  }
  return 0;
}
