#include "roachlab/radio/robot_link.hpp"

#include <algorithm>
#include <vector>

namespace roachlab::radio {

RobotLink::RobotLink(io::ByteStream& stream, LinkSettings config)
    : stream_(stream), config_(config), deframer_(xbee::DeframerSettings{config.api_mode, 256}) {}

void RobotLink::write_command(const robot::Command& command) {
  auto payload = robot::encode_command(command);
  if (!payload.ok())
    return;  // only possible for out-of-range data we built ourselves
  xbee::TxRequest16 tx;
  tx.frame_id = 0;  // no TX status: the reply itself is the acknowledgement
  tx.destination = config_.robot_address;
  tx.rf_data = std::move(payload.value());
  auto wire = xbee::encode_tx_request16(tx, config_.api_mode);
  if (!wire.ok())
    return;
  stream_.write_all(wire->data(), wire->size());
  last_write_ = std::chrono::steady_clock::now();
  ++stats_.commands_sent;
}

std::optional<Reply> RobotLink::reply_of(const xbee::Frame& frame) {
  if (frame.type() != static_cast<std::uint8_t>(xbee::FrameType::rx_packet_16)) {
    ++stats_.other_frames;
    return std::nullopt;
  }
  auto rx = xbee::parse_rx_packet16(frame.data);
  if (!rx.ok()) {
    ++stats_.undecodable;
    return std::nullopt;
  }
  if (rx->source != config_.robot_address) {
    ++stats_.unexpected_source;
    return std::nullopt;
  }
  auto decoded = robot::decode_reply(rx->rf_data);
  if (!decoded.ok()) {
    ++stats_.undecodable;
    return std::nullopt;
  }
  Reply reply;
  reply.payload = std::move(decoded.value());
  reply.rssi_dbm = rx->rssi_dbm();
  return reply;
}

void RobotLink::drain_stale_replies() {
  std::uint8_t buf[512];
  std::vector<xbee::Frame> frames;
  while (const std::size_t n = stream_.read_some(buf, sizeof(buf), std::chrono::milliseconds(0))) {
    frames.clear();
    deframer_.feed(protocol::ByteSpan(buf, n), frames);
    for (const auto& frame : frames) {
      if (reply_of(frame))
        ++stats_.stale_replies;
    }
  }
}

std::optional<Reply> RobotLink::exchange(const robot::Command& command,
                                         std::optional<robot::CommandCode> expect) {
  if (expect)
    drain_stale_replies();
  write_command(command);
  if (!expect)
    return std::nullopt;
  const auto sent = last_write_;
  const auto deadline = sent + config_.reply_timeout;
  std::uint8_t buf[512];
  std::vector<xbee::Frame> frames;
  while (true) {
    const auto now = std::chrono::steady_clock::now();
    if (now >= deadline)
      break;
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now);
    const std::size_t n =
        stream_.read_some(buf, sizeof(buf), std::max(wait, std::chrono::milliseconds(1)));
    if (n == 0)
      continue;
    frames.clear();
    deframer_.feed(protocol::ByteSpan(buf, n), frames);
    // Every frame of the read is accounted for; of several replies of the expected type the
    // newest (the last) answers this command and the earlier ones are stale.
    std::optional<Reply> match;
    for (const auto& frame : frames) {
      auto decoded = reply_of(frame);
      if (!decoded)
        continue;
      if (robot::reply_code(decoded->payload.reply) != *expect) {
        ++stats_.unexpected_type;
        continue;
      }
      if (match)
        ++stats_.stale_replies;
      match = std::move(decoded);
    }
    if (match) {
      match->received = std::chrono::steady_clock::now();
      match->rtt_ms = std::chrono::duration<double, std::milli>(match->received - sent).count();
      record_rtt(match->rtt_ms);
      ++stats_.replies_ok;
      return match;
    }
  }
  // The line went quiet mid-frame: give up on the partial frame so the next reply starts clean.
  // Bytes after a false start may still hold whole frames: too late for this exchange, counted.
  frames.clear();
  deframer_.abandon_partial(frames);
  for (const auto& frame : frames) {
    if (reply_of(frame))
      ++stats_.stale_replies;
  }
  ++stats_.reply_timeouts;
  return std::nullopt;
}

std::optional<std::string> RobotLink::who_am_i() {
  auto r = exchange(robot::WhoAmI{}, robot::CommandCode::who_am_i);
  if (!r)
    return std::nullopt;
  return std::get<robot::WhoAmIReply>(r->payload.reply).version;
}

bool RobotLink::set_pid_gains() {
  robot::SetPidGains g{config_.gains, config_.gains};
  auto r = exchange(g, robot::CommandCode::set_pid_gains);
  if (!r)
    return false;
  const auto& echo = std::get<robot::PidGainsReply>(r->payload.reply);
  return echo.left == g.left && echo.right == g.right;
}

std::optional<robot::ZeroPosReply> RobotLink::zero_position() {
  auto r = exchange(robot::ZeroPos{}, robot::CommandCode::zero_pos);
  if (!r)
    return std::nullopt;
  return std::get<robot::ZeroPosReply>(r->payload.reply);
}

void RobotLink::start_motors() {
  exchange(robot::PidStartMotors{}, std::nullopt);
}
void RobotLink::stop_motors() {
  exchange(robot::PidStopMotors{}, std::nullopt);
}

std::optional<Reply> RobotLink::set_velocity(std::int16_t left, std::int16_t right) {
  return exchange(robot::SetVelGetImu{left, right}, robot::CommandCode::telemetry);
}

std::optional<Reply> RobotLink::set_thrust(std::int16_t left, std::int16_t right) {
  return exchange(robot::SetThrustGetImu{left, right}, robot::CommandCode::telemetry);
}

void RobotLink::record_rtt(double ms) {
  rtts_.push_back(ms);
  if (rtts_.size() > 200)
    rtts_.pop_front();
  stats_.rtt_last_ms = ms;
  std::vector<double> sorted(rtts_.begin(), rtts_.end());
  std::sort(sorted.begin(), sorted.end());
  stats_.rtt_p50_ms = sorted[sorted.size() / 2];
  stats_.rtt_p99_ms = sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)];
}

LinkStats RobotLink::stats() const {
  LinkStats s = stats_;
  const auto& d = deframer_.stats();
  s.frames_ok = d.frames_ok;
  s.checksum_errors = d.checksum_errors;
  s.truncated_frames = d.truncated_frames;
  s.oversize_length = d.oversize_length + d.zero_length;
  s.escape_errors = d.escape_errors;
  s.bytes_discarded = d.bytes_discarded;
  return s;
}

}  // namespace roachlab::radio
