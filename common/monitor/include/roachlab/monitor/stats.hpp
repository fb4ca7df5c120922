// Per-topic traffic statistics over a sliding window: rate, inter-arrival jitter, latency
// (reception - source timestamp), deadline misses and liveliness changes. Pure and
// single-threaded: the caller feeds timestamps (the monitor from its readers, the tests
// synthetic ones) and guards the object if several threads touch it.
#pragma once

#include <cstdint>
#include <deque>

#include "roachlab/monitor/qos.hpp"

namespace roachlab::monitor {

struct StatsSummary {
  std::uint64_t total_samples = 0;  // since the statistics started
  std::uint64_t samples = 0;        // received within the window
  // (samples - 1) / (last - first reception) in the window; samples / window with one sample.
  double rate_hz = 0.0;
  // Inter-arrival intervals (reception times) within the window [ms]; NaN without two samples.
  double interval_mean_ms = 0.0;
  double jitter_ms = 0.0;  // standard deviation of the intervals
  double interval_max_ms = 0.0;
  // Latency = reception - source timestamp [ms] (across hosts only as good as the clock sync);
  // NaN without samples.
  double latency_p50_ms = 0.0;
  double latency_p99_ms = 0.0;
  double latency_max_ms = 0.0;
  // Intervals within the window longer than the deadline, plus the open gap since the last
  // sample if it already exceeds it.
  std::uint64_t gaps_over_deadline = 0;
  std::uint64_t deadline_missed = 0;  // DDS requested-deadline-missed events in the window
  std::uint64_t liveliness_lost = 0;  // liveliness changes in the window
  std::uint64_t liveliness_recovered = 0;
  double last_age_ms = 0.0;  // now - newest reception [ms]; NaN if nothing was ever received
  std::int64_t deadline_ns = kInfinite;
  // The deadline is finite and the newest sample is older than it (or none ever came).
  bool deadline_being_missed = false;
};

class TopicStats {
 public:
  // deadline_ns: the period samples are checked against (kInfinite: none). Samples and events
  // older than `keep_ns` before the newest one are forgotten; summaries cover at most that.
  explicit TopicStats(std::int64_t deadline_ns = kInfinite,
                      std::int64_t keep_ns = 60'000'000'000LL);

  void add_sample(std::int64_t source_ns, std::int64_t reception_ns);
  void add_deadline_miss(std::int64_t at_ns);
  void add_liveliness_change(std::int64_t at_ns, bool alive);

  // Statistics of what arrived in (now - window, now].
  StatsSummary summarize(std::int64_t now_ns, std::int64_t window_ns) const;

  std::int64_t deadline_ns() const { return deadline_ns_; }

 private:
  struct Sample {
    std::int64_t reception_ns;
    std::int64_t latency_ns;
  };
  struct Change {
    std::int64_t at_ns;
    bool alive;
  };
  void forget(std::int64_t now_ns);

  std::int64_t deadline_ns_;
  std::int64_t keep_ns_;
  std::uint64_t total_ = 0;
  std::deque<Sample> samples_;
  std::deque<std::int64_t> deadline_misses_;
  std::deque<Change> liveliness_;
};

// Nearest-rank percentile (p in [0, 100]) of `values`, which it sorts; NaN if empty.
double percentile(std::deque<double>& values, double p);

}  // namespace roachlab::monitor
