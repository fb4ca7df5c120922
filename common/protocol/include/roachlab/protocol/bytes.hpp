// Byte spans and bounds-checked readers / writers used by the protocol codecs.
//
// Reader is "sticky": the first failed read records an Error (code, offset, context) and every
// later read returns zero / empty without touching the input, so a decoder can read a run of
// fields and check ok() once before it uses them or allocates from a count.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "roachlab/protocol/result.hpp"

namespace roachlab::protocol {

// A read-only view of contiguous bytes (C++17 stand-in for std::span<const std::uint8_t>).
class ByteSpan {
 public:
  constexpr ByteSpan() noexcept = default;
  constexpr ByteSpan(const std::uint8_t* data, std::size_t size) noexcept
      : data_(size == 0 ? nullptr : data), size_(data == nullptr ? 0 : size) {}
  ByteSpan(const std::vector<std::uint8_t>& bytes) noexcept  // NOLINT(google-explicit-constructor)
      : ByteSpan(bytes.data(), bytes.size()) {}
  template <std::size_t N>
  constexpr ByteSpan(const std::array<std::uint8_t, N>& bytes) noexcept  // NOLINT
      : ByteSpan(bytes.data(), N) {}

  constexpr const std::uint8_t* data() const noexcept { return data_; }
  constexpr std::size_t size() const noexcept { return size_; }
  constexpr bool empty() const noexcept { return size_ == 0; }
  constexpr const std::uint8_t* begin() const noexcept { return data_; }
  constexpr const std::uint8_t* end() const noexcept { return data_ + size_; }
  // Unchecked element access (like std::span): the caller keeps i < size().
  constexpr std::uint8_t operator[](std::size_t i) const noexcept { return data_[i]; }

  // Bytes [offset, offset + count) clamped to the span (never past the end).
  constexpr ByteSpan subspan(std::size_t offset, std::size_t count = SIZE_MAX) const noexcept {
    if (offset >= size_) {
      return {};
    }
    const std::size_t left = size_ - offset;
    return {data_ + offset, count < left ? count : left};
  }
  constexpr ByteSpan first(std::size_t count) const noexcept { return subspan(0, count); }

  std::vector<std::uint8_t> to_vector() const { return {begin(), end()}; }

 private:
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
};

class Reader {
 public:
  explicit Reader(ByteSpan input) noexcept : input_(input) {}

  bool ok() const noexcept { return error_.code == Errc::ok; }
  const Error& error() const noexcept { return error_; }
  std::size_t offset() const noexcept { return pos_; }
  std::size_t remaining() const noexcept { return input_.size() - pos_; }
  bool at_end() const noexcept { return pos_ == input_.size(); }

  std::uint8_t u8(const char* what) noexcept;
  std::uint16_t u16le(const char* what) noexcept;
  std::uint16_t u16be(const char* what) noexcept;
  std::uint32_t u32le(const char* what) noexcept;
  std::uint64_t u64le(const char* what) noexcept;
  std::int16_t i16le(const char* what) noexcept;
  std::int32_t i32le(const char* what) noexcept;
  float f32le(const char* what) noexcept;
  double f64le(const char* what) noexcept;

  // The next n bytes (empty span and an error when fewer remain).
  ByteSpan bytes(std::size_t n, const char* what) noexcept;
  bool skip(std::size_t n, const char* what) noexcept;

  // A NUL-terminated string of at most max_chars characters (the NUL is consumed).
  // Errors: unterminated_string when the input ends first, string_too_long when no NUL appears
  // within max_chars + 1 bytes.
  std::string cstring(std::size_t max_chars, const char* what);

  // An int32 element count. Fails with bad_count when negative and count_too_large when
  // count * min_element_bytes exceeds what remains, so a hostile count can never drive an
  // allocation or a long loop. min_element_bytes of 0 is treated as 1.
  std::size_t count(std::size_t min_element_bytes, const char* what) noexcept;

  // Records an error (the first one wins).
  void fail(Errc code, const char* what) noexcept;
  void fail_at(Errc code, std::size_t offset, const char* what) noexcept;

  // Fails with trailing_bytes unless the whole input has been consumed.
  bool expect_end(const char* what) noexcept;

 private:
  bool need(std::size_t n, const char* what) noexcept;

  ByteSpan input_;
  std::size_t pos_ = 0;
  Error error_{};
};

// Appends little- (or big-) endian fields to a byte vector.
class Writer {
 public:
  explicit Writer(std::vector<std::uint8_t>& out) noexcept : out_(out) {}

  std::size_t size() const noexcept { return out_.size(); }

  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16le(std::uint16_t v);
  void u16be(std::uint16_t v);
  void u32le(std::uint32_t v);
  void u64le(std::uint64_t v);
  void i16le(std::int16_t v) { u16le(static_cast<std::uint16_t>(v)); }
  void i32le(std::int32_t v) { u32le(static_cast<std::uint32_t>(v)); }
  void f32le(float v);
  void f64le(double v);
  void bytes(ByteSpan b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void zeros(std::size_t n) { out_.insert(out_.end(), n, 0); }
  // The characters of s followed by a NUL.
  void cstring(const std::string& s);
  // Overwrite 4 / 2 bytes already written at position pos (used for back-patched sizes).
  void patch_u32le(std::size_t pos, std::uint32_t v) noexcept;
  void patch_u16le(std::size_t pos, std::uint16_t v) noexcept;

 private:
  std::vector<std::uint8_t>& out_;
};

}  // namespace roachlab::protocol
