#include "roachlab/liveview/foxglove_protocol.hpp"

#include <cmath>
#include <stdexcept>

#include "roachlab/core/json_text.hpp"
#include "roachlab/liveview/json_value.hpp"

namespace roachlab::liveview {

std::string server_info_json(std::string_view name, std::string_view session_id) {
  std::string out = "{\"op\":\"serverInfo\",\"name\":";
  append_json_string(out, name);
  out += ",\"capabilities\":[],\"sessionId\":";
  append_json_string(out, session_id);
  out += "}";
  return out;
}

std::string advertise_json(const std::vector<ChannelSpec>& channels) {
  std::string out = "{\"op\":\"advertise\",\"channels\":[";
  for (std::size_t i = 0; i < channels.size(); ++i) {
    const auto& c = channels[i];
    if (i > 0)
      out += ',';
    out += "{\"id\":" + std::to_string(c.id) + ",\"topic\":";
    append_json_string(out, c.topic);
    out += ",\"encoding\":";
    append_json_string(out, c.encoding);
    out += ",\"schemaName\":";
    append_json_string(out, c.schema_name);
    out += ",\"schema\":";
    append_json_string(out, c.schema);
    out += ",\"schemaEncoding\":";
    append_json_string(out, c.schema_encoding);
    out += '}';
  }
  out += "]}";
  return out;
}

std::string status_json(int level, std::string_view message) {
  std::string out = "{\"op\":\"status\",\"level\":" + std::to_string(level) + ",\"message\":";
  append_json_string(out, message);
  out += '}';
  return out;
}

std::string message_data(std::uint32_t subscription_id, std::uint64_t receive_time_ns,
                         const std::uint8_t* payload, std::size_t size) {
  std::string out;
  out.reserve(13 + size);
  out += static_cast<char>(0x01);
  for (int i = 0; i < 4; ++i)
    out += static_cast<char>((subscription_id >> (8 * i)) & 0xFF);
  for (int i = 0; i < 8; ++i)
    out += static_cast<char>((receive_time_ns >> (8 * i)) & 0xFF);
  out.append(reinterpret_cast<const char*>(payload), size);
  return out;
}

namespace {

std::uint32_t id_of(const JsonValue* v, const char* what) {
  if (v == nullptr || !v->is(JsonValue::Kind::kNumber))
    throw std::invalid_argument(std::string(what) + " missing or not a number");
  const double d = v->number();
  if (d < 0 || d > 4294967295.0 || std::floor(d) != d)
    throw std::invalid_argument(std::string(what) + " is not an unsigned 32-bit integer");
  return static_cast<std::uint32_t>(d);
}

const std::vector<JsonValue>& array_of(const JsonValue& msg, const char* key) {
  const JsonValue* v = msg.find(key);
  if (v == nullptr || !v->is(JsonValue::Kind::kArray))
    throw std::invalid_argument(std::string("\"") + key + "\" missing or not an array");
  return v->array();
}

}  // namespace

ClientRequest parse_client_message(std::string_view text) {
  JsonValue msg;
  try {
    msg = JsonValue::parse(text);
  } catch (const JsonError& e) {
    throw std::invalid_argument(e.what());
  }
  if (!msg.is(JsonValue::Kind::kObject))
    throw std::invalid_argument("a client message must be a JSON object");
  const JsonValue* op = msg.find("op");
  if (op == nullptr || !op->is(JsonValue::Kind::kString))
    throw std::invalid_argument("a client message needs a string \"op\"");
  if (op->string() == "subscribe") {
    Subscribe s;
    for (const auto& sub : array_of(msg, "subscriptions")) {
      if (!sub.is(JsonValue::Kind::kObject))
        throw std::invalid_argument("a subscription must be an object");
      s.subscriptions.emplace_back(id_of(sub.find("id"), "subscription id"),
                                   id_of(sub.find("channelId"), "channelId"));
    }
    return s;
  }
  if (op->string() == "unsubscribe") {
    Unsubscribe u;
    for (const auto& id : array_of(msg, "subscriptionIds"))
      u.subscription_ids.push_back(id_of(&id, "subscription id"));
    return u;
  }
  return Unsupported{op->string()};
}

std::string Subscriptions::add(std::uint32_t subscription, std::uint32_t channel,
                               const std::map<std::uint32_t, ChannelSpec>& advertised) {
  if (by_id_.count(subscription))
    return "subscription id " + std::to_string(subscription) + " is already in use";
  if (!advertised.count(channel))
    return "channel " + std::to_string(channel) + " is not advertised";
  if (on_channel(channel))
    return "channel " + std::to_string(channel) + " is already subscribed";
  by_id_[subscription] = channel;
  return {};
}

void Subscriptions::remove(std::uint32_t subscription) {
  by_id_.erase(subscription);
}

std::optional<std::uint32_t> Subscriptions::on_channel(std::uint32_t channel) const {
  for (const auto& [sub, ch] : by_id_)
    if (ch == channel)
      return sub;
  return std::nullopt;
}

}  // namespace roachlab::liveview
