#include "roachlab/protocol/xbee.hpp"

#include <algorithm>
#include <utility>

namespace roachlab::protocol::xbee {
namespace {

constexpr std::size_t kMaxLengthField = 0xFFFF;

void put(std::vector<std::uint8_t>& out, std::uint8_t b, ApiMode mode) {
  if (mode == ApiMode::escaped && needs_escape(b)) {
    out.push_back(kEscapeByte);
    out.push_back(static_cast<std::uint8_t>(b ^ kEscapeXor));
  } else {
    out.push_back(b);
  }
}

Error make_error(Errc code, std::size_t offset, const char* what) {
  return Error{code, offset, what};
}

// Checks the API identifier of frame data; returns Errc::ok when it matches.
Errc check_type(ByteSpan frame_data, FrameType type, std::size_t min_size) {
  if (frame_data.empty()) {
    return Errc::truncated;
  }
  if (frame_data[0] != static_cast<std::uint8_t>(type)) {
    return Errc::wrong_type;
  }
  if (frame_data.size() < min_size) {
    return Errc::truncated;
  }
  return Errc::ok;
}

}  // namespace

std::uint8_t checksum(ByteSpan frame_data) noexcept {
  unsigned sum = 0;
  for (const std::uint8_t b : frame_data) {
    sum += b;
  }
  return static_cast<std::uint8_t>(0xFFU - (sum & 0xFFU));
}

Result<std::vector<std::uint8_t>> encode_frame(ByteSpan frame_data, ApiMode mode) {
  if (frame_data.empty()) {
    return make_error(Errc::bad_length, 0, "empty frame data");
  }
  if (frame_data.size() > kMaxLengthField) {
    return make_error(Errc::payload_too_large, 0, "frame data longer than 65535 bytes");
  }
  std::vector<std::uint8_t> out;
  out.reserve(frame_data.size() + 8);
  out.push_back(kStartByte);
  const auto length = static_cast<std::uint16_t>(frame_data.size());
  put(out, static_cast<std::uint8_t>(length >> 8), mode);
  put(out, static_cast<std::uint8_t>(length & 0xFFU), mode);
  for (const std::uint8_t b : frame_data) {
    put(out, b, mode);
  }
  put(out, checksum(frame_data), mode);
  return out;
}

Result<std::vector<std::uint8_t>> decode_frame(ByteSpan wire, ApiMode mode) {
  if (wire.empty()) {
    return make_error(Errc::truncated, 0, "start byte");
  }
  if (wire[0] != kStartByte) {
    return make_error(Errc::bad_start_byte, 0, "start byte");
  }
  // Unescape everything after the start byte.
  std::vector<std::uint8_t> body;
  body.reserve(wire.size());
  for (std::size_t i = 1; i < wire.size(); ++i) {
    std::uint8_t b = wire[i];
    if (mode == ApiMode::escaped) {
      if (b == kStartByte) {
        return make_error(Errc::truncated, i, "start byte inside frame");
      }
      if (b == kEscapeByte) {
        if (i + 1 >= wire.size()) {
          return make_error(Errc::truncated, i, "escape at end of input");
        }
        b = static_cast<std::uint8_t>(wire[++i] ^ kEscapeXor);
        if (!needs_escape(b)) {
          return make_error(Errc::bad_escape, i, "escaped byte");
        }
      }
    }
    body.push_back(b);
  }
  if (body.size() < 2) {
    return make_error(Errc::truncated, wire.size(), "length");
  }
  const std::size_t length = (static_cast<std::size_t>(body[0]) << 8) | body[1];
  if (length == 0) {
    return make_error(Errc::bad_length, 1, "zero frame length");
  }
  if (body.size() < length + 3) {
    return make_error(Errc::truncated, wire.size(), "frame data");
  }
  if (body.size() > length + 3) {
    return make_error(Errc::trailing_bytes, wire.size(), "bytes after checksum");
  }
  std::vector<std::uint8_t> data(body.begin() + 2, body.begin() + 2 + static_cast<long>(length));
  if (checksum(data) != body.back()) {
    return make_error(Errc::bad_checksum, wire.size() - 1, "checksum");
  }
  return data;
}

// ---- builders / parsers
// --------------------------------------------------------------------------

Result<std::vector<std::uint8_t>> build_tx_request16(const TxRequest16& request) {
  if (request.rf_data.size() > kMaxRfData) {
    return make_error(Errc::payload_too_large, 0, "TX request RF data over 100 bytes");
  }
  std::vector<std::uint8_t> out;
  out.reserve(5 + request.rf_data.size());
  Writer w(out);
  w.u8(static_cast<std::uint8_t>(FrameType::tx_request_16));
  w.u8(request.frame_id);
  w.u16be(request.destination);
  w.u8(request.options);
  w.bytes(request.rf_data);
  return out;
}

Result<std::vector<std::uint8_t>> build_rx_packet16(const RxPacket16& packet) {
  if (packet.rf_data.size() > kMaxRfData) {
    return make_error(Errc::payload_too_large, 0, "RX packet RF data over 100 bytes");
  }
  std::vector<std::uint8_t> out;
  out.reserve(5 + packet.rf_data.size());
  Writer w(out);
  w.u8(static_cast<std::uint8_t>(FrameType::rx_packet_16));
  w.u16be(packet.source);
  w.u8(packet.rssi);
  w.u8(packet.options);
  w.bytes(packet.rf_data);
  return out;
}

std::vector<std::uint8_t> build_tx_status(const TxStatus& status) {
  return {static_cast<std::uint8_t>(FrameType::tx_status), status.frame_id, status.status};
}

Result<std::vector<std::uint8_t>> build_at_command(const AtCommand& command) {
  if (command.parameter.size() > kMaxRfData) {
    return make_error(Errc::payload_too_large, 0, "AT parameter over 100 bytes");
  }
  std::vector<std::uint8_t> out{static_cast<std::uint8_t>(FrameType::at_command), command.frame_id,
                                static_cast<std::uint8_t>(command.command[0]),
                                static_cast<std::uint8_t>(command.command[1])};
  out.insert(out.end(), command.parameter.begin(), command.parameter.end());
  return out;
}

Result<std::vector<std::uint8_t>> build_at_response(const AtResponse& response) {
  if (response.data.size() > kMaxRfData) {
    return make_error(Errc::payload_too_large, 0, "AT response data over 100 bytes");
  }
  std::vector<std::uint8_t> out{static_cast<std::uint8_t>(FrameType::at_response),
                                response.frame_id, static_cast<std::uint8_t>(response.command[0]),
                                static_cast<std::uint8_t>(response.command[1]), response.status};
  out.insert(out.end(), response.data.begin(), response.data.end());
  return out;
}

Result<TxRequest16> parse_tx_request16(ByteSpan frame_data) {
  if (const Errc e = check_type(frame_data, FrameType::tx_request_16, 5); e != Errc::ok) {
    return make_error(e, 0, "TX request 16-bit");
  }
  Reader r(frame_data.subspan(1));
  TxRequest16 out;
  out.frame_id = r.u8("frame id");
  out.destination = r.u16be("destination");
  out.options = r.u8("options");
  out.rf_data = r.bytes(r.remaining(), "RF data").to_vector();
  return out;
}

Result<RxPacket16> parse_rx_packet16(ByteSpan frame_data) {
  if (const Errc e = check_type(frame_data, FrameType::rx_packet_16, 5); e != Errc::ok) {
    return make_error(e, 0, "RX packet 16-bit");
  }
  Reader r(frame_data.subspan(1));
  RxPacket16 out;
  out.source = r.u16be("source");
  out.rssi = r.u8("RSSI");
  out.options = r.u8("options");
  out.rf_data = r.bytes(r.remaining(), "RF data").to_vector();
  return out;
}

Result<TxStatus> parse_tx_status(ByteSpan frame_data) {
  if (const Errc e = check_type(frame_data, FrameType::tx_status, 3); e != Errc::ok) {
    return make_error(e, 0, "TX status");
  }
  if (frame_data.size() != 3) {
    return make_error(Errc::bad_length, 3, "TX status is 3 bytes");
  }
  return TxStatus{frame_data[1], frame_data[2]};
}

Result<AtCommand> parse_at_command(ByteSpan frame_data) {
  if (const Errc e = check_type(frame_data, FrameType::at_command, 4); e != Errc::ok) {
    return make_error(e, 0, "AT command");
  }
  AtCommand out;
  out.frame_id = frame_data[1];
  out.command = {{static_cast<char>(frame_data[2]), static_cast<char>(frame_data[3])}};
  out.parameter = frame_data.subspan(4).to_vector();
  return out;
}

Result<AtResponse> parse_at_response(ByteSpan frame_data) {
  if (const Errc e = check_type(frame_data, FrameType::at_response, 5); e != Errc::ok) {
    return make_error(e, 0, "AT response");
  }
  AtResponse out;
  out.frame_id = frame_data[1];
  out.command = {{static_cast<char>(frame_data[2]), static_cast<char>(frame_data[3])}};
  out.status = frame_data[4];
  out.data = frame_data.subspan(5).to_vector();
  return out;
}

Result<std::vector<std::uint8_t>> encode_tx_request16(const TxRequest16& request, ApiMode mode) {
  auto data = build_tx_request16(request);
  if (!data) {
    return data.error();
  }
  return encode_frame(*data, mode);
}

Result<std::vector<std::uint8_t>> encode_rx_packet16(const RxPacket16& packet, ApiMode mode) {
  auto data = build_rx_packet16(packet);
  if (!data) {
    return data.error();
  }
  return encode_frame(*data, mode);
}

// ---- Deframer
// ------------------------------------------------------------------------------------

Deframer::Deframer(DeframerSettings config) : config_(config) {
  config_.max_frame_length = std::clamp<std::size_t>(config_.max_frame_length, 1, kMaxLengthField);
  data_.reserve(config_.max_frame_length);
}

void Deframer::reset() {
  stats_ = {};
  state_ = State::wait_start;
  escape_pending_ = false;
  data_.clear();
  raw_.clear();
  replay_.clear();
  replay_pos_ = 0;
}

std::size_t Deframer::feed(ByteSpan chunk, std::vector<Frame>& out) {
  std::size_t delivered = 0;
  for (const std::uint8_t b : chunk) {
    process(b, out, delivered);
    run(out, delivered);
  }
  return delivered;
}

std::vector<Frame> Deframer::feed(ByteSpan chunk) {
  std::vector<Frame> out;
  feed(chunk, out);
  return out;
}

std::size_t Deframer::abandon_partial(std::vector<Frame>& out) {
  std::size_t delivered = 0;
  if (state_ != State::wait_start) {
    ++stats_.truncated_frames;
    reject();
    run(out, delivered);
  }
  return delivered;
}

void Deframer::run(std::vector<Frame>& out, std::size_t& delivered) {
  while (replay_pos_ < replay_.size()) {
    const std::uint8_t b = replay_[replay_pos_++];
    process(b, out, delivered);
  }
  replay_.clear();
  replay_pos_ = 0;
}

void Deframer::begin_frame() {
  state_ = State::length_hi;
  escape_pending_ = false;
  declared_length_ = 0;
  sum_ = 0;
  data_.clear();
  raw_.clear();
  if (config_.mode == ApiMode::unescaped) {
    raw_.push_back(kStartByte);
  }
}

void Deframer::reject() {
  state_ = State::wait_start;
  escape_pending_ = false;
  data_.clear();
  if (config_.mode == ApiMode::unescaped && raw_.size() > 1) {
    const auto next = std::find(raw_.begin() + 1, raw_.end(), kStartByte);
    if (next != raw_.end()) {
      std::vector<std::uint8_t> again(next, raw_.end());
      again.insert(again.end(), replay_.begin() + static_cast<long>(replay_pos_), replay_.end());
      replay_ = std::move(again);
      replay_pos_ = 0;
    }
  }
  raw_.clear();
}

void Deframer::process(std::uint8_t raw, std::vector<Frame>& out, std::size_t& delivered) {
  if (state_ == State::wait_start) {
    if (raw == kStartByte) {
      begin_frame();
    } else {
      ++stats_.bytes_discarded;
    }
    return;
  }

  std::uint8_t v = raw;
  if (config_.mode == ApiMode::escaped) {
    if (raw == kStartByte) {
      // A start byte is never escaped, so the current frame was cut short.
      if (escape_pending_) {
        ++stats_.escape_errors;
      } else {
        ++stats_.truncated_frames;
      }
      begin_frame();
      return;
    }
    if (escape_pending_) {
      escape_pending_ = false;
      v = static_cast<std::uint8_t>(raw ^ kEscapeXor);
      if (!needs_escape(v)) {
        ++stats_.escape_errors;
        reject();
        return;
      }
    } else if (raw == kEscapeByte) {
      escape_pending_ = true;
      return;
    }
  } else {
    raw_.push_back(raw);
  }

  switch (state_) {
    case State::length_hi:
      declared_length_ = static_cast<std::size_t>(v) << 8;
      state_ = State::length_lo;
      break;
    case State::length_lo:
      declared_length_ |= v;
      if (declared_length_ == 0) {
        ++stats_.zero_length;
        reject();
      } else if (declared_length_ > config_.max_frame_length) {
        ++stats_.oversize_length;
        reject();
      } else {
        state_ = State::data;
      }
      break;
    case State::data:
      data_.push_back(v);
      sum_ += v;
      if (data_.size() == declared_length_) {
        state_ = State::checksum;
      }
      break;
    case State::checksum:
      if (((sum_ + v) & 0xFFU) == 0xFFU) {
        ++stats_.frames_ok;
        out.push_back(Frame{data_});
        ++delivered;
        data_.clear();
        raw_.clear();
        state_ = State::wait_start;
      } else {
        const bool start_inside = config_.mode == ApiMode::unescaped && raw_.size() > 1 &&
                                  std::find(raw_.begin() + 1, raw_.end(), kStartByte) != raw_.end();
        if (start_inside) {
          ++stats_.truncated_frames;
        } else {
          ++stats_.checksum_errors;
        }
        reject();
      }
      break;
    case State::wait_start:
      break;
  }
}

}  // namespace roachlab::protocol::xbee
