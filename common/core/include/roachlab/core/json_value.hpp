// Minimal JSON value, writer and parser: the project's one JSON reader (dataset meta.json, the
// live-view bridge's client requests). Supports the
// whole JSON grammar (RFC 8259) except that numbers are kept as double and \u escapes outside
// the Basic Multilingual Plane are decoded pairwise.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace roachlab::json {

class Value {
 public:
  enum class Type { kNull, kBool, kNumber, kString, kArray, kObject };

  Value() = default;
  static Value boolean(bool b);
  static Value number(double d);
  static Value string(std::string s);
  static Value array(std::vector<Value> items = {});
  static Value object();

  Type type() const { return type_; }
  bool is_null() const { return type_ == Type::kNull; }
  bool as_bool(const std::string& what) const;
  double as_number(const std::string& what) const;
  // Integral number in [lo, hi]; throws std::runtime_error naming `what` otherwise.
  std::int64_t as_int(const std::string& what, std::int64_t lo, std::int64_t hi) const;
  const std::string& as_string(const std::string& what) const;
  const std::vector<Value>& as_array(const std::string& what) const;
  const std::vector<std::pair<std::string, Value>>& as_object(const std::string& what) const;

  // Objects keep insertion order for writing.
  void set(const std::string& key, Value v);
  void push(Value v);
  const Value* find(const std::string& key) const;
  // Member `key` of an object; throws std::runtime_error("missing key ...") if absent.
  const Value& at(const std::string& key) const;

  // Pretty-printed (2-space indent) text.
  std::string dump() const;

 private:
  void dump_to(std::string& out, int indent) const;
  Type type_ = Type::kNull;
  bool b_ = false;
  double d_ = 0;
  std::string s_;
  std::vector<Value> items_;
  std::vector<std::pair<std::string, Value>> members_;
};

// Throws std::runtime_error("<origin>: offset N: ...") on malformed text.
Value parse(const std::string& text, const std::string& origin);

}  // namespace roachlab::json
