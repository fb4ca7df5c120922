#include "roachlab/twin/robot_radio_emulator.hpp"

#include <algorithm>
#include <type_traits>
#include <variant>

namespace roachlab::twin {

RobotRadioEmulator::RobotRadioEmulator(RobotBackend& backend, RadioEmulatorSettings config)
    : backend_(backend),
      config_(config),
      deframer_(xbee::DeframerSettings{config.api_mode, 256}),
      rng_(config.seed) {}

void RobotRadioEmulator::receive(const std::uint8_t* data, std::size_t size,
                                 Clock::time_point now) {
  std::vector<xbee::Frame> frames;
  deframer_.feed(protocol::ByteSpan(data, size), frames);
  for (const auto& frame : frames) {
    ++stats_.frames_in;
    if (frame.type() != static_cast<std::uint8_t>(xbee::FrameType::tx_request_16)) {
      ++stats_.ignored_frames;
      continue;
    }
    auto tx = xbee::parse_tx_request16(frame.data);
    if (!tx.ok() || tx->destination != config_.robot_address) {
      ++stats_.ignored_frames;
      continue;
    }
    auto command = robot::decode_command(tx->rf_data);
    if (!command.ok()) {
      ++stats_.ignored_frames;  // a real robot ignores what it cannot parse
      continue;
    }
    handle(command.value(), now);
  }
}

void RobotRadioEmulator::handle(const robot::DecodedCommand& decoded, Clock::time_point now) {
  ++stats_.commands;
  std::visit(
      [&](const auto& c) {
        using T = std::decay_t<decltype(c)>;
        if constexpr (std::is_same_v<T, robot::Echo>) {
          reply(robot::EchoReply{c.data}, now);
        } else if constexpr (std::is_same_v<T, robot::WhoAmI>) {
          reply(robot::WhoAmIReply{config_.firmware_version}, now);
        } else if constexpr (std::is_same_v<T, robot::SetPidGains>) {
          backend_.set_pid_gains(c.left, c.right);
          reply(robot::PidGainsReply{c.left, c.right}, now);
        } else if constexpr (std::is_same_v<T, robot::ZeroPos>) {
          reply(backend_.zero_position(), now);
        } else if constexpr (std::is_same_v<T, robot::PidStartMotors>) {
          backend_.start_motors();
        } else if constexpr (std::is_same_v<T, robot::PidStopMotors>) {
          backend_.stop_motors();
        } else if constexpr (std::is_same_v<T, robot::SetVelGetImu>) {
          ++stats_.velocity_commands;
          backend_.set_velocity(c.left, c.right);
          reply(backend_.telemetry(), now);
        } else if constexpr (std::is_same_v<T, robot::SetThrustGetImu>) {
          backend_.set_thrust(c.left, c.right);
          reply(backend_.telemetry(), now);
        } else if constexpr (std::is_same_v<T, robot::GetAmsPos>) {
          const auto t = backend_.telemetry();
          reply(robot::AmsPosReply{t.pos_l, t.pos_r}, now);
        } else {
          // Other commands (profiles, phase, timed runs, open-loop thrust by channel) are
          // accepted without effect by this emulator; they are not used by roachlab's host.
        }
      },
      decoded.command);
}

void RobotRadioEmulator::reply(const robot::Reply& r, Clock::time_point now) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  if (unit(rng_) < config_.loss_rate) {
    ++stats_.replies_dropped;
    return;
  }
  auto payload = robot::encode_reply(r);
  if (!payload.ok())
    return;
  xbee::RxPacket16 rx;
  rx.source = config_.robot_address;
  rx.rssi = config_.rssi;
  rx.rf_data = std::move(payload.value());
  auto wire = xbee::encode_rx_packet16(rx, config_.api_mode);
  if (!wire.ok())
    return;
  std::vector<std::uint8_t> bytes = std::move(wire.value());
  // A damaged frame with a 0x7E inside is, in API mode 1, indistinguishable from one cut short
  // by a new frame: the host would count it as truncated and rescan from there. So that the
  // host's checksum-error count matches the injected count exactly, only replies without an
  // inner 0x7E are damaged (the effective rate is ~15% below corrupt_rate for telemetry).
  const bool inner_delimiter =
      std::find(bytes.begin() + 1, bytes.end(), std::uint8_t{0x7E}) != bytes.end();
  if (unit(rng_) < config_.corrupt_rate && !inner_delimiter) {
    // Damage the checksum byte (the last one; in API mode 2 an escaped checksum is two bytes and
    // the last is the escaped value). The result must not itself be a frame delimiter, so the
    // host sees exactly one checksum error per corrupted reply.
    std::uint8_t& last = bytes.back();
    std::uint8_t damaged = static_cast<std::uint8_t>(last ^ 0x01);
    if (xbee::needs_escape(damaged))
      damaged = static_cast<std::uint8_t>(last ^ 0x02);
    if (xbee::needs_escape(damaged))
      damaged = static_cast<std::uint8_t>(last ^ 0x04);
    last = damaged;
    ++stats_.replies_corrupted;
  }
  const double jitter = config_.jitter_ms * (2.0 * unit(rng_) - 1.0);
  const double delay_ms = std::max(0.0, config_.latency_ms + jitter);
  Pending p{now + std::chrono::microseconds(static_cast<long>(delay_ms * 1000.0)),
            std::move(bytes)};
  // Keep delivery order = due order (a radio delivers frames in order).
  if (!pending_.empty() && p.due < pending_.back().due)
    p.due = pending_.back().due;
  pending_.push_back(std::move(p));
  ++stats_.replies_sent;
}

std::vector<std::uint8_t> RobotRadioEmulator::take_due(Clock::time_point now) {
  std::vector<std::uint8_t> out;
  while (!pending_.empty() && pending_.front().due <= now) {
    out.insert(out.end(), pending_.front().bytes.begin(), pending_.front().bytes.end());
    pending_.pop_front();
  }
  return out;
}

RobotRadioEmulator::Clock::time_point RobotRadioEmulator::next_due() const {
  return pending_.empty() ? Clock::time_point::max() : pending_.front().due;
}

}  // namespace roachlab::twin
