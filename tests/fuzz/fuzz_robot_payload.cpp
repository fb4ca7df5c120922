// libFuzzer target: VelociRoACH payload decoders (both directions) and the unit helpers.
//
// Property: whatever decodes re-encodes, and encoding is a fixed point
// (encode(decode(encode(decode(x)))) == encode(decode(x))).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "roachlab/protocol/robot_payload.hpp"

namespace {

using roachlab::protocol::ByteSpan;
using roachlab::protocol::Errc;
namespace robot = roachlab::protocol::robot;

void check(bool condition) {
  if (!condition) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const ByteSpan input(data, size);

  if (const auto c = robot::decode_command(input); c.ok()) {
    const auto e = robot::encode_command(c->command, c->status);
    if (e.ok()) {
      const auto c2 = robot::decode_command(*e);
      check(c2.ok() && c2->status == c->status && c2->command.index() == c->command.index());
      const auto e2 = robot::encode_command(c2->command, c2->status);
      check(e2.ok() && *e2 == *e);
    } else {
      check(e.code() == Errc::payload_too_large && size > 2 + robot::kMaxDataSize);
    }
  }

  if (const auto r = robot::decode_reply(input); r.ok()) {
    const auto e = robot::encode_reply(r->reply, r->status);
    if (e.ok()) {
      const auto r2 = robot::decode_reply(*e);
      check(r2.ok() && r2->reply.index() == r->reply.index());
      const auto e2 = robot::encode_reply(r2->reply, r2->status);
      check(e2.ok() && *e2 == *e);
    } else {
      check(e.code() == Errc::payload_too_large && size > 2 + robot::kMaxDataSize);
    }
  }

  if (const auto t = robot::decode_telemetry(input); t.ok()) {
    check(robot::encode_telemetry(*t, input[0]) == input.to_vector());
  }

  // Unit helpers on arbitrary doubles (NaN, infinities, huge values): no UB, saturation holds.
  if (size >= 8) {
    double v = 0;
    std::memcpy(&v, data, sizeof v);
    (void)robot::units::rad_to_counts(v);
    (void)robot::units::rev_per_s_to_counts_per_ms(v);
    const auto pwm = robot::units::fraction_to_pwm(v);
    check(pwm >= -robot::units::kPwmClip && pwm <= robot::units::kPwmClip);
  }
  return 0;
}
