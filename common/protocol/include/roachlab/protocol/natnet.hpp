// OptiTrack NatNet messages (Motive's UDP streaming protocol), both directions.
//
// Every UDP payload is one message: uint16 id | uint16 payload byte count | payload (all
// little-endian). split_message() checks the header; the decode_* functions take the payload
// that follows it; the encode_* functions return a complete UDP payload (header included).
// FRAMEOFDATA and MODELDEF layouts depend on the stream version, which the caller must pass
// (from SERVERINFO's NatNet version, or the version requested with "Bitstream,X.Y").
// See docs/protocols.md for the layouts as implemented.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "roachlab/protocol/bytes.hpp"
#include "roachlab/protocol/result.hpp"

namespace roachlab::protocol::natnet {

enum class MessageId : std::uint16_t {
  connect = 0,
  server_info = 1,
  request = 2,
  response = 3,
  request_modeldef = 4,
  modeldef = 5,
  request_frameofdata = 6,
  frame_of_data = 7,
  message_string = 8,
  disconnect = 9,
  keepalive = 10,
  disconnect_by_timeout = 11,
  echo_request = 12,
  echo_response = 13,
  discovery = 14,
  unrecognized_request = 100,
};

// "CONNECT", "FRAMEOFDATA", ...; nullptr for an id that is not a NatNet message.
const char* message_name(std::uint16_t id) noexcept;
bool is_known_message(std::uint16_t id) noexcept;

inline constexpr std::uint16_t kCommandPort = 1510;
inline constexpr std::uint16_t kDataPort = 1511;
inline constexpr std::array<std::uint8_t, 4> kDefaultMulticastAddress{{239, 255, 42, 99}};
inline constexpr std::size_t kHeaderSize = 4;
inline constexpr std::size_t kMaxPayloadSize = 0xFFFF;
// Names are NUL-terminated in 256-byte buffers in the SDK: at most 255 characters.
inline constexpr std::size_t kMaxNameLength = 255;
inline constexpr std::size_t kSenderNameField = 256;
inline constexpr std::size_t kSenderPayloadSize = 264;       // name[256], version[4], natnet[4]
inline constexpr std::size_t kServerInfoPayloadSize = 279;   // + u64, u16, u8, u8[4] (3.0+)
inline constexpr std::size_t kPingConnectPayloadSize = 271;  // SDK 4.1 "Ping" CONNECT

struct Version {
  std::uint8_t major = 0, minor = 0, build = 0, revision = 0;

