// A small JSON reader for the control messages a live-view client sends (Foxglove WebSocket
// "subscribe" / "unsubscribe"): objects, arrays, strings, numbers, booleans, null. Input comes
// from the network, so parsing is bounded (depth, length) and every error is a JsonError naming
// the offset.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace roachlab::liveview {

class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class JsonValue {
 public:
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };

  Kind kind() const { return kind_; }
  bool is(Kind k) const { return kind_ == k; }
  double number() const;              // JsonError unless a number
  const std::string& string() const;  // JsonError unless a string
  const std::vector<JsonValue>& array() const;
  // The member called `key` of an object, or nullptr (JsonError if this is not an object).
  const JsonValue* find(std::string_view key) const;

  // Parses a whole document (whitespace around it allowed, nothing else).
  static JsonValue parse(std::string_view text);

 private:
  friend class JsonParser;
  Kind kind_ = Kind::kNull;
  bool bool_ = false;
  double number_ = 0;
  std::string string_;
  std::vector<JsonValue> array_;
  std::vector<std::pair<std::string, JsonValue>> object_;
};

}  // namespace roachlab::liveview
