#include "roachlab/protocol/bytes.hpp"

#include <cstring>

namespace roachlab::protocol {

void Reader::fail(Errc code, const char* what) noexcept {
  fail_at(code, pos_, what);
}

void Reader::fail_at(Errc code, std::size_t offset, const char* what) noexcept {
  if (error_.code == Errc::ok) {
    error_ = Error{code, offset, what};
  }
}

bool Reader::need(std::size_t n, const char* what) noexcept {
  if (!ok()) {
    return false;
  }
  if (n > remaining()) {
    fail(Errc::truncated, what);
    return false;
  }
  return true;
}

std::uint8_t Reader::u8(const char* what) noexcept {
  if (!need(1, what)) {
    return 0;
  }
  return input_[pos_++];
}

std::uint16_t Reader::u16le(const char* what) noexcept {
  if (!need(2, what)) {
    return 0;
  }
  const auto v = static_cast<std::uint16_t>(input_[pos_] | (input_[pos_ + 1] << 8));
  pos_ += 2;
  return v;
}

std::uint16_t Reader::u16be(const char* what) noexcept {
  if (!need(2, what)) {
    return 0;
  }
  const auto v = static_cast<std::uint16_t>((input_[pos_] << 8) | input_[pos_ + 1]);
  pos_ += 2;
  return v;
}

std::uint32_t Reader::u32le(const char* what) noexcept {
  if (!need(4, what)) {
    return 0;
  }
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) {
    v = (v << 8) | input_[pos_ + static_cast<std::size_t>(i)];
  }
  pos_ += 4;
  return v;
}

std::uint64_t Reader::u64le(const char* what) noexcept {
  if (!need(8, what)) {
    return 0;
  }
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) {
    v = (v << 8) | input_[pos_ + static_cast<std::size_t>(i)];
  }
  pos_ += 8;
  return v;
}

std::int16_t Reader::i16le(const char* what) noexcept {
  return static_cast<std::int16_t>(u16le(what));
}

std::int32_t Reader::i32le(const char* what) noexcept {
  return static_cast<std::int32_t>(u32le(what));
}

float Reader::f32le(const char* what) noexcept {
  const std::uint32_t bits = u32le(what);
  float v = 0.0F;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

double Reader::f64le(const char* what) noexcept {
  const std::uint64_t bits = u64le(what);
  double v = 0.0;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

ByteSpan Reader::bytes(std::size_t n, const char* what) noexcept {
  if (!need(n, what)) {
    return {};
  }
  const ByteSpan out = input_.subspan(pos_, n);
  pos_ += n;
  return out;
}

bool Reader::skip(std::size_t n, const char* what) noexcept {
  if (!need(n, what)) {
    return false;
  }
  pos_ += n;
  return true;
}

std::string Reader::cstring(std::size_t max_chars, const char* what) {
  if (!ok()) {
    return {};
  }
  const std::size_t window = remaining() < max_chars + 1 ? remaining() : max_chars + 1;
  const std::uint8_t* start = input_.data() + pos_;
  const void* nul = window == 0 ? nullptr : std::memchr(start, 0, window);
  if (nul == nullptr) {
    fail(window == remaining() ? Errc::unterminated_string : Errc::string_too_long, what);
    return {};
  }
  const auto len = static_cast<std::size_t>(static_cast<const std::uint8_t*>(nul) - start);
  std::string s(reinterpret_cast<const char*>(start), len);
  pos_ += len + 1;
  return s;
}

std::size_t Reader::count(std::size_t min_element_bytes, const char* what) noexcept {
  const std::size_t at = pos_;
  const std::int32_t n = i32le(what);
  if (!ok()) {
    return 0;
  }
  if (n < 0) {
    fail_at(Errc::bad_count, at, what);
    return 0;
  }
  const std::size_t per = min_element_bytes == 0 ? 1 : min_element_bytes;
  if (static_cast<std::size_t>(n) > remaining() / per) {
    fail_at(Errc::count_too_large, at, what);
    return 0;
  }
  return static_cast<std::size_t>(n);
}

bool Reader::expect_end(const char* what) noexcept {
  if (ok() && !at_end()) {
    fail(Errc::trailing_bytes, what);
  }
  return ok();
}

void Writer::u16le(std::uint16_t v) {
  out_.push_back(static_cast<std::uint8_t>(v & 0xFFU));
  out_.push_back(static_cast<std::uint8_t>(v >> 8));
}

void Writer::u16be(std::uint16_t v) {
  out_.push_back(static_cast<std::uint8_t>(v >> 8));
  out_.push_back(static_cast<std::uint8_t>(v & 0xFFU));
}

void Writer::u32le(std::uint32_t v) {
  for (int i = 0; i < 4; ++i) {
    out_.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU));
  }
}

void Writer::u64le(std::uint64_t v) {
  for (int i = 0; i < 8; ++i) {
    out_.push_back(static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU));
  }
}

void Writer::f32le(float v) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  u32le(bits);
}

void Writer::f64le(double v) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  u64le(bits);
}

void Writer::cstring(const std::string& s) {
  out_.insert(out_.end(), s.begin(), s.end());
  out_.push_back(0);
}

void Writer::patch_u32le(std::size_t pos, std::uint32_t v) noexcept {
  if (pos + 4 > out_.size()) {
    return;
  }
  for (std::size_t i = 0; i < 4; ++i) {
    out_[pos + i] = static_cast<std::uint8_t>((v >> (8 * i)) & 0xFFU);
  }
}

void Writer::patch_u16le(std::size_t pos, std::uint16_t v) noexcept {
  if (pos + 2 > out_.size()) {
    return;
  }
  out_[pos] = static_cast<std::uint8_t>(v & 0xFFU);
  out_[pos + 1] = static_cast<std::uint8_t>(v >> 8);
}

}  // namespace roachlab::protocol
