#include "roachlab/protocol/result.hpp"

namespace roachlab::protocol {

const char* errc_name(Errc code) noexcept {
  switch (code) {
    case Errc::ok:
      return "ok";
    case Errc::truncated:
      return "truncated";
    case Errc::trailing_bytes:
      return "trailing_bytes";
    case Errc::bad_length:
      return "bad_length";
    case Errc::bad_count:
      return "bad_count";
    case Errc::count_too_large:
      return "count_too_large";
    case Errc::unterminated_string:
      return "unterminated_string";
    case Errc::string_too_long:
      return "string_too_long";
    case Errc::unknown_type:
      return "unknown_type";
    case Errc::wrong_type:
      return "wrong_type";
    case Errc::bad_checksum:
      return "bad_checksum";
    case Errc::bad_start_byte:
      return "bad_start_byte";
    case Errc::bad_escape:
      return "bad_escape";
    case Errc::payload_too_large:
      return "payload_too_large";
    case Errc::unsupported_version:
      return "unsupported_version";
    case Errc::unsupported_dataset:
      return "unsupported_dataset";
    case Errc::section_size_mismatch:
      return "section_size_mismatch";
    case Errc::invalid_argument:
      return "invalid_argument";
  }
  return "unknown_error";
}

std::string Error::to_string() const {
  std::string s = errc_name(code);
  s += " at byte ";
  s += std::to_string(offset);
  if (context != nullptr && *context != '\0') {
    s += " (";
    s += context;
    s += ')';
  }
  return s;
}

}  // namespace roachlab::protocol
