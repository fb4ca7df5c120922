#include "roachlab/core/json_value.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "roachlab/core/json_text.hpp"

namespace roachlab::json {
namespace {

const char* type_name(Value::Type t) {
  switch (t) {
    case Value::Type::kNull:
      return "null";
    case Value::Type::kBool:
      return "a boolean";
    case Value::Type::kNumber:
      return "a number";
    case Value::Type::kString:
      return "a string";
    case Value::Type::kArray:
      return "an array";
    case Value::Type::kObject:
      return "an object";
  }
  return "?";
}

[[noreturn]] void wrong_type(const std::string& what, const char* expected, Value::Type got) {
  throw std::runtime_error(what + " must be " + expected + ", found " + type_name(got));
}

class Parser {
 public:
  Parser(const std::string& text, const std::string& origin) : s_(text), origin_(origin) {}

  Value document() {
    Value v = value(0);
    skip_ws();
    if (pos_ != s_.size())
      fail("unexpected text after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& msg) const {
    throw std::runtime_error(origin_ + ": offset " + std::to_string(pos_) + ": " + msg);
  }
  void skip_ws() {
    while (pos_ < s_.size() &&
           (s_[pos_] == ' ' || s_[pos_] == '\t' || s_[pos_] == '\n' || s_[pos_] == '\r'))
      ++pos_;
  }
  bool literal(const char* word) {
    const std::string w(word);
    if (s_.compare(pos_, w.size(), w) == 0) {
      pos_ += w.size();
      return true;
    }
    return false;
  }
  Value value(int depth) {
    if (depth > 64)
      fail("nesting too deep");
    skip_ws();
    if (pos_ >= s_.size())
      fail("unexpected end of text");
    const char c = s_[pos_];
    if (c == '{')
      return object(depth);
    if (c == '[')
      return array(depth);
    if (c == '"')
      return Value::string(string());
    if (literal("true"))
      return Value::boolean(true);
    if (literal("false"))
      return Value::boolean(false);
    if (literal("null"))
      return Value();
    if (c == '-' || (c >= '0' && c <= '9'))
      return number();
    fail(std::string("unexpected character '") + c + "'");
  }
  Value number() {
    const std::size_t start = pos_;
    if (s_[pos_] == '-')
      ++pos_;
    auto digits = [&] {
      const std::size_t d0 = pos_;
      while (pos_ < s_.size() && s_[pos_] >= '0' && s_[pos_] <= '9')
        ++pos_;
      return pos_ > d0;
    };
    if (!digits())
      fail("malformed number");
    if (pos_ < s_.size() && s_[pos_] == '.') {
      ++pos_;
      if (!digits())
        fail("malformed number");
    }
    if (pos_ < s_.size() && (s_[pos_] == 'e' || s_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < s_.size() && (s_[pos_] == '+' || s_[pos_] == '-'))
        ++pos_;
      if (!digits())
        fail("malformed number");
    }
    const std::string text = s_.substr(start, pos_ - start);
    return Value::number(std::strtod(text.c_str(), nullptr));
  }
  unsigned hex4() {
    if (pos_ + 4 > s_.size())
      fail("truncated \\u escape");
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = s_[pos_++];
      v <<= 4;
      if (h >= '0' && h <= '9')
        v |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        v |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        v |= static_cast<unsigned>(h - 'A' + 10);
      else
        fail("bad hex digit in \\u escape");
    }
    return v;
  }
  static void utf8(std::string& out, unsigned cp) {
    if (cp < 0x80) {
      out += static_cast<char>(cp);
    } else if (cp < 0x800) {
      out += static_cast<char>(0xC0 | (cp >> 6));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      out += static_cast<char>(0xE0 | (cp >> 12));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (cp >> 18));
      out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (cp & 0x3F));
    }
  }
  std::string string() {
    ++pos_;  // opening quote
    std::string out;
    while (true) {
      if (pos_ >= s_.size())
        fail("unterminated string");
      const char c = s_[pos_++];
      if (c == '"')
        return out;
      if (static_cast<unsigned char>(c) < 0x20)
        fail("control character in string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= s_.size())
        fail("unterminated escape");
      const char e = s_[pos_++];
      switch (e) {
        case '"':
        case '\\':
        case '/':
          out += e;
          break;
        case 'b':
          out += '\b';
          break;
        case 'f':
          out += '\f';
          break;
        case 'n':
          out += '\n';
          break;
        case 'r':
          out += '\r';
          break;
        case 't':
          out += '\t';
          break;
        case 'u': {
          unsigned cp = hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && s_.compare(pos_, 2, "\\u") == 0) {
            pos_ += 2;
            const unsigned lo = hex4();
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          utf8(out, cp);
          break;
        }
        default:
          fail("bad escape");
      }
    }
  }
  Value array(int depth) {
    ++pos_;
    Value v = Value::array();
    skip_ws();
    if (pos_ < s_.size() && s_[pos_] == ']') {
      ++pos_;
      return v;
    }
    while (true) {
      v.push(value(depth + 1));
      skip_ws();
      if (pos_ >= s_.size())
        fail("unterminated array");
      if (s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (s_[pos_] == ']') {
        ++pos_;
        return v;
      }
      fail("expected ',' or ']'");
    }
  }
  Value object(int depth) {
    ++pos_;
    Value v = Value::object();
    skip_ws();
    if (pos_ < s_.size() && s_[pos_] == '}') {
      ++pos_;
      return v;
    }
    while (true) {
      skip_ws();
      if (pos_ >= s_.size() || s_[pos_] != '"')
        fail("expected a string key");
      std::string key = string();
      if (v.find(key))
        fail("duplicate key \"" + key + "\"");
      skip_ws();
      if (pos_ >= s_.size() || s_[pos_] != ':')
        fail("expected ':'");
      ++pos_;
      v.set(key, value(depth + 1));
      skip_ws();
      if (pos_ >= s_.size())
        fail("unterminated object");
      if (s_[pos_] == ',') {
        ++pos_;
        continue;
      }
      if (s_[pos_] == '}') {
        ++pos_;
        return v;
      }
      fail("expected ',' or '}'");
    }
  }

  const std::string& s_;
  const std::string& origin_;
  std::size_t pos_ = 0;
};

}  // namespace

Value Value::boolean(bool b) {
  Value v;
  v.type_ = Type::kBool;
  v.b_ = b;
  return v;
}
Value Value::number(double d) {
  Value v;
  v.type_ = Type::kNumber;
  v.d_ = d;
  return v;
}
Value Value::string(std::string s) {
  Value v;
  v.type_ = Type::kString;
  v.s_ = std::move(s);
  return v;
}
Value Value::array(std::vector<Value> items) {
  Value v;
  v.type_ = Type::kArray;
  v.items_ = std::move(items);
  return v;
}
Value Value::object() {
  Value v;
  v.type_ = Type::kObject;
  return v;
}

bool Value::as_bool(const std::string& what) const {
  if (type_ != Type::kBool)
    wrong_type(what, "a boolean", type_);
  return b_;
}
double Value::as_number(const std::string& what) const {
  if (type_ != Type::kNumber)
    wrong_type(what, "a number", type_);
  return d_;
}
std::int64_t Value::as_int(const std::string& what, std::int64_t lo, std::int64_t hi) const {
  const double d = as_number(what);
  if (!(d == std::floor(d)) || d < static_cast<double>(lo) || d > static_cast<double>(hi))
    throw std::runtime_error(what + " must be an integer in [" + std::to_string(lo) + ", " +
                             std::to_string(hi) + "]");
  return static_cast<std::int64_t>(d);
}
const std::string& Value::as_string(const std::string& what) const {
  if (type_ != Type::kString)
    wrong_type(what, "a string", type_);
  return s_;
}
const std::vector<Value>& Value::as_array(const std::string& what) const {
  if (type_ != Type::kArray)
    wrong_type(what, "an array", type_);
  return items_;
}

const std::vector<std::pair<std::string, Value>>& Value::as_object(const std::string& what) const {
  if (type_ != Type::kObject)
    wrong_type(what, "an object", type_);
  return members_;
}

void Value::set(const std::string& key, Value v) {
  for (auto& m : members_) {
    if (m.first == key) {
      m.second = std::move(v);
      return;
    }
  }
  members_.emplace_back(key, std::move(v));
}
void Value::push(Value v) {
  items_.push_back(std::move(v));
}
const Value* Value::find(const std::string& key) const {
  for (const auto& m : members_)
    if (m.first == key)
      return &m.second;
  return nullptr;
}
const Value& Value::at(const std::string& key) const {
  if (type_ != Type::kObject)
    wrong_type("the document", "an object", type_);
  const Value* v = find(key);
  if (!v)
    throw std::runtime_error("missing key \"" + key + "\"");
  return *v;
}

void Value::dump_to(std::string& out, int indent) const {
  const std::string pad(static_cast<std::size_t>(indent) * 2, ' ');
  const std::string pad_in(static_cast<std::size_t>(indent + 1) * 2, ' ');
  switch (type_) {
    case Type::kNull:
      out += "null";
      break;
    case Type::kBool:
      out += b_ ? "true" : "false";
      break;
    case Type::kNumber: {
      char buf[32];
      if (d_ == std::floor(d_) && std::abs(d_) < 9.007199254740992e15)
        std::snprintf(buf, sizeof buf, "%.0f", d_);
      else
        std::snprintf(buf, sizeof buf, "%.17g", d_);
      out += buf;
      break;
    }
    case Type::kString:
      append_json_string(out, s_);
      break;
    case Type::kArray: {
      // Arrays of scalars stay on one line (state names, counts).
      bool scalars = true;
      for (const auto& i : items_)
        scalars = scalars && i.type_ != Type::kArray && i.type_ != Type::kObject;
      out += '[';
      for (std::size_t i = 0; i < items_.size(); ++i) {
        if (i)
          out += scalars ? ", " : ",";
        if (!scalars)
          out += "\n" + pad_in;
        items_[i].dump_to(out, indent + 1);
      }
      if (!scalars && !items_.empty())
        out += "\n" + pad;
      out += ']';
      break;
    }
    case Type::kObject: {
      out += '{';
      for (std::size_t i = 0; i < members_.size(); ++i) {
        out += i ? ",\n" : "\n";
        out += pad_in;
        append_json_string(out, members_[i].first);
        out += ": ";
        members_[i].second.dump_to(out, indent + 1);
      }
      if (!members_.empty())
        out += "\n" + pad;
      out += '}';
      break;
    }
  }
}

std::string Value::dump() const {
  std::string out;
  dump_to(out, 0);
  out += '\n';
  return out;
}

Value parse(const std::string& text, const std::string& origin) {
  return Parser(text, origin).document();
}

}  // namespace roachlab::json
