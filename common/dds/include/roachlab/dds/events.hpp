// DDS status events of one endpoint, counted, and handed to the owning service's callback.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

namespace roachlab::dds {

enum class EventKind {
  kMatched,         // a remote endpoint matched (writer<->reader)
  kUnmatched,       // a matched remote endpoint went away
  kDeadlineMissed,  // writer: offered deadline missed; reader: requested deadline missed
  kLivelinessLost,  // writer: this writer lost liveliness; reader: a writer stopped being alive
  kLivelinessRecovered,  // reader: a writer became alive (again)
  kIncompatibleQos,      // a remote endpoint on the topic has QoS we cannot match
  kSampleLost,           // reader: a sample never arrived (best effort gaps, history overflow)
  kSampleRejected,       // reader: a sample was rejected (resource limits)
};

const char* event_name(EventKind kind);

struct Event {
  EventKind kind;
  bool is_writer;          // event on one of our writers (else one of our readers)
  std::string topic;       // topic name
  std::string detail;      // human-readable extra (e.g. the incompatible policy)
  std::int64_t total = 0;  // DDS total count for this status after the event
};

using EventCallback = std::function<void(const Event&)>;

// Counters of one endpoint (atomics: listeners run on DDS threads).
struct EndpointCounters {
  std::atomic<std::uint64_t> matched{0};
  std::atomic<std::uint64_t> unmatched{0};
  std::atomic<std::int32_t> current_matches{0};
  // Deadline misses while a writer is matched and alive (a writer that left is not a miss).
  std::atomic<std::uint64_t> deadline_missed{0};
  std::atomic<std::uint64_t> liveliness_lost{0};
  std::atomic<std::uint64_t> liveliness_recovered{0};
  std::atomic<std::int32_t> alive_writers{0};  // reader only
  std::atomic<std::uint64_t> incompatible_qos{0};
  std::atomic<std::uint64_t> samples_lost{0};
  std::atomic<std::uint64_t> samples_rejected{0};
  std::atomic<std::uint64_t> samples{0};         // written (writer) or taken (reader)
  std::atomic<std::uint64_t> write_failures{0};  // writer only
};

}  // namespace roachlab::dds
