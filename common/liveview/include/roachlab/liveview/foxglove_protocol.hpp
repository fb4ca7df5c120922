// The Foxglove WebSocket protocol, v1 (subprotocol "foxglove.websocket.v1"), server side: the
// JSON and binary messages a bridge sends, the client requests it accepts (subscribe,
// unsubscribe), and the per-client subscription table. No sockets here: the `roachlab foxglove`
// verb moves these bytes over websocketpp.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace roachlab::liveview {

inline constexpr std::string_view kSubprotocol = "foxglove.websocket.v1";

// A channel as advertised to clients.
struct ChannelSpec {
  std::uint32_t id = 0;
  std::string topic;
  std::string encoding;         // "cdr" (a DDS topic) or "json" (a derived view)
  std::string schema_name;      // e.g. "roach::RigidBodyPose", "foxglove.PosesInFrame"
  std::string schema;           // IDL text, or a JSON schema
  std::string schema_encoding;  // "omgidl" or "jsonschema"
};

std::string server_info_json(std::string_view name, std::string_view session_id);
std::string advertise_json(const std::vector<ChannelSpec>& channels);
// level: 0 info, 1 warning, 2 error
std::string status_json(int level, std::string_view message);
// Binary Message Data: opcode 0x01, subscription id (u32 LE), receive time (u64 LE ns), payload.
std::string message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                         const std::uint8_t* payload, std::size_t size);

// What a client asked for.
struct Subscribe {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> subscriptions;  // (subscription, channel)
};
struct Unsubscribe {
  std::vector<std::uint32_t> subscription_ids;
};
struct Unsupported {
  std::string op;  // a valid request this bridge does not offer (e.g. "setParameters")
};
using ClientRequest = std::variant<Subscribe, Unsubscribe, Unsupported>;

// Parses a client's text message. std::invalid_argument (with the reason) for text that is not
// a JSON object with a string "op", or a subscribe / unsubscribe with missing or non-integer ids.
ClientRequest parse_client_message(std::string_view text);

// One client's subscriptions (subscription id -> channel id), with the protocol's rules: a
// subscription id is not reused while active, the channel must be advertised.
class Subscriptions {
 public:
  // "" when added, else why not (sent back to the client as a status message).
  std::string add(std::uint32_t subscription, std::uint32_t channel,
                  const std::map<std::uint32_t, ChannelSpec>& advertised);
  // The channel the subscription was on (nothing if it was not active).
  std::optional<std::uint32_t> remove(std::uint32_t subscription);
  // subscription id -> channel id
  const std::map<std::uint32_t, std::uint32_t>& all() const { return by_id_; }
  // The client's subscription ids on `channel` (at most one by the protocol).
  std::optional<std::uint32_t> on_channel(std::uint32_t channel) const;
  std::size_t size() const { return by_id_.size(); }

 private:
  std::map<std::uint32_t, std::uint32_t> by_id_;
};

}  // namespace roachlab::liveview