  constexpr bool at_least(std::uint8_t maj, std::uint8_t min) const noexcept {
    return major > maj || (major == maj && minor >= min);
  }
  constexpr bool operator==(const Version& o) const noexcept {
    return major == o.major && minor == o.minor && build == o.build && revision == o.revision;
  }
  constexpr bool operator!=(const Version& o) const noexcept { return !(*this == o); }
};

// Stream versions the FRAMEOFDATA / MODELDEF codecs handle: 2.0 <= version <= 4.1
// (build and revision are ignored).
bool is_supported_stream_version(Version version) noexcept;

struct Header {
  std::uint16_t id = 0;
  std::uint16_t payload_size = 0;
};

struct Message {
  std::uint16_t id = 0;
  ByteSpan payload;  // view into the packet passed to split_message
};

// Errors: truncated (fewer than 4 bytes).
Result<Header> decode_header(ByteSpan packet);
// Header + payload view. Errors: truncated (packet shorter than the declared payload),
// trailing_bytes (longer: a UDP payload carries exactly one message).
Result<Message> split_message(ByteSpan packet);
// Header + payload. Errors: payload_too_large above 65535 bytes.
Result<std::vector<std::uint8_t>> encode_message(MessageId id, ByteSpan payload);
// A header-only message (KEEPALIVE, REQUEST_MODELDEF, REQUEST_FRAMEOFDATA, DISCONNECT).
std::vector<std::uint8_t> encode_empty(MessageId id);

// ---- handshake ----------------------------------------------------------------------------------

enum class ConnectStyle : std::uint8_t {
  sender,  // SDK 3: sSender (name[256] "NatNetLib", app version[4], NatNet version[4]) = 264 B
  ping,    // SDK 4.1: "Ping" padded to 270 bytes, requested version at byte 265, + NUL = 271 B
};

// CONNECT (id 0) and DISCOVERY (id 14) payloads.
struct ConnectRequest {
  ConnectStyle style = ConnectStyle::sender;
  std::string client_name = "NatNetLib";
  Version app_version{3, 0, 0, 0};     // sender style only
  Version natnet_version{3, 0, 0, 0};  // requested NatNet version
};
// Errors: truncated (< 264 bytes), unterminated_string (no NUL in the name field).
// 264..268 bytes decode as sender style, 269 or more as ping style.
Result<ConnectRequest> decode_connect(ByteSpan payload);
// Errors: invalid_argument (name too long for its field or containing NUL).
Result<std::vector<std::uint8_t>> encode_connect(const ConnectRequest& request,
                                                 MessageId id = MessageId::connect);

// SERVERINFO (id 1).
struct ServerInfo {
  std::string app_name = "Motive";
  Version app_version{};
  Version natnet_version{};
  // From NatNet 3.0 (present when natnet_version.major >= 3):
  bool has_connection_info = false;
  std::uint64_t clock_frequency = 0;  // high-resolution ticks per second
  std::uint16_t data_port = kDataPort;
  bool multicast = false;
  std::array<std::uint8_t, 4> multicast_address = kDefaultMulticastAddress;
};
// Errors: truncated (< 264 bytes, or < 279 for NatNet 3+), unterminated_string. Bytes after the
// fields this version defines are ignored (later servers may append fields).
Result<ServerInfo> decode_server_info(ByteSpan payload);
// Writes the 3.0+ fields when natnet_version.major >= 3 (279 bytes), else 264 bytes.
Result<std::vector<std::uint8_t>> encode_server_info(const ServerInfo& info);

struct EchoRequest {
  std::uint64_t timestamp = 0;  // client's clock
};
struct EchoResponse {
  std::uint64_t request_timestamp = 0;   // copied from the request
  std::uint64_t received_timestamp = 0;  // server's high-resolution clock
};
// Errors: bad_length (payload not 8 / 16 bytes).
Result<EchoRequest> decode_echo_request(ByteSpan payload);
Result<EchoResponse> decode_echo_response(ByteSpan payload);
std::vector<std::uint8_t> encode_echo_request(const EchoRequest& request);
std::vector<std::uint8_t> encode_echo_response(const EchoResponse& response);

// REQUEST (id 2), MESSAGESTRING (id 8) and string RESPONSEs: a NUL-terminated string.
// Errors: unterminated_string, trailing_bytes.
Result<std::string> decode_string_payload(ByteSpan payload);
// Errors: invalid_argument (NUL inside), payload_too_large.
Result<std::vector<std::uint8_t>> encode_string_message(MessageId id, const std::string& text);

// ---- common data types --------------------------------------------------------------------------

struct Vec3 {
  float x = 0.0F, y = 0.0F, z = 0.0F;
};
struct Quat {
  float x = 0.0F, y = 0.0F, z = 0.0F, w = 1.0F;
};

// ---- MODELDEF (id 5) ----------------------------------------------------------------------------

enum class DatasetType : std::int32_t {
  marker_set = 0,
  rigid_body = 1,
  skeleton = 2,
  force_plate = 3,
  device = 4,
  camera = 5,
  asset = 6,
};

struct MarkerSetDescription {
  std::string name;
  std::vector<std::string> marker_names;
};

struct RigidBodyMarkerDescription {
  Vec3 offset;                    // from 3.0
  std::int32_t active_label = 0;  // from 3.0
  std::string name;               // from 4.0
};

struct RigidBodyDescription {
  std::string name;
  std::int32_t id = 0;
  std::int32_t parent_id = -1;
  Vec3 offset;
  std::vector<RigidBodyMarkerDescription> markers;  // from 3.0
};

struct SkeletonDescription {
  std::string name;
  std::int32_t id = 0;
  std::vector<RigidBodyDescription> rigid_bodies;
};

// A dataset this codec does not decode (force plate, device, camera, asset). Only 4.1 streams
// give datasets a byte size, so only there can they be skipped; their body is kept verbatim.
struct UnparsedDataset {
  std::int32_t type = 0;
  std::vector<std::uint8_t> body;
};

using Dataset =
    std::variant<MarkerSetDescription, RigidBodyDescription, SkeletonDescription, UnparsedDataset>;

struct ModelDef {
  std::vector<Dataset> datasets;  // in packet order

