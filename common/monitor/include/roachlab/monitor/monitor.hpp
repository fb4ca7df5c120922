// The DDS monitor: one participant (created through common/dds like every service's, so it takes
// the same transport / discovery path) with a discovery listener feeding a DiscoveryGraph, and a
// typed reader per selected topic with that topic's role's reader QoS, so it sees deadline and
// liveliness events exactly as a real subscriber does. No process-level I/O: `roachlab monitor`
// prints what this returns.
//
//   monitor::MonitorSettings cfg;  cfg.participant = app.participant_config();
//   monitor::Monitor mon(cfg);  // subscribes to every roachlab topic
//   ... wait ...
//   for (const auto& t : mon.report(wall_now_ns(), 2'000'000'000)) ...
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "roachlab/dds/participant.hpp"
#include "roachlab/monitor/graph.hpp"
#include "roachlab/monitor/json.hpp"
#include "roachlab/monitor/stats.hpp"

namespace roachlab::monitor {

// Service name of the monitor's participant (monitor@host); other monitors are left out of the
// health checks by it.
inline constexpr const char* kMonitorService = "monitor";

// A sample as JSON: called on the DDS listener thread of the topic's reader.
using SampleHook = std::function<void(const std::string& topic, const dds::SampleMeta& meta,
                                      const std::string& json)>;

struct MonitorSettings {
  dds::ParticipantSettings participant;  // its service is replaced by kMonitorService
  // Topics to subscribe to (names from dds::kAllTopics); empty: all of them. subscribe = false:
  // discovery only (participants / topics listings).
  std::vector<std::string> topics;
  bool subscribe = true;
  std::int64_t keep_ns = 60'000'000'000LL;  // statistics history
  SampleHook on_sample;                     // set: every sample is encoded and handed to it
  JsonSettings json;
};

// Per-topic view: discovery plus, for subscribed topics, the statistics.
struct TopicReport {
  std::string topic;
  std::string type;         // roachlab's type name, or the discovered one for a foreign topic
  std::string role;         // QoS role ("" for a foreign topic)
  bool known = false;       // one of dds::kAllTopics
  bool subscribed = false;  // the monitor has a reader on it
  int writers = 0;          // discovered, other monitors left out
  int readers = 0;
  std::int64_t oldest_writer_ns = 0;      // discovery time of the longest-known writer (0: none)
  std::int32_t matched_writers = 0;       // matched with the monitor's reader
  std::int32_t alive_writers = 0;         // alive by liveliness (monitor's reader)
  std::uint64_t incompatible_events = 0;  // requested-incompatible-QoS events of its reader
  StatsSummary stats;                     // subscribed topics only
};

struct HealthOptions {
  std::vector<std::string> expect;  // topics that must have a live writer
  std::vector<std::string> ignore;  // topics left out of every check
  // A writer known for less than this (plus the deadline) has not missed its deadline yet.
  std::int64_t grace_ns = 500'000'000;
};

struct HealthProblem {
  std::string topic;
  std::string kind;  // "deadline", "no-writer", "incompatible-qos"
  std::string detail;
};

// Pure: what is wrong with the system. A problem when (deadline) a topic with a finite deadline
// has writers and its newest sample is older than the deadline (or none came since the writer
// was discovered); (no-writer) a topic with a finite deadline is read by someone, or is in
// `expect`, and has no writer; (incompatible-qos) a writer/reader pair cannot match.
std::vector<HealthProblem> assess_health(const std::vector<TopicReport>& topics,
                                         const std::vector<QosMismatch>& mismatches,
                                         std::int64_t now_ns, const HealthOptions& options);

class Monitor {
 public:
  // Throws dds::DdsError (bad QoS file, transport) or std::invalid_argument (unknown topic).
  explicit Monitor(MonitorSettings config);
  ~Monitor();
  Monitor(const Monitor&) = delete;
  Monitor& operator=(const Monitor&) = delete;

  const std::string& name() const;
  const DiscoveryGraph& graph() const;
  // Every pair that cannot match, other monitors' readers included.
  std::vector<QosMismatch> incompatible() const;
  // Every roachlab topic, then any other discovered topic, with stats over (now - window, now].
  std::vector<TopicReport> report(std::int64_t now_ns, std::int64_t window_ns) const;
  // Is this participant a roachlab monitor (by its roachlab.service property)?
  static bool is_monitor(const ParticipantInfo& p);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace roachlab::monitor
