#include "roachlab/protocol/natnet.hpp"

#include <utility>

namespace roachlab::protocol::natnet {
namespace {

constexpr std::size_t kVec3Size = 12;
constexpr std::size_t kQuatSize = 16;

bool valid_name(const std::string& s) noexcept {
  return s.size() <= kMaxNameLength && s.find('\0') == std::string::npos;
}

Vec3 read_vec3(Reader& r, const char* what) {
  Vec3 v;
  v.x = r.f32le(what);
  v.y = r.f32le(what);
  v.z = r.f32le(what);
  return v;
}

Quat read_quat(Reader& r, const char* what) {
  Quat q;
  q.x = r.f32le(what);
  q.y = r.f32le(what);
  q.z = r.f32le(what);
  q.w = r.f32le(what);
  return q;
}

void write_vec3(Writer& w, const Vec3& v) {
  w.f32le(v.x);
  w.f32le(v.y);
  w.f32le(v.z);
}

void write_quat(Writer& w, const Quat& q) {
  w.f32le(q.x);
  w.f32le(q.y);
  w.f32le(q.z);
  w.f32le(q.w);
}

Version read_version(Reader& r, const char* what) {
  Version v;
  v.major = r.u8(what);
  v.minor = r.u8(what);
  v.build = r.u8(what);
  v.revision = r.u8(what);
  return v;
}

void write_version(Writer& w, const Version& v) {
  w.u8(v.major);
  w.u8(v.minor);
  w.u8(v.build);
  w.u8(v.revision);
}

// Writes s NUL-terminated into a fixed field of `field` bytes (zero padded).
void write_fixed_string(Writer& w, const std::string& s, std::size_t field) {
  w.bytes(ByteSpan(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
  w.zeros(field - s.size());
}

// Reads a NUL-terminated string from a fixed field; the field is always consumed whole.
std::string read_fixed_string(Reader& r, std::size_t field, const char* what) {
  const std::size_t at = r.offset();
  const ByteSpan bytes = r.bytes(field, what);
  if (!r.ok()) {
    return {};
  }
  Reader fr(bytes);
  std::string s = fr.cstring(field - 1, what);
  if (!fr.ok()) {
    r.fail_at(Errc::unterminated_string, at, what);
    return {};
  }
  return s;
}

void propagate(Reader& outer, const Reader& inner, std::size_t base) noexcept {
  if (!inner.ok()) {
    outer.fail_at(inner.error().code, base + inner.error().offset, inner.error().context);
  }
}

bool has_sizes(Version v) noexcept {
  return v.at_least(4, 1);
}

// Reads a section header (count, and from 4.1 its byte size) and calls items(reader, count)
// with a reader bounded to the section in 4.1.
template <typename F>
void read_section(Reader& r, Version v, std::size_t min_item, const char* what, F&& items) {
  if (!r.ok()) {
    return;
  }
  if (!has_sizes(v)) {
    const std::size_t n = r.count(min_item, what);
    if (r.ok()) {
      items(r, n);
    }
    return;
  }
  const std::size_t at = r.offset();
  const std::int32_t n = r.i32le(what);
  const std::int32_t size = r.i32le("section byte size");
  if (!r.ok()) {
    return;
  }
  if (n < 0) {
    r.fail_at(Errc::bad_count, at, what);
    return;
  }
  if (size < 0) {
    r.fail_at(Errc::section_size_mismatch, at + 4, what);
    return;
  }
  const std::size_t base = r.offset();
  const ByteSpan body = r.bytes(static_cast<std::size_t>(size), what);
  if (!r.ok()) {
    return;
  }
  const std::size_t per = min_item == 0 ? 1 : min_item;
  if (static_cast<std::size_t>(n) > body.size() / per) {
    r.fail_at(Errc::count_too_large, at, what);
    return;
  }
  Reader sr(body);
  items(sr, static_cast<std::size_t>(n));
  propagate(r, sr, base);
  if (r.ok() && !sr.at_end()) {
    r.fail_at(Errc::section_size_mismatch, base + sr.offset(), what);
  }
}

struct SectionMark {
  std::size_t size_pos = 0;
  bool sized = false;
};

SectionMark begin_section(Writer& w, Version v, std::size_t count) {
  w.i32le(static_cast<std::int32_t>(count));
  SectionMark m;
  if (has_sizes(v)) {
    m.sized = true;
    m.size_pos = w.size();
    w.i32le(0);
  }
  return m;
}

void end_section(Writer& w, const SectionMark& m) {
  if (m.sized) {
    w.patch_u32le(m.size_pos, static_cast<std::uint32_t>(w.size() - m.size_pos - 4));
  }
}

Error version_error() {
  return Error{Errc::unsupported_version, 0, "stream version"};
}

Result<std::vector<std::uint8_t>> finish_packet(std::vector<std::uint8_t>&& out) {
  const std::size_t payload = out.size() - kHeaderSize;
  if (payload > kMaxPayloadSize) {
    return Error{Errc::payload_too_large, 0, "payload over 65535 bytes"};
  }
  Writer(out).patch_u16le(2, static_cast<std::uint16_t>(payload));
  return std::move(out);
}

std::vector<std::uint8_t> start_packet(MessageId id, std::size_t reserve) {
  std::vector<std::uint8_t> out;
  out.reserve(reserve + kHeaderSize);
  Writer w(out);
  w.u16le(static_cast<std::uint16_t>(id));
  w.u16le(0);
  return out;
}

// ---- FRAMEOFDATA elements ----------------------------------------------------------------------

std::size_t rigid_body_min_size(Version v) noexcept {
  std::size_t n = 4 + kVec3Size + kQuatSize;
  if (!v.at_least(3, 0)) {
    n += 4;  // marker count
  }
  n += 4;  // mean error (2.0+)
  if (v.at_least(2, 6)) {
    n += 2;
  }
  return n;
}

std::size_t labeled_marker_size(Version v) noexcept {
  std::size_t n = 4 + kVec3Size + 4;
  if (v.at_least(2, 6)) {
    n += 2;
  }
  if (v.at_least(3, 0)) {
    n += 4;
  }
  return n;
}

RigidBodyData read_rigid_body(Reader& r, Version v) {
  RigidBodyData rb;
  rb.id = r.i32le("rigid body id");
  rb.position = read_vec3(r, "rigid body position");
  rb.orientation = read_quat(r, "rigid body orientation");
  if (!v.at_least(3, 0)) {
    const std::size_t n = r.count(kVec3Size + 8, "rigid body marker count");
    rb.marker_positions.reserve(n);
    for (std::size_t i = 0; i < n && r.ok(); ++i) {
      rb.marker_positions.push_back(read_vec3(r, "rigid body marker position"));
    }
    rb.marker_ids.reserve(n);
    for (std::size_t i = 0; i < n && r.ok(); ++i) {
      rb.marker_ids.push_back(r.i32le("rigid body marker id"));
    }
    rb.marker_sizes.reserve(n);
    for (std::size_t i = 0; i < n && r.ok(); ++i) {
      rb.marker_sizes.push_back(r.f32le("rigid body marker size"));
    }
  }
  rb.mean_error = r.f32le("rigid body mean error");
  rb.params = v.at_least(2, 6) ? r.i16le("rigid body params") : std::int16_t{0x01};
  return rb;
}

void write_rigid_body(Writer& w, const RigidBodyData& rb, Version v) {
  w.i32le(rb.id);
  write_vec3(w, rb.position);
  write_quat(w, rb.orientation);
  if (!v.at_least(3, 0)) {
    w.i32le(static_cast<std::int32_t>(rb.marker_positions.size()));
    for (const auto& p : rb.marker_positions) {
      write_vec3(w, p);
    }
    for (const auto id : rb.marker_ids) {
      w.i32le(id);
    }
    for (const auto s : rb.marker_sizes) {
      w.f32le(s);
    }
  }
  w.f32le(rb.mean_error);
  if (v.at_least(2, 6)) {
    w.i16le(rb.params);
  }
}

LabeledMarker read_labeled_marker(Reader& r, Version v) {
  LabeledMarker m;
  m.id = r.u32le("labeled marker id");
  m.position = read_vec3(r, "labeled marker position");
  m.size = r.f32le("labeled marker size");
  if (v.at_least(2, 6)) {
    m.params = r.i16le("labeled marker params");
  }
  if (v.at_least(3, 0)) {
    m.residual = r.f32le("labeled marker residual");
  }
  return m;
}

void write_labeled_marker(Writer& w, const LabeledMarker& m, Version v) {
  w.u32le(m.id);
  write_vec3(w, m.position);
  w.f32le(m.size);
  if (v.at_least(2, 6)) {
    w.i16le(m.params);
  }
  if (v.at_least(3, 0)) {
    w.f32le(m.residual);
  }
}

void read_analog(Reader& r, std::size_t n, std::vector<AnalogData>& out, const char* what) {
  out.reserve(n);
  for (std::size_t i = 0; i < n && r.ok(); ++i) {
    AnalogData a;
    a.id = r.i32le(what);
    const std::size_t channels = r.count(4, "analog channel count");
    a.channels.reserve(channels);
    for (std::size_t c = 0; c < channels && r.ok(); ++c) {
      const std::size_t frames = r.count(4, "analog frame count");
      std::vector<float> values;
      values.reserve(frames);
      for (std::size_t k = 0; k < frames && r.ok(); ++k) {
        values.push_back(r.f32le("analog value"));
      }
      a.channels.push_back(std::move(values));
    }
    out.push_back(std::move(a));
  }
}

void write_analog(Writer& w, const std::vector<AnalogData>& items, Version v) {
  const SectionMark m = begin_section(w, v, items.size());
  for (const auto& a : items) {
    w.i32le(a.id);
    w.i32le(static_cast<std::int32_t>(a.channels.size()));
    for (const auto& ch : a.channels) {
      w.i32le(static_cast<std::int32_t>(ch.size()));
      for (const float f : ch) {
        w.f32le(f);
      }
    }
  }
  end_section(w, m);
}

bool rigid_body_encodable(const RigidBodyData& rb, Version v) noexcept {
  if (v.at_least(3, 0)) {
    return true;
  }
  return rb.marker_ids.size() == rb.marker_positions.size() &&
         rb.marker_sizes.size() == rb.marker_positions.size();
}

// ---- MODELDEF elements -------------------------------------------------------------------------

std::size_t rigid_body_description_min_size(Version v) noexcept {
  std::size_t n = 1 + 4 + 4 + kVec3Size;
  if (v.at_least(3, 0)) {
    n += 4;
  }
  return n;
}

RigidBodyDescription read_rigid_body_description(Reader& r, Version v) {
  RigidBodyDescription d;
  d.name = r.cstring(kMaxNameLength, "rigid body name");
  d.id = r.i32le("rigid body id");
  d.parent_id = r.i32le("rigid body parent id");
  d.offset = read_vec3(r, "rigid body offset");
  if (v.at_least(3, 0)) {
    const std::size_t per = kVec3Size + 4 + (v.at_least(4, 0) ? 1 : 0);
    const std::size_t n = r.count(per, "rigid body marker count");
    if (!r.ok()) {
      return d;
    }
    d.markers.resize(n);
    for (std::size_t i = 0; i < n && r.ok(); ++i) {
      d.markers[i].offset = read_vec3(r, "rigid body marker offset");
    }
    for (std::size_t i = 0; i < n && r.ok(); ++i) {
      d.markers[i].active_label = r.i32le("rigid body marker active label");
    }
    if (v.at_least(4, 0)) {
      for (std::size_t i = 0; i < n && r.ok(); ++i) {
        d.markers[i].name = r.cstring(kMaxNameLength, "rigid body marker name");
      }
    }
  }
  return d;
}

bool rigid_body_description_encodable(const RigidBodyDescription& d, Version v) {
  if (!valid_name(d.name)) {
    return false;
  }
  if (v.at_least(4, 0)) {
    for (const auto& m : d.markers) {
      if (!valid_name(m.name)) {
        return false;
      }
    }
  }
  return true;
}

void write_rigid_body_description(Writer& w, const RigidBodyDescription& d, Version v) {
  w.cstring(d.name);
  w.i32le(d.id);
  w.i32le(d.parent_id);
  write_vec3(w, d.offset);
  if (v.at_least(3, 0)) {
    w.i32le(static_cast<std::int32_t>(d.markers.size()));
    for (const auto& m : d.markers) {
      write_vec3(w, m.offset);
    }
    for (const auto& m : d.markers) {
      w.i32le(m.active_label);
    }
    if (v.at_least(4, 0)) {
      for (const auto& m : d.markers) {
        w.cstring(m.name);
      }
    }
  }
}

MarkerSetDescription read_marker_set_description(Reader& r) {
  MarkerSetDescription d;
  d.name = r.cstring(kMaxNameLength, "marker set name");
  const std::size_t n = r.count(1, "marker set marker count");
  d.marker_names.reserve(n);
  for (std::size_t i = 0; i < n && r.ok(); ++i) {
    d.marker_names.push_back(r.cstring(kMaxNameLength, "marker name"));
  }
  return d;
}

SkeletonDescription read_skeleton_description(Reader& r, Version v) {
  SkeletonDescription d;
  d.name = r.cstring(kMaxNameLength, "skeleton name");
  d.id = r.i32le("skeleton id");
  const std::size_t n = r.count(rigid_body_description_min_size(v), "skeleton rigid body count");
  d.rigid_bodies.reserve(n);
  for (std::size_t i = 0; i < n && r.ok(); ++i) {
    d.rigid_bodies.push_back(read_rigid_body_description(r, v));
  }
  return d;
}

// Reads the body of a known dataset type into out; false for types this codec does not decode.
bool read_dataset_body(Reader& r, std::int32_t type, Version v, Dataset& out) {
  switch (static_cast<DatasetType>(type)) {
    case DatasetType::marker_set:
      out = read_marker_set_description(r);
      return true;
    case DatasetType::rigid_body:
      out = read_rigid_body_description(r, v);
      return true;
    case DatasetType::skeleton:
      out = read_skeleton_description(r, v);
      return true;
    default:
      return false;
  }
}

}  // namespace

// ---- messages
// -------------------------------------------------------------------------------------

const char* message_name(std::uint16_t id) noexcept {
  switch (static_cast<MessageId>(id)) {
    case MessageId::connect:
      return "CONNECT";
    case MessageId::server_info:
      return "SERVERINFO";
    case MessageId::request:
      return "REQUEST";
    case MessageId::response:
      return "RESPONSE";
    case MessageId::request_modeldef:
      return "REQUEST_MODELDEF";
    case MessageId::modeldef:
      return "MODELDEF";
    case MessageId::request_frameofdata:
      return "REQUEST_FRAMEOFDATA";
    case MessageId::frame_of_data:
      return "FRAMEOFDATA";
    case MessageId::message_string:
      return "MESSAGESTRING";
    case MessageId::disconnect:
      return "DISCONNECT";
    case MessageId::keepalive:
      return "KEEPALIVE";
    case MessageId::disconnect_by_timeout:
      return "DISCONNECTBYTIMEOUT";
    case MessageId::echo_request:
      return "ECHOREQUEST";
    case MessageId::echo_response:
      return "ECHORESPONSE";
    case MessageId::discovery:
      return "DISCOVERY";
    case MessageId::unrecognized_request:
      return "UNRECOGNIZED_REQUEST";
  }
  return nullptr;
}

bool is_known_message(std::uint16_t id) noexcept {
  return message_name(id) != nullptr;
}

bool is_supported_stream_version(Version version) noexcept {
  return version.at_least(2, 0) && !version.at_least(4, 2);
}

Result<Header> decode_header(ByteSpan packet) {
  Reader r(packet);
  Header h;
  h.id = r.u16le("message id");
  h.payload_size = r.u16le("payload size");
  if (!r.ok()) {
    return r.error();
  }
  return h;
}

Result<Message> split_message(ByteSpan packet) {
  const auto h = decode_header(packet);
  if (!h) {
    return h.error();
  }
  const std::size_t available = packet.size() - kHeaderSize;
  if (h->payload_size > available) {
    return Error{Errc::truncated, packet.size(), "payload shorter than its declared size"};
  }
  if (h->payload_size < available) {
    return Error{Errc::trailing_bytes, kHeaderSize + h->payload_size,
                 "bytes after the declared payload"};
  }
  return Message{h->id, packet.subspan(kHeaderSize)};
}

Result<std::vector<std::uint8_t>> encode_message(MessageId id, ByteSpan payload) {
  if (payload.size() > kMaxPayloadSize) {
    return Error{Errc::payload_too_large, 0, "payload over 65535 bytes"};
  }
  auto out = start_packet(id, payload.size());
  Writer(out).bytes(payload);
  return finish_packet(std::move(out));
}

std::vector<std::uint8_t> encode_empty(MessageId id) {
  return start_packet(id, 0);
}

// ---- handshake ----------------------------------------------------------------------------------

Result<ConnectRequest> decode_connect(ByteSpan payload) {
  if (payload.size() < kSenderPayloadSize) {
    return Error{Errc::truncated, payload.size(), "CONNECT payload is at least 264 bytes"};
  }
  Reader r(payload);
  ConnectRequest c;
  c.client_name = read_fixed_string(r, kSenderNameField, "client name");
  if (payload.size() >= 269) {
    c.style = ConnectStyle::ping;
    c.app_version = Version{};
    r.skip(265 - kSenderNameField, "ping padding");
    c.natnet_version = read_version(r, "requested NatNet version");
  } else {
    c.style = ConnectStyle::sender;
    c.app_version = read_version(r, "client version");
    c.natnet_version = read_version(r, "client NatNet version");
  }
  if (!r.ok()) {
    return r.error();
  }
  return c;
}

Result<std::vector<std::uint8_t>> encode_connect(const ConnectRequest& request, MessageId id) {
  if (!valid_name(request.client_name)) {
    return Error{Errc::invalid_argument, 0, "client name over 255 characters or with NUL"};
  }
  auto out = start_packet(id, kPingConnectPayloadSize);
  Writer w(out);
  write_fixed_string(w, request.client_name, kSenderNameField);
  if (request.style == ConnectStyle::ping) {
    w.zeros(265 - kSenderNameField);
    write_version(w, request.natnet_version);
    w.zeros(kPingConnectPayloadSize - 269);
  } else {
    write_version(w, request.app_version);
    write_version(w, request.natnet_version);
  }
  return finish_packet(std::move(out));
}

Result<ServerInfo> decode_server_info(ByteSpan payload) {
  if (payload.size() < kSenderPayloadSize) {
    return Error{Errc::truncated, payload.size(), "SERVERINFO payload is at least 264 bytes"};
  }
  Reader r(payload);
  ServerInfo s;
  s.app_name = read_fixed_string(r, kSenderNameField, "application name");
  s.app_version = read_version(r, "application version");
  s.natnet_version = read_version(r, "NatNet version");
  if (r.ok() && s.natnet_version.major >= 3) {
    s.has_connection_info = true;
    s.clock_frequency = r.u64le("high-resolution clock frequency");
    s.data_port = r.u16le("data port");
    s.multicast = r.u8("multicast flag") != 0;
    for (auto& b : s.multicast_address) {
      b = r.u8("multicast address");
    }
  }
  if (!r.ok()) {
    return r.error();
  }
  return s;
}

Result<std::vector<std::uint8_t>> encode_server_info(const ServerInfo& info) {
  if (!valid_name(info.app_name)) {
    return Error{Errc::invalid_argument, 0, "application name over 255 characters or with NUL"};
  }
  auto out = start_packet(MessageId::server_info, kServerInfoPayloadSize);
  Writer w(out);
  write_fixed_string(w, info.app_name, kSenderNameField);
  write_version(w, info.app_version);
  write_version(w, info.natnet_version);
  if (info.natnet_version.major >= 3) {
    w.u64le(info.clock_frequency);
    w.u16le(info.data_port);
    w.u8(info.multicast ? 1 : 0);
    for (const auto b : info.multicast_address) {
      w.u8(b);
    }
  }
  return finish_packet(std::move(out));
}

Result<EchoRequest> decode_echo_request(ByteSpan payload) {
  if (payload.size() != 8) {
    return Error{Errc::bad_length, payload.size(), "ECHOREQUEST payload is 8 bytes"};
  }
  Reader r(payload);
  return EchoRequest{r.u64le("request timestamp")};
}

Result<EchoResponse> decode_echo_response(ByteSpan payload) {
  if (payload.size() != 16) {
    return Error{Errc::bad_length, payload.size(), "ECHORESPONSE payload is 16 bytes"};
  }
  Reader r(payload);
  EchoResponse e;
  e.request_timestamp = r.u64le("request timestamp");
  e.received_timestamp = r.u64le("received timestamp");
  return e;
}

std::vector<std::uint8_t> encode_echo_request(const EchoRequest& request) {
  auto out = start_packet(MessageId::echo_request, 8);
  Writer w(out);
  w.u64le(request.timestamp);
  w.patch_u16le(2, 8);
  return out;
}

std::vector<std::uint8_t> encode_echo_response(const EchoResponse& response) {
  auto out = start_packet(MessageId::echo_response, 16);
  Writer w(out);
  w.u64le(response.request_timestamp);
  w.u64le(response.received_timestamp);
  w.patch_u16le(2, 16);
  return out;
}

Result<std::string> decode_string_payload(ByteSpan payload) {
  Reader r(payload);
  std::string s = r.cstring(payload.size(), "string");
  r.expect_end("bytes after the string's NUL");
  if (!r.ok()) {
    return r.error();
  }
  return s;
}

Result<std::vector<std::uint8_t>> encode_string_message(MessageId id, const std::string& text) {
  if (text.find('\0') != std::string::npos) {
    return Error{Errc::invalid_argument, 0, "string contains NUL"};
  }
  auto out = start_packet(id, text.size() + 1);
  Writer(out).cstring(text);
  return finish_packet(std::move(out));
}

// ---- MODELDEF -----------------------------------------------------------------------------------

std::vector<const MarkerSetDescription*> ModelDef::marker_sets() const {
  std::vector<const MarkerSetDescription*> out;
  for (const auto& d : datasets) {
    if (const auto* p = std::get_if<MarkerSetDescription>(&d)) {
      out.push_back(p);
    }
  }
  return out;
}

std::vector<const RigidBodyDescription*> ModelDef::rigid_bodies() const {
  std::vector<const RigidBodyDescription*> out;
  for (const auto& d : datasets) {
    if (const auto* p = std::get_if<RigidBodyDescription>(&d)) {
      out.push_back(p);
    }
  }
  return out;
}

std::vector<const SkeletonDescription*> ModelDef::skeletons() const {
  std::vector<const SkeletonDescription*> out;
  for (const auto& d : datasets) {
    if (const auto* p = std::get_if<SkeletonDescription>(&d)) {
      out.push_back(p);
    }
  }
  return out;
}

const RigidBodyDescription* ModelDef::find_rigid_body(std::int32_t id) const {
  for (const auto& d : datasets) {
    if (const auto* p = std::get_if<RigidBodyDescription>(&d); p != nullptr && p->id == id) {
      return p;
    }
  }
  return nullptr;
}

Result<ModelDef> decode_modeldef(ByteSpan payload, Version version) {
  if (!is_supported_stream_version(version)) {
    return version_error();
  }
  const bool sized = has_sizes(version);
  Reader r(payload);
  ModelDef model;
  const std::size_t n = r.count(sized ? 9 : 5, "dataset count");
  model.datasets.reserve(n);
  for (std::size_t i = 0; i < n && r.ok(); ++i) {
    const std::size_t at = r.offset();
    const std::int32_t type = r.i32le("dataset type");
    if (!r.ok()) {
      break;
    }
    Dataset dataset;
    if (sized) {
      const std::int32_t size = r.i32le("dataset byte size");
      if (r.ok() && size < 0) {
        r.fail_at(Errc::section_size_mismatch, at + 4, "dataset byte size");
      }
      const std::size_t base = r.offset();
      const ByteSpan body = r.bytes(static_cast<std::size_t>(size < 0 ? 0 : size), "dataset");
      if (!r.ok()) {
        break;
      }
      Reader sr(body);
      if (!read_dataset_body(sr, type, version, dataset)) {
        dataset = UnparsedDataset{type, body.to_vector()};
        sr.skip(body.size(), "dataset");
      }
      propagate(r, sr, base);
      if (r.ok() && !sr.at_end()) {
        r.fail_at(Errc::section_size_mismatch, base + sr.offset(), "dataset byte size");
      }
    } else if (!read_dataset_body(r, type, version, dataset)) {
      const bool known = type >= static_cast<std::int32_t>(DatasetType::force_plate) &&
                         type <= static_cast<std::int32_t>(DatasetType::asset);
      r.fail_at(known ? Errc::unsupported_dataset : Errc::unknown_type, at,
                known ? "dataset type without a byte size in this version" : "dataset type");
    }
    if (r.ok()) {
      model.datasets.push_back(std::move(dataset));
    }
  }
  r.expect_end("bytes after the last dataset");
  if (!r.ok()) {
    return r.error();
  }
  return model;
}

Result<std::vector<std::uint8_t>> encode_modeldef(const ModelDef& model, Version version) {
  if (!is_supported_stream_version(version)) {
    return version_error();
  }
  const bool sized = has_sizes(version);
  auto out = start_packet(MessageId::modeldef, 256);
  Writer w(out);
  w.i32le(static_cast<std::int32_t>(model.datasets.size()));
  for (const auto& dataset : model.datasets) {
    std::int32_t type = 0;
    if (std::holds_alternative<MarkerSetDescription>(dataset)) {
      type = static_cast<std::int32_t>(DatasetType::marker_set);
    } else if (std::holds_alternative<RigidBodyDescription>(dataset)) {
      type = static_cast<std::int32_t>(DatasetType::rigid_body);
    } else if (std::holds_alternative<SkeletonDescription>(dataset)) {
      type = static_cast<std::int32_t>(DatasetType::skeleton);
    } else {
      if (!sized) {
        return Error{Errc::invalid_argument, 0, "unparsed dataset needs a 4.1 stream"};
      }
      type = std::get<UnparsedDataset>(dataset).type;
    }
    w.i32le(type);
    std::size_t size_pos = 0;
    if (sized) {
      size_pos = w.size();
      w.i32le(0);
    }
    if (const auto* ms = std::get_if<MarkerSetDescription>(&dataset)) {
      if (!valid_name(ms->name)) {
        return Error{Errc::invalid_argument, 0, "marker set name"};
      }
      w.cstring(ms->name);
      w.i32le(static_cast<std::int32_t>(ms->marker_names.size()));
      for (const auto& name : ms->marker_names) {
        if (!valid_name(name)) {
          return Error{Errc::invalid_argument, 0, "marker name"};
        }
        w.cstring(name);
      }
    } else if (const auto* rb = std::get_if<RigidBodyDescription>(&dataset)) {
      if (!rigid_body_description_encodable(*rb, version)) {
        return Error{Errc::invalid_argument, 0, "rigid body name"};
      }
      write_rigid_body_description(w, *rb, version);
    } else if (const auto* sk = std::get_if<SkeletonDescription>(&dataset)) {
      if (!valid_name(sk->name)) {
        return Error{Errc::invalid_argument, 0, "skeleton name"};
      }
      w.cstring(sk->name);
      w.i32le(sk->id);
      w.i32le(static_cast<std::int32_t>(sk->rigid_bodies.size()));
      for (const auto& bone : sk->rigid_bodies) {
        if (!rigid_body_description_encodable(bone, version)) {
          return Error{Errc::invalid_argument, 0, "skeleton rigid body name"};
        }
        write_rigid_body_description(w, bone, version);
      }
    } else {
      w.bytes(std::get<UnparsedDataset>(dataset).body);
    }
    if (sized) {
      w.patch_u32le(size_pos, static_cast<std::uint32_t>(w.size() - size_pos - 4));
    }
    if (w.size() > kHeaderSize + kMaxPayloadSize) {
      return Error{Errc::payload_too_large, 0, "payload over 65535 bytes"};
    }
  }
  return finish_packet(std::move(out));
}

// ---- FRAMEOFDATA --------------------------------------------------------------------------------

Result<FrameOfData> decode_frame_of_data(ByteSpan payload, Version v) {
  if (!is_supported_stream_version(v)) {
    return version_error();
  }
  Reader r(payload);
  FrameOfData f;
  f.frame_number = r.i32le("frame number");

  read_section(r, v, 5, "marker sets", [&f](Reader& s, std::size_t n) {
    f.marker_sets.reserve(n);
    for (std::size_t i = 0; i < n && s.ok(); ++i) {
      MarkerSetData ms;
      ms.name = s.cstring(kMaxNameLength, "marker set name");
      const std::size_t m = s.count(kVec3Size, "marker set marker count");
      ms.markers.reserve(m);
      for (std::size_t j = 0; j < m && s.ok(); ++j) {
        ms.markers.push_back(read_vec3(s, "marker set marker"));
      }
      f.marker_sets.push_back(std::move(ms));
    }
  });

  read_section(r, v, kVec3Size, "unlabeled markers", [&f](Reader& s, std::size_t n) {
    f.unlabeled_markers.reserve(n);
    for (std::size_t i = 0; i < n && s.ok(); ++i) {
      f.unlabeled_markers.push_back(read_vec3(s, "unlabeled marker"));
    }
  });

  const std::size_t rb_min = rigid_body_min_size(v);
  read_section(r, v, rb_min, "rigid bodies", [&f, v](Reader& s, std::size_t n) {
    f.rigid_bodies.reserve(n);
    for (std::size_t i = 0; i < n && s.ok(); ++i) {
      f.rigid_bodies.push_back(read_rigid_body(s, v));
    }
  });

  if (v.at_least(2, 1)) {
    read_section(r, v, 8, "skeletons", [&f, v, rb_min](Reader& s, std::size_t n) {
      f.skeletons.reserve(n);
      for (std::size_t i = 0; i < n && s.ok(); ++i) {
        SkeletonData sk;
        sk.id = s.i32le("skeleton id");
        const std::size_t m = s.count(rb_min, "skeleton rigid body count");
        sk.rigid_bodies.reserve(m);
        for (std::size_t j = 0; j < m && s.ok(); ++j) {
          sk.rigid_bodies.push_back(read_rigid_body(s, v));
        }
        f.skeletons.push_back(std::move(sk));
      }
    });
  }

  if (v.at_least(4, 1)) {
    read_section(r, v, 12, "assets", [&f, v](Reader& s, std::size_t n) {
      f.assets.reserve(n);
      for (std::size_t i = 0; i < n && s.ok(); ++i) {
        AssetData a;
        a.id = s.i32le("asset id");
        const std::size_t rbs =
            s.count(4 + kVec3Size + kQuatSize + 4 + 2, "asset rigid body count");
        a.rigid_bodies.reserve(rbs);
        for (std::size_t j = 0; j < rbs && s.ok(); ++j) {
          RigidBodyData rb;
          rb.id = s.i32le("asset rigid body id");
          rb.position = read_vec3(s, "asset rigid body position");
          rb.orientation = read_quat(s, "asset rigid body orientation");
          rb.mean_error = s.f32le("asset rigid body error");
          rb.params = s.i16le("asset rigid body params");
          a.rigid_bodies.push_back(std::move(rb));
        }
        const std::size_t markers = s.count(labeled_marker_size(v), "asset marker count");
        a.markers.reserve(markers);
        for (std::size_t j = 0; j < markers && s.ok(); ++j) {
          a.markers.push_back(read_labeled_marker(s, v));
        }
        f.assets.push_back(std::move(a));
      }
    });
  }

  if (v.at_least(2, 3)) {
    read_section(r, v, labeled_marker_size(v), "labeled markers",
                 [&f, v](Reader& s, std::size_t n) {
                   f.labeled_markers.reserve(n);
                   for (std::size_t i = 0; i < n && s.ok(); ++i) {
                     f.labeled_markers.push_back(read_labeled_marker(s, v));
                   }
                 });
  }

  if (v.at_least(2, 9)) {
    read_section(r, v, 8, "force plates", [&f](Reader& s, std::size_t n) {
      read_analog(s, n, f.force_plates, "force plate id");
    });
  }
  if (v.at_least(2, 11)) {
    read_section(r, v, 8, "devices",
                 [&f](Reader& s, std::size_t n) { read_analog(s, n, f.devices, "device id"); });
  }

  if (!v.at_least(3, 0)) {
    f.software_latency = r.f32le("software latency");
  }
  f.timecode = r.u32le("timecode");
  f.timecode_subframe = r.u32le("timecode subframe");
  f.timestamp = v.at_least(2, 7) ? r.f64le("timestamp") : static_cast<double>(r.f32le("timestamp"));
  if (v.at_least(3, 0)) {
    f.camera_mid_exposure = r.u64le("camera mid-exposure timestamp");
    f.camera_data_received = r.u64le("camera data received timestamp");
    f.transmit_timestamp = r.u64le("transmit timestamp");
  }
  if (v.at_least(4, 1)) {
    f.precision_timestamp_seconds = r.u32le("precision timestamp seconds");
    f.precision_timestamp_fraction = r.u32le("precision timestamp fraction");
  }
  f.params = r.i16le("frame params");
  r.i32le("end-of-data tag");
  r.expect_end("bytes after the end-of-data tag");
  if (!r.ok()) {
    return r.error();
  }
  return f;
}

Result<std::vector<std::uint8_t>> encode_frame_of_data(const FrameOfData& f, Version v) {
  if (!is_supported_stream_version(v)) {
    return version_error();
  }
  for (const auto& ms : f.marker_sets) {
    if (!valid_name(ms.name)) {
      return Error{Errc::invalid_argument, 0, "marker set name"};
    }
  }
  for (const auto& rb : f.rigid_bodies) {
    if (!rigid_body_encodable(rb, v)) {
      return Error{Errc::invalid_argument, 0, "rigid body marker vectors differ in length"};
    }
  }
  for (const auto& sk : f.skeletons) {
    for (const auto& rb : sk.rigid_bodies) {
      if (!rigid_body_encodable(rb, v)) {
        return Error{Errc::invalid_argument, 0, "skeleton rigid body marker vectors"};
      }
    }
  }

  auto out = start_packet(MessageId::frame_of_data, 512);
  Writer w(out);
  w.i32le(f.frame_number);

  SectionMark m = begin_section(w, v, f.marker_sets.size());
  for (const auto& ms : f.marker_sets) {
    w.cstring(ms.name);
    w.i32le(static_cast<std::int32_t>(ms.markers.size()));
    for (const auto& p : ms.markers) {
      write_vec3(w, p);
    }
  }
  end_section(w, m);

  m = begin_section(w, v, f.unlabeled_markers.size());
  for (const auto& p : f.unlabeled_markers) {
    write_vec3(w, p);
  }
  end_section(w, m);

  m = begin_section(w, v, f.rigid_bodies.size());
  for (const auto& rb : f.rigid_bodies) {
    write_rigid_body(w, rb, v);
  }
  end_section(w, m);

  if (v.at_least(2, 1)) {
    m = begin_section(w, v, f.skeletons.size());
    for (const auto& sk : f.skeletons) {
      w.i32le(sk.id);
      w.i32le(static_cast<std::int32_t>(sk.rigid_bodies.size()));
      for (const auto& rb : sk.rigid_bodies) {
        write_rigid_body(w, rb, v);
      }
    }
    end_section(w, m);
  }

  if (v.at_least(4, 1)) {
    m = begin_section(w, v, f.assets.size());
    for (const auto& a : f.assets) {
      w.i32le(a.id);
      w.i32le(static_cast<std::int32_t>(a.rigid_bodies.size()));
      for (const auto& rb : a.rigid_bodies) {
        w.i32le(rb.id);
        write_vec3(w, rb.position);
        write_quat(w, rb.orientation);
        w.f32le(rb.mean_error);
        w.i16le(rb.params);
      }
      w.i32le(static_cast<std::int32_t>(a.markers.size()));
      for (const auto& lm : a.markers) {
        write_labeled_marker(w, lm, v);
      }
    }
    end_section(w, m);
  }

  if (v.at_least(2, 3)) {
    m = begin_section(w, v, f.labeled_markers.size());
    for (const auto& lm : f.labeled_markers) {
      write_labeled_marker(w, lm, v);
    }
    end_section(w, m);
  }

  if (v.at_least(2, 9)) {
    write_analog(w, f.force_plates, v);
  }
  if (v.at_least(2, 11)) {
    write_analog(w, f.devices, v);
  }

  if (!v.at_least(3, 0)) {
    w.f32le(f.software_latency);
  }
  w.u32le(f.timecode);
  w.u32le(f.timecode_subframe);
  if (v.at_least(2, 7)) {
    w.f64le(f.timestamp);
  } else {
    w.f32le(static_cast<float>(f.timestamp));
  }
  if (v.at_least(3, 0)) {
    w.u64le(f.camera_mid_exposure);
    w.u64le(f.camera_data_received);
    w.u64le(f.transmit_timestamp);
  }
  if (v.at_least(4, 1)) {
    w.u32le(f.precision_timestamp_seconds);
    w.u32le(f.precision_timestamp_fraction);
  }
  w.i16le(f.params);
  w.i32le(0);  // end-of-data tag
  return finish_packet(std::move(out));
}

std::optional<double> system_latency_seconds(const FrameOfData& frame,
                                             std::uint64_t clock_frequency) noexcept {
  if (clock_frequency == 0 || frame.transmit_timestamp < frame.camera_mid_exposure) {
    return std::nullopt;
  }
  return static_cast<double>(frame.transmit_timestamp - frame.camera_mid_exposure) /
         static_cast<double>(clock_frequency);
}

}  // namespace roachlab::protocol::natnet
