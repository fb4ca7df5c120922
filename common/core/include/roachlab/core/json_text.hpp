// JSON string literals (RFC 8259): quotes, backslash, the short escapes and \u00XX for the other
// control characters; bytes >= 0x20 pass through (UTF-8 stays UTF-8). Shared by every JSON
// writer of the project (data set metadata, the monitor's echo).
#pragma once

#include <string>
#include <string_view>

namespace roachlab {

// Appends s as a quoted, escaped JSON string.
void append_json_string(std::string& out, std::string_view s);

inline std::string json_string(std::string_view s) {
  std::string out;
  append_json_string(out, s);
  return out;
}

// A JSON number with `significant` digits (%.*g); null when v is not finite (JSON has no NaN).
std::string json_number(double v, int significant = 17);

}  // namespace roachlab
