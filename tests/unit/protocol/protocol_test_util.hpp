// Small helpers shared by the roachlab_protocol unit tests.
#pragma once

#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

namespace roachlab::protocol::test {

using Bytes = std::vector<std::uint8_t>;

// "7E 00 0A 01" -> {0x7E, 0x00, 0x0A, 0x01} (spaces ignored).
inline Bytes hex(const std::string& text) {
  Bytes out;
  std::string digits;
  for (const char c : text) {
    if (c != ' ' && c != '\n') {
      digits += c;
    }
  }
  for (std::size_t i = 0; i + 1 < digits.size(); i += 2) {
    out.push_back(static_cast<std::uint8_t>(std::stoul(digits.substr(i, 2), nullptr, 16)));
  }
  return out;
}

inline Bytes concat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const auto& p : parts) {
    out.insert(out.end(), p.begin(), p.end());
  }
  return out;
}

inline void put_i32(Bytes& b, std::int32_t v) {
  const auto u = static_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) {
    b.push_back(static_cast<std::uint8_t>((u >> (8 * i)) & 0xFFU));
  }
}
inline void put_u16(Bytes& b, std::uint16_t v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xFFU));
  b.push_back(static_cast<std::uint8_t>(v >> 8));
}
inline void put_f32(Bytes& b, float f) {
  std::uint32_t u = 0;
  std::memcpy(&u, &f, 4);
  put_i32(b, static_cast<std::int32_t>(u));
}
inline void put_str(Bytes& b, const std::string& s) {
  b.insert(b.end(), s.begin(), s.end());
  b.push_back(0);
}
inline float get_f32(const Bytes& b, std::size_t at) {
  float f = 0;
  std::memcpy(&f, b.data() + at, 4);
  return f;
}
inline std::int32_t get_i32(const Bytes& b, std::size_t at) {
  std::int32_t v = 0;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}
inline void set_i32(Bytes& b, std::size_t at, std::int32_t v) {
  std::memcpy(b.data() + at, &v, 4);
}

}  // namespace roachlab::protocol::test
