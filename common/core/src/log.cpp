#include "roachlab/core/log.hpp"

#include <atomic>
#include <memory>
#include <mutex>

namespace roachlab::log {
namespace {
std::mutex g_mutex;
std::shared_ptr<const Sink> g_sink;  // guarded by g_mutex
std::atomic<int> g_level{static_cast<int>(Level::kInfo)};
}  // namespace

void set_sink(Sink sink) {
  auto next = sink ? std::make_shared<const Sink>(std::move(sink)) : nullptr;
  std::lock_guard<std::mutex> lock(g_mutex);
  g_sink = std::move(next);
}

void set_level(Level lvl) {
  g_level.store(static_cast<int>(lvl));
}
Level level() {
  return static_cast<Level>(g_level.load());
}
bool enabled(Level lvl) {
  return static_cast<int>(lvl) >= g_level.load();
}

void write(Level lvl, std::string_view message) {
  std::shared_ptr<const Sink> sink;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    sink = g_sink;
  }
  if (sink)
    (*sink)(lvl, message);
}

bool parse_level(std::string_view text, Level& out) {
  for (Level candidate : {Level::kDebug, Level::kInfo, Level::kWarn, Level::kError, Level::kOff}) {
    if (text == level_name(candidate)) {
      out = candidate;
      return true;
    }
  }
  return false;
}

std::string_view level_name(Level lvl) {
  switch (lvl) {
    case Level::kDebug:
      return "debug";
    case Level::kInfo:
      return "info";
    case Level::kWarn:
      return "warn";
    case Level::kError:
      return "error";
    case Level::kOff:
      return "off";
  }
  return "?";
}

}  // namespace roachlab::log
