// XBee 802.15.4 API frames (the host side of the VelociRoACH radio link).
//
// Wire format: 0x7E | length (uint16 BE, number of frame-data bytes) | frame data | checksum,
// checksum = 0xFF - (sum of frame-data bytes & 0xFF). "Frame data" starts with the API
// identifier (frame type). API mode 1 sends everything verbatim; API mode 2 escapes 0x7E, 0x7D,
// 0x11 and 0x13 in the length, frame data and checksum as 0x7D, byte ^ 0x20 (never the start
// byte). See docs/protocols.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "roachlab/protocol/bytes.hpp"
#include "roachlab/protocol/result.hpp"

namespace roachlab::protocol::xbee {

inline constexpr std::uint8_t kStartByte = 0x7E;
inline constexpr std::uint8_t kEscapeByte = 0x7D;
inline constexpr std::uint8_t kXon = 0x11;
inline constexpr std::uint8_t kXoff = 0x13;
inline constexpr std::uint8_t kEscapeXor = 0x20;
// Largest RF-data payload an XBee 802.15.4 module carries in one frame.
inline constexpr std::size_t kMaxRfData = 100;
// Default largest declared frame-data length the Deframer accepts.
inline constexpr std::size_t kDefaultMaxFrameLength = 256;
// The robot's default 16-bit address and the broadcast address.
inline constexpr std::uint16_t kRobotAddress = 0x0001;
inline constexpr std::uint16_t kBroadcastAddress = 0xFFFF;

enum class ApiMode : std::uint8_t { unescaped = 1, escaped = 2 };

// API identifiers (first frame-data byte).
enum class FrameType : std::uint8_t {
  tx_request_16 = 0x01,
  at_command = 0x08,
  rx_packet_16 = 0x81,
  at_response = 0x88,
  tx_status = 0x89,
};

// Checksum over frame data (API identifier onwards, unescaped).
std::uint8_t checksum(ByteSpan frame_data) noexcept;
// True for the bytes API mode 2 escapes (0x7E, 0x7D, 0x11, 0x13).
constexpr bool needs_escape(std::uint8_t b) noexcept {
  return b == kStartByte || b == kEscapeByte || b == kXon || b == kXoff;
}

// Wraps frame data in start byte, length and checksum (escaping in mode 2).
// Errors: bad_length for empty frame data, payload_too_large above 65535 bytes.
Result<std::vector<std::uint8_t>> encode_frame(ByteSpan frame_data,
                                               ApiMode mode = ApiMode::unescaped);

// Decodes exactly one complete frame occupying the whole input; returns its frame data.
// Errors: truncated, bad_start_byte, bad_length (zero length), bad_escape, bad_checksum,
// trailing_bytes.
Result<std::vector<std::uint8_t>> decode_frame(ByteSpan wire, ApiMode mode = ApiMode::unescaped);

// ---- frame data of the supported API frames ----------------------------------------------------

// Host -> XBee: transmit RF data to a 16-bit address (type 0x01).
struct TxRequest16 {
  std::uint8_t frame_id = 0;  // 0: the module sends no TX status
  std::uint16_t destination = kRobotAddress;
  std::uint8_t options = 0;  // 0x01 disable ACK, 0x04 PAN broadcast
  std::vector<std::uint8_t> rf_data;
};

// XBee -> host: RF data received from a 16-bit address (type 0x81).
struct RxPacket16 {
  std::uint16_t source = 0;
  std::uint8_t rssi = 0;     // received signal strength as -dBm (40 means -40 dBm)
  std::uint8_t options = 0;  // 0x02 address broadcast, 0x04 PAN broadcast
  std::vector<std::uint8_t> rf_data;

  int rssi_dbm() const noexcept { return -static_cast<int>(rssi); }
  bool address_broadcast() const noexcept { return (options & 0x02U) != 0; }
  bool pan_broadcast() const noexcept { return (options & 0x04U) != 0; }
};

enum class TxStatusCode : std::uint8_t { success = 0, no_ack = 1, cca_failure = 2, purged = 3 };

// XBee -> host: result of a TX request with a non-zero frame id (type 0x89).
struct TxStatus {
  std::uint8_t frame_id = 0;
  std::uint8_t status = 0;  // see TxStatusCode; other values are passed through

