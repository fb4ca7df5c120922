#include "roachlab/liveview/foxglove_protocol.hpp"

#include <cmath>
#include <stdexcept>

#include "roachlab/core/json_text.hpp"
#include "roachlab/core/json_value.hpp"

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

ClientRequest parse_client_message(std::string_view text) {
  // The one JSON reader (core/json_value.hpp): bounded depth, errors name the offset. Every
  // problem with a request is a std::invalid_argument for the caller to answer.
  try {
    const json::Value msg = json::parse(std::string(text), "client message");
    const std::string& op = msg.at("op").as_string("\"op\"");
    if (op == "subscribe") {
      Subscribe s;
      for (const auto& sub : msg.at("subscriptions").as_array("\"subscriptions\""))
        s.subscriptions.emplace_back(
            static_cast<std::uint32_t>(sub.at("id").as_int("subscription id", 0, 4294967295)),
            static_cast<std::uint32_t>(sub.at("channelId").as_int("channelId", 0, 4294967295)));
      return s;
    }
    if (op == "unsubscribe") {
      Unsubscribe u;
      for (const auto& id : msg.at("subscriptionIds").as_array("\"subscriptionIds\""))
        u.subscription_ids.push_back(
            static_cast<std::uint32_t>(id.as_int("subscription id", 0, 4294967295)));
      return u;
    }
    return Unsupported{op};
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());
  }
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

std::optional<std::uint32_t> Subscriptions::remove(std::uint32_t subscription) {
  auto it = by_id_.find(subscription);
  if (it == by_id_.end())
    return std::nullopt;
  const std::uint32_t channel = it->second;
  by_id_.erase(it);
  return channel;
}

std::optional<std::uint32_t> Subscriptions::on_channel(std::uint32_t channel) const {
  for (const auto& [sub, ch] : by_id_)
    if (ch == channel)
      return sub;
  return std::nullopt;
}

}  // namespace roachlab::liveview
