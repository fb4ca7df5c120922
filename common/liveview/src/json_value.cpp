#include "roachlab/liveview/json_value.hpp"

#include <cmath>
#include <cstdlib>

namespace roachlab::liveview {

namespace {
constexpr int kMaxDepth = 32;
constexpr std::size_t kMaxText = 1 << 20;
}  // namespace

class JsonParser {
 public:
  explicit JsonParser(std::string_view t) : t_(t) {}

  JsonValue document() {
    if (t_.size() > kMaxText)
      throw JsonError("JSON text longer than 1 MiB");
    JsonValue v = value(0);
    ws();
    if (at_ != t_.size())
      fail("text after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& why) const {
    throw JsonError("JSON at offset " + std::to_string(at_) + ": " + why);
  }
  void ws() {
    while (at_ < t_.size() &&
           (t_[at_] == ' ' || t_[at_] == '\t' || t_[at_] == '\n' || t_[at_] == '\r'))
      ++at_;
  }
  bool eat(char c) {
    ws();
    if (at_ < t_.size() && t_[at_] == c) {
      ++at_;
      return true;
    }
    return false;
  }
  void expect(char c) {
    if (!eat(c))
      fail(std::string("expected '") + c + "'");
  }
  bool word(std::string_view w) {
    if (t_.substr(at_, w.size()) == w) {
      at_ += w.size();
      return true;
    }
    return false;
  }

  JsonValue value(int depth) {
    if (depth > kMaxDepth)
      fail("nested deeper than 32");
    ws();
    if (at_ >= t_.size())
      fail("unexpected end");
    JsonValue v;
    const char c = t_[at_];
    if (c == '{') {
      ++at_;
      v.kind_ = JsonValue::Kind::kObject;
      if (eat('}'))
        return v;
      do {
        ws();
        if (at_ >= t_.size() || t_[at_] != '"')
          fail("expected a member name");
        std::string key = str();
        expect(':');
        v.object_.emplace_back(std::move(key), value(depth + 1));
      } while (eat(','));
      expect('}');
    } else if (c == '[') {
      ++at_;
      v.kind_ = JsonValue::Kind::kArray;
      if (eat(']'))
        return v;
      do {
        v.array_.push_back(value(depth + 1));
      } while (eat(','));
      expect(']');
    } else if (c == '"') {
      v.kind_ = JsonValue::Kind::kString;
      v.string_ = str();
    } else if (word("true")) {
      v.kind_ = JsonValue::Kind::kBool;
      v.bool_ = true;
    } else if (word("false")) {
      v.kind_ = JsonValue::Kind::kBool;
    } else if (word("null")) {
      v.kind_ = JsonValue::Kind::kNull;
    } else if (c == '-' || (c >= '0' && c <= '9')) {
      v.kind_ = JsonValue::Kind::kNumber;
      v.number_ = num();
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    return v;
  }

  double num() {
    const std::size_t start = at_;
    if (t_[at_] == '-')
      ++at_;
    auto digits = [&] {
      const std::size_t d = at_;
      while (at_ < t_.size() && t_[at_] >= '0' && t_[at_] <= '9')
        ++at_;
      if (at_ == d)
        fail("a number without digits");
    };
    digits();
    if (at_ < t_.size() && t_[at_] == '.') {
      ++at_;
      digits();
    }
    if (at_ < t_.size() && (t_[at_] == 'e' || t_[at_] == 'E')) {
      ++at_;
      if (at_ < t_.size() && (t_[at_] == '+' || t_[at_] == '-'))
        ++at_;
      digits();
    }
    const std::string text(t_.substr(start, at_ - start));
    const double v = std::strtod(text.c_str(), nullptr);
    if (!std::isfinite(v))
      fail("a number out of range");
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
  unsigned hex4() {
    if (t_.size() - at_ < 4)
      fail("a \\u escape cut short");
    unsigned v = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = t_[at_++];
      v <<= 4;
      if (h >= '0' && h <= '9')
        v |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        v |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        v |= static_cast<unsigned>(h - 'A' + 10);
      else
        fail("a bad \\u escape");
    }
    return v;
  }
  std::string str() {
    ++at_;  // the opening quote
    std::string out;
    while (true) {
      if (at_ >= t_.size())
        fail("a string without its closing quote");
      const char c = t_[at_++];
      if (c == '"')
        return out;
      if (static_cast<unsigned char>(c) < 0x20)
        fail("a control character inside a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (at_ >= t_.size())
        fail("an escape cut short");
      const char e = t_[at_++];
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
          if (cp >= 0xD800 && cp < 0xDC00 && t_.substr(at_, 2) == "\\u") {
            at_ += 2;
            const unsigned lo = hex4();
            if (lo < 0xDC00 || lo > 0xDFFF)
              fail("a lone surrogate");
            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          utf8(out, cp);
          break;
        }
        default:
          fail("an unknown escape");
      }
    }
  }

  std::string_view t_;
  std::size_t at_ = 0;
};

JsonValue JsonValue::parse(std::string_view text) {
  return JsonParser(text).document();
}

double JsonValue::number() const {
  if (kind_ != Kind::kNumber)
    throw JsonError("expected a number");
  return number_;
}
const std::string& JsonValue::string() const {
  if (kind_ != Kind::kString)
    throw JsonError("expected a string");
  return string_;
}
const std::vector<JsonValue>& JsonValue::array() const {
  if (kind_ != Kind::kArray)
    throw JsonError("expected an array");
  return array_;
}
const JsonValue* JsonValue::find(std::string_view key) const {
  if (kind_ != Kind::kObject)
    throw JsonError("expected an object");
  for (const auto& [k, v] : object_)
    if (k == key)
      return &v;
  return nullptr;
}

}  // namespace roachlab::liveview