  bool success() const noexcept {
    return status == static_cast<std::uint8_t>(TxStatusCode::success);
  }
};

// Host -> XBee: AT command (type 0x08), e.g. {'C','H'} with parameter {0x0F}.
struct AtCommand {
  std::uint8_t frame_id = 1;
  std::array<char, 2> command{{'M', 'Y'}};
  std::vector<std::uint8_t> parameter;  // empty: query the register
};

// XBee -> host: AT command response (type 0x88). status 0 OK, 1 ERROR, 2 invalid command,
// 3 invalid parameter.
struct AtResponse {
  std::uint8_t frame_id = 0;
  std::array<char, 2> command{{'M', 'Y'}};
  std::uint8_t status = 0;
  std::vector<std::uint8_t> data;
};

// Builders produce frame data (wrap it with encode_frame or use the encode_* shortcuts).
// TX / RX builders fail with payload_too_large when rf_data exceeds kMaxRfData.
Result<std::vector<std::uint8_t>> build_tx_request16(const TxRequest16& request);
Result<std::vector<std::uint8_t>> build_rx_packet16(const RxPacket16& packet);
std::vector<std::uint8_t> build_tx_status(const TxStatus& status);
Result<std::vector<std::uint8_t>> build_at_command(const AtCommand& command);
Result<std::vector<std::uint8_t>> build_at_response(const AtResponse& response);

// Parsers take frame data (as delivered by Deframer / decode_frame). Errors: truncated when the
// fixed part is incomplete, wrong_type when the API identifier is another frame type,
// bad_length for a TX status with extra bytes. RF data may be any length that fits the frame.
Result<TxRequest16> parse_tx_request16(ByteSpan frame_data);
Result<RxPacket16> parse_rx_packet16(ByteSpan frame_data);
Result<TxStatus> parse_tx_status(ByteSpan frame_data);
Result<AtCommand> parse_at_command(ByteSpan frame_data);
Result<AtResponse> parse_at_response(ByteSpan frame_data);

// Builder + encode_frame in one step.
Result<std::vector<std::uint8_t>> encode_tx_request16(const TxRequest16& request,
                                                      ApiMode mode = ApiMode::unescaped);
Result<std::vector<std::uint8_t>> encode_rx_packet16(const RxPacket16& packet,
                                                     ApiMode mode = ApiMode::unescaped);

// ---- streaming deframer
// --------------------------------------------------------------------------

struct DeframerSettings {
  ApiMode mode = ApiMode::unescaped;
  // Largest declared frame-data length accepted (clamped to 1 .. 65535).
  std::size_t max_frame_length = kDefaultMaxFrameLength;
};

// Every rejected frame increments exactly one of checksum_errors, truncated_frames,
// oversize_length, zero_length or escape_errors.
struct DeframerStats {
  std::uint64_t frames_ok = 0;
  std::uint64_t checksum_errors = 0;   // complete frame whose checksum does not match
  std::uint64_t truncated_frames = 0;  // a start byte arrived before the declared length ended
  std::uint64_t oversize_length = 0;   // declared length > max_frame_length
  std::uint64_t zero_length = 0;       // declared length 0 (no API identifier)
  std::uint64_t escape_errors = 0;     // mode 2: 0x7D followed by a byte that is not an escape
  std::uint64_t bytes_discarded = 0;   // bytes skipped while hunting for a start byte
};

struct Frame {
  std::vector<std::uint8_t> data;  // frame data, unescaped: API identifier first

  std::uint8_t type() const noexcept { return data.empty() ? 0 : data.front(); }
};

// Splits a serial byte stream into frames. Feed it chunks of any size (down to one byte); it
// resynchronises on the start byte after noise or a damaged frame, never reads outside the
// chunk it is given and holds at most about 2 * max_frame_length + 8 bytes.
//
// Mode 1 (no escaping) cannot tell a 0x7E data byte from a start byte, so it trusts the
// declared length; when such a frame then fails its checksum and contains a 0x7E, the frame is
// counted as truncated and the bytes from that 0x7E on are scanned again, so a frame that
// followed a cut-short frame is still delivered. Mode 2 treats any raw 0x7E as a start byte.
class Deframer {
 public:
  explicit Deframer(DeframerSettings config = {});

  // Consumes the whole chunk; appends each complete valid frame to out and returns how many it
  // appended.
  std::size_t feed(ByteSpan chunk, std::vector<Frame>& out);
  std::vector<Frame> feed(ByteSpan chunk);

  // Gives up on a partial frame (call it when the line has been idle, e.g. after a read
  // timeout): the partial frame counts as truncated and, in mode 1, its bytes after the start
  // byte are rescanned. Returns how many frames that rescan delivered.
  std::size_t abandon_partial(std::vector<Frame>& out);

  // True while a frame has been started but not completed.
  bool in_frame() const noexcept { return state_ != State::wait_start; }
  const DeframerStats& stats() const noexcept { return stats_; }
  const DeframerSettings& config() const noexcept { return config_; }
  // Drops any partial frame and zeroes the counters.
  void reset();

 private:
  enum class State : std::uint8_t { wait_start, length_hi, length_lo, data, checksum };

  void process(std::uint8_t raw, std::vector<Frame>& out, std::size_t& delivered);
  void begin_frame();
  // Ends the current frame without delivering it; in mode 1 queues the raw bytes that follow the
  // first 0x7E after the start byte for another pass.
  void reject();
  void run(std::vector<Frame>& out, std::size_t& delivered);

  DeframerSettings config_;
  DeframerStats stats_;
  State state_ = State::wait_start;
  bool escape_pending_ = false;
  std::size_t declared_length_ = 0;
  unsigned sum_ = 0;
  std::vector<std::uint8_t> data_;    // unescaped frame data of the current frame
  std::vector<std::uint8_t> raw_;     // raw bytes of the current frame, start byte first
  std::vector<std::uint8_t> replay_;  // bytes waiting to be processed again
  std::size_t replay_pos_ = 0;
};

}  // namespace roachlab::protocol::xbee
