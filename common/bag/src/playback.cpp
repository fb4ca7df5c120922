#include "roachlab/bag/playback.hpp"

#include <cmath>
#include <stdexcept>

namespace roachlab::bag {

bool played_by_default(std::string_view topic) {
  return topic != "roach/motor_command" && topic != "roach/sim/control";
}

PlaybackClock::PlaybackClock(const PlaybackSettings& settings, std::uint64_t first_log_time_ns,
                             std::int64_t start_ns)
    : settings_(settings), start_ns_(start_ns) {
  if (!(settings.rate > 0) || !std::isfinite(settings.rate))
    throw std::invalid_argument("playback rate must be a positive number");
  if (!(settings.start_offset_s >= 0) || !std::isfinite(settings.start_offset_s))
    throw std::invalid_argument("playback start offset must be zero or more seconds");
  from_ns_ = first_log_time_ns + static_cast<std::uint64_t>(settings.start_offset_s * 1e9);
}

std::int64_t PlaybackClock::due_ns(std::uint64_t log_time_ns) const {
  const double since = static_cast<double>(static_cast<std::int64_t>(log_time_ns - from_ns_));
  return start_ns_ + static_cast<std::int64_t>(std::llround(since / settings_.rate));
}

bool PlaybackClock::plays(std::string_view topic) const {
  if (settings_.topics.empty())
    return played_by_default(topic);
  return settings_.topics.count(std::string(topic)) > 0;
}

}  // namespace roachlab::bag
