// Result type and error codes shared by every roachlab_protocol codec.
//
// Decoders never throw on bad input: they return a Result<T> that holds either the decoded value
// or an Error (code, byte offset in the input where the problem was found, and a static string
// naming the field being read).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace roachlab::protocol {

enum class Errc : std::uint8_t {
  ok = 0,
  truncated,              // input ended before a field was complete
  trailing_bytes,         // bytes left after a message that must be consumed exactly
  bad_length,             // a length field (or the input size) is not what the type requires
  bad_count,              // a negative element count
  count_too_large,        // a count that cannot fit in what remains of the input
  unterminated_string,    // no NUL before the end of the input / field
  string_too_long,        // a string longer than the field's maximum
  unknown_type,           // a type / command code / message id this codec does not know
  wrong_type,             // a known type, but not the one this decoder handles
  bad_checksum,           // XBee checksum mismatch
  bad_start_byte,         // an XBee frame that does not start with 0x7E
  bad_escape,             // an XBee API mode 2 escape sequence that is not valid
  payload_too_large,      // an encoder input larger than the wire format allows
  unsupported_version,    // a NatNet stream version outside 2.0 .. 4.1
  unsupported_dataset,    // a MODELDEF dataset type that cannot be skipped in this version
  section_size_mismatch,  // NatNet 4.1 section / dataset byte size disagrees with its contents
  invalid_argument,       // an encoder input that cannot be represented (e.g. NUL in a name)
};

// Stable lower-case name of an error code ("truncated", "bad_checksum", ...).
const char* errc_name(Errc code) noexcept;

struct Error {
  Errc code = Errc::ok;
  std::size_t offset = 0;    // byte offset in the decoder's input where the error was detected
  const char* context = "";  // static string: the field or element being processed

  // "truncated at byte 12 (rigid body position)"
  std::string to_string() const;
};

// A value or an Error. value() on an error result throws std::bad_optional_access (a programming
// error, never a consequence of bad input: check ok() first).
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT(google-explicit-constructor)
  Result(Error error) : error_(error) {}         // NOLINT(google-explicit-constructor)

  bool ok() const noexcept { return value_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }

  const T& value() const& { return value_.value(); }
  T& value() & { return value_.value(); }
  T&& value() && { return std::move(value_).value(); }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  // The error; Errc::ok when the result holds a value.
  const Error& error() const noexcept { return error_; }
  Errc code() const noexcept { return ok() ? Errc::ok : error_.code; }

 private:
  std::optional<T> value_;
  Error error_{};
};

}  // namespace roachlab::protocol
