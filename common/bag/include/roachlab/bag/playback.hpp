// When each recorded message is due in playback, and which topics a playback sends: the rules
// `roachlab bag play` follows, kept here so they are tested without DDS.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <string_view>

namespace roachlab::bag {

// Topics a playback leaves out unless they are asked for by name: a recording never drives the
// robot or resets the simulator by itself.
bool played_by_default(std::string_view topic);

struct PlaybackSettings {
  double rate = 1.0;             // 2: twice as fast
  double start_offset_s = 0;     // skip the recording's first seconds
  std::set<std::string> topics;  // empty: every topic played_by_default
};

// Maps a recording's log times to playback times on the caller's clock. The first message played
// (the first at or after start_offset) is due at `start_ns`; the rest keep their recorded spacing
// divided by the rate.
class PlaybackClock {
 public:
  PlaybackClock(const PlaybackSettings& settings, std::uint64_t first_log_time_ns,
                std::int64_t start_ns);
  // False for a message before the start offset.
  bool in_range(std::uint64_t log_time_ns) const { return log_time_ns >= from_ns_; }
  // The time on the caller's clock at which a message logged at `log_time_ns` is due.
  std::int64_t due_ns(std::uint64_t log_time_ns) const;
  // The topic is sent in this playback.
  bool plays(std::string_view topic) const;

 private:
  PlaybackSettings settings_;
  std::uint64_t from_ns_;
  std::int64_t start_ns_;
};

}  // namespace roachlab::bag