  std::vector<const MarkerSetDescription*> marker_sets() const;
  std::vector<const RigidBodyDescription*> rigid_bodies() const;
  std::vector<const SkeletonDescription*> skeletons() const;
  const RigidBodyDescription* find_rigid_body(std::int32_t id) const;
};

// Errors: unsupported_version, truncated, bad_count / count_too_large, unterminated_string /
// string_too_long, unsupported_dataset (types 3..6 before 4.1), unknown_type (other types before
// 4.1), section_size_mismatch (4.1 dataset size disagrees with its contents), trailing_bytes.
Result<ModelDef> decode_modeldef(ByteSpan payload, Version version);
// Errors: unsupported_version, invalid_argument (bad name, UnparsedDataset before 4.1),
// payload_too_large.
Result<std::vector<std::uint8_t>> encode_modeldef(const ModelDef& model, Version version);

// ---- FRAMEOFDATA (id 7) -------------------------------------------------------------------------

struct MarkerSetData {
  std::string name;
  std::vector<Vec3> markers;
};

struct RigidBodyData {
  std::int32_t id = 0;
  Vec3 position;     // metres
  Quat orientation;  // qx, qy, qz, qw
  // Before 3.0 only (the three vectors have the same length):
  std::vector<Vec3> marker_positions;
  std::vector<std::int32_t> marker_ids;
  std::vector<float> marker_sizes;
  float mean_error = 0.0F;  // metres, from 2.0
  // From 2.6; versions before 2.6 carry no params and decode as 0x01 (tracking valid).
  std::int16_t params = 0x01;

  bool tracking_valid() const noexcept { return (params & 0x01) != 0; }
};

struct SkeletonData {
  std::int32_t id = 0;
  std::vector<RigidBodyData> rigid_bodies;
};

struct LabeledMarker {
  std::uint32_t id = 0;  // high 16 bits model id, low 16 bits marker id
  Vec3 position;
  float size = 0.0F;
  std::int16_t params = 0;  // from 2.6
  float residual = 0.0F;    // from 3.0

  std::uint16_t model_id() const noexcept { return static_cast<std::uint16_t>(id >> 16); }
  std::uint16_t marker_id() const noexcept { return static_cast<std::uint16_t>(id & 0xFFFFU); }
  bool occluded() const noexcept { return (params & 0x01) != 0; }
  bool point_cloud_solved() const noexcept { return (params & 0x02) != 0; }
  bool model_solved() const noexcept { return (params & 0x04) != 0; }
  bool has_model() const noexcept { return (params & 0x08) != 0; }
  bool unlabeled() const noexcept { return (params & 0x10) != 0; }
  bool active() const noexcept { return (params & 0x20) != 0; }
};

// 4.1 assets: rigid bodies (id, pos, quat, error, params) and markers (id, pos, size, params,
// residual).
struct AssetData {
  std::int32_t id = 0;
  std::vector<RigidBodyData> rigid_bodies;
  std::vector<LabeledMarker> markers;
};

// Force plates (from 2.9) and devices (from 2.11): per channel, the analog frames.
struct AnalogData {
  std::int32_t id = 0;
  std::vector<std::vector<float>> channels;
};

struct FrameOfData {
  std::int32_t frame_number = 0;
  std::vector<MarkerSetData> marker_sets;
  std::vector<Vec3> unlabeled_markers;  // legacy "other markers"
  std::vector<RigidBodyData> rigid_bodies;
  std::vector<SkeletonData> skeletons;         // from 2.1
  std::vector<AssetData> assets;               // 4.1
  std::vector<LabeledMarker> labeled_markers;  // from 2.3
  std::vector<AnalogData> force_plates;        // from 2.9
  std::vector<AnalogData> devices;             // from 2.11
  float software_latency = 0.0F;               // before 3.0 only (seconds)
  std::uint32_t timecode = 0;
  std::uint32_t timecode_subframe = 0;
  double timestamp = 0.0;  // seconds (sent as float before 2.7)
  // High-resolution ticks, from 3.0:
  std::uint64_t camera_mid_exposure = 0;
  std::uint64_t camera_data_received = 0;
  std::uint64_t transmit_timestamp = 0;
  // From 4.1:
  std::uint32_t precision_timestamp_seconds = 0;
  std::uint32_t precision_timestamp_fraction = 0;
  std::int16_t params = 0;

  bool recording() const noexcept { return (params & 0x01) != 0; }
  bool tracked_models_changed() const noexcept { return (params & 0x02) != 0; }
};

// Errors: unsupported_version, truncated, bad_count / count_too_large, unterminated_string /
// string_too_long, section_size_mismatch (4.1), trailing_bytes. The payload must end with the
// int32 end-of-data tag.
Result<FrameOfData> decode_frame_of_data(ByteSpan payload, Version version);
// Writes the fields the version carries (fields it does not carry are not written).
// Errors: unsupported_version, invalid_argument (bad names, pre-3.0 rigid-body marker vectors
// of different lengths), payload_too_large.
Result<std::vector<std::uint8_t>> encode_frame_of_data(const FrameOfData& frame, Version version);

// (transmit - camera mid-exposure) / clock frequency, in seconds. nullopt when the clock
// frequency is 0 or the transmit tick precedes mid-exposure (e.g. a pre-3.0 frame).
std::optional<double> system_latency_seconds(const FrameOfData& frame,
                                             std::uint64_t clock_frequency) noexcept;

}  // namespace roachlab::protocol::natnet
