// Byte-level pieces of the MCAP format shared by the writer and the reader: opcodes and
// little-endian encoding of the spec's field types (uintN, String, Map, length-prefixed Bytes).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>

namespace roachlab::bag::detail {

enum Op : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Opcode (1 byte) + content length (uint64).
inline constexpr std::size_t kRecordPrefix = 9;

// Appends fields to a record's content.
class Encoder {
 public:
  template <class U>
  void le(U v) {
    for (std::size_t i = 0; i < sizeof(U); ++i)
      out_.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xFF));
  }
  void u8(std::uint8_t v) { le(v); }
  void u16(std::uint16_t v) { le(v); }
  void u32(std::uint32_t v) { le(v); }
  void u64(std::uint64_t v) { le(v); }
  void str(std::string_view s) {
    u32(static_cast<std::uint32_t>(s.size()));
    out_.append(s);
  }
  void bytes32(std::string_view s) { str(s); }  // uint32 length-prefixed Bytes
  void raw(std::string_view s) { out_.append(s); }
  void raw(const std::uint8_t* p, std::size_t n) {
    out_.append(reinterpret_cast<const char*>(p), n);
  }
  void string_map(const std::map<std::string, std::string>& m) {
    Encoder e;
    for (const auto& [k, v] : m) {
      e.str(k);
      e.str(v);
    }
    str(e.out_);
  }
  std::string& out() { return out_; }

 private:
  std::string out_;
};

// A whole record: prefix + content.
inline std::string record(Op op, const std::string& content) {
  Encoder e;
  e.u8(op);
  e.u64(content.size());
  e.raw(content);
  return std::move(e.out());
}

// Reads fields from a record's content; every read is bounds-checked (ok() turns false and
// stays false on the first overrun, and reads then return zeros / empty).
class Decoder {
 public:
  Decoder(const std::uint8_t* p, std::size_t n) : p_(p), n_(n) {}
  template <class U>
  U le() {
    if (!take(sizeof(U)))
      return 0;
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < sizeof(U); ++i)
      v |= static_cast<std::uint64_t>(p_[at_ - sizeof(U) + i]) << (8 * i);
    return static_cast<U>(v);
  }
  std::uint8_t u8() { return le<std::uint8_t>(); }
  std::uint16_t u16() { return le<std::uint16_t>(); }
  std::uint32_t u32() { return le<std::uint32_t>(); }
  std::uint64_t u64() { return le<std::uint64_t>(); }
  std::string str() {
    const std::uint32_t len = u32();
    if (!take(len))
      return {};
    return std::string(reinterpret_cast<const char*>(p_ + at_ - len), len);
  }
  std::map<std::string, std::string> string_map() {
    const std::uint32_t len = u32();
    if (!take(len))
      return {};
    Decoder inner(p_ + at_ - len, len);
    std::map<std::string, std::string> m;
    while (inner.ok() && inner.remaining() > 0) {
      std::string k = inner.str();
      std::string v = inner.str();
      if (inner.ok())
        m.emplace(std::move(k), std::move(v));
    }
    ok_ = ok_ && inner.ok();
    return m;
  }
  // The next n bytes (nullptr when fewer remain).
  const std::uint8_t* bytes(std::size_t n) { return take(n) ? p_ + at_ - n : nullptr; }
  std::size_t remaining() const { return n_ - at_; }
  bool ok() const { return ok_; }

 private:
  bool take(std::size_t n) {
    if (!ok_ || n > n_ - at_) {
      ok_ = false;
      return false;
    }
    at_ += n;
    return true;
  }
  const std::uint8_t* p_;
  std::size_t n_;
  std::size_t at_ = 0;
  bool ok_ = true;
};

}  // namespace roachlab::bag::detail
