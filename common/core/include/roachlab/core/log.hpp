// Logging for libraries: they never print, they hand a line to the process's sink. A service sets
// the sink (services/runtime does: stderr with level, time and service name); tests may capture.
#pragma once

#include <functional>
#include <sstream>
#include <string>
#include <string_view>

namespace roachlab::log {

enum class Level { kDebug = 0, kInfo = 1, kWarn = 2, kError = 3, kOff = 4 };

using Sink = std::function<void(Level, std::string_view message)>;

// Replaces the sink (thread-safe). An empty sink drops every line (the default for libraries).
void set_sink(Sink sink);
void set_level(Level level);
Level level();
bool enabled(Level level);
void write(Level level, std::string_view message);

// Parses "debug", "info", "warn", "error", "off"; returns false on anything else.
bool parse_level(std::string_view text, Level& out);
std::string_view level_name(Level level);

namespace detail {
template <class... Args>
std::string concat(const Args&... args) {
  std::ostringstream out;
  (out << ... << args);
  return out.str();
}
}  // namespace detail

template <class... Args>
void debug(const Args&... args) {
  if (enabled(Level::kDebug))
    write(Level::kDebug, detail::concat(args...));
}
template <class... Args>
void info(const Args&... args) {
  if (enabled(Level::kInfo))
    write(Level::kInfo, detail::concat(args...));
}
template <class... Args>
void warn(const Args&... args) {
  if (enabled(Level::kWarn))
    write(Level::kWarn, detail::concat(args...));
}
template <class... Args>
void error(const Args&... args) {
  if (enabled(Level::kError))
    write(Level::kError, detail::concat(args...));
}

}  // namespace roachlab::log
