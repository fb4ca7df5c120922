#include "roachlab/monitor/stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace roachlab::monitor {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}

double percentile(std::deque<double>& values, double p) {
  if (values.empty())
    return kNaN;
  std::sort(values.begin(), values.end());
  const double rank = std::ceil(p / 100.0 * static_cast<double>(values.size()));
  const std::size_t index =
      rank < 1.0 ? 0 : std::min(values.size() - 1, static_cast<std::size_t>(rank) - 1);
  return values[index];
}

TopicStats::TopicStats(std::int64_t deadline_ns, std::int64_t keep_ns)
    : deadline_ns_(deadline_ns), keep_ns_(keep_ns) {}

void TopicStats::forget(std::int64_t now_ns) {
  const std::int64_t horizon = now_ns - keep_ns_;
  while (!samples_.empty() && samples_.front().reception_ns < horizon)
    samples_.pop_front();
  while (!deadline_misses_.empty() && deadline_misses_.front() < horizon)
    deadline_misses_.pop_front();
  while (!liveliness_.empty() && liveliness_.front().at_ns < horizon)
    liveliness_.pop_front();
}

void TopicStats::add_sample(std::int64_t source_ns, std::int64_t reception_ns) {
  ++total_;
  samples_.push_back({reception_ns, reception_ns - source_ns});
  forget(reception_ns);
}

void TopicStats::add_deadline_miss(std::int64_t at_ns) {
  deadline_misses_.push_back(at_ns);
  forget(at_ns);
}

void TopicStats::add_liveliness_change(std::int64_t at_ns, bool alive) {
  liveliness_.push_back({at_ns, alive});
  forget(at_ns);
}

StatsSummary TopicStats::summarize(std::int64_t now_ns, std::int64_t window_ns) const {
  StatsSummary s;
  s.total_samples = total_;
  s.deadline_ns = deadline_ns_;
  const std::int64_t from = now_ns - window_ns;
  std::deque<double> latencies;
  double sum = 0.0, sum_sq = 0.0, max_interval = 0.0;
  std::size_t intervals = 0;
  std::int64_t first = 0, prev = 0;
  bool have_prev = false;
  for (const auto& x : samples_) {
    if (x.reception_ns <= from || x.reception_ns > now_ns)
      continue;
    latencies.push_back(static_cast<double>(x.latency_ns) * 1e-6);
    if (!have_prev) {
      first = x.reception_ns;
    } else {
      const std::int64_t gap = x.reception_ns - prev;
      const double ms = static_cast<double>(gap) * 1e-6;
      sum += ms;
      sum_sq += ms * ms;
      max_interval = std::max(max_interval, ms);
      ++intervals;
      if (deadline_ns_ != kInfinite && gap > deadline_ns_)
        ++s.gaps_over_deadline;
    }
    prev = x.reception_ns;
    have_prev = true;
  }
  s.samples = latencies.size();
  if (s.samples >= 2 && prev > first) {
    s.rate_hz = static_cast<double>(s.samples - 1) / (static_cast<double>(prev - first) * 1e-9);
  } else {
    s.rate_hz = static_cast<double>(s.samples) / (static_cast<double>(window_ns) * 1e-9);
  }
  if (intervals > 0) {
    const double n = static_cast<double>(intervals);
    s.interval_mean_ms = sum / n;
    s.jitter_ms = std::sqrt(std::max(0.0, sum_sq / n - s.interval_mean_ms * s.interval_mean_ms));
    s.interval_max_ms = max_interval;
  } else {
    s.interval_mean_ms = s.jitter_ms = s.interval_max_ms = kNaN;
  }
  if (!latencies.empty()) {
    s.latency_max_ms = *std::max_element(latencies.begin(), latencies.end());
    s.latency_p50_ms = percentile(latencies, 50.0);
    s.latency_p99_ms = percentile(latencies, 99.0);
  } else {
    s.latency_p50_ms = s.latency_p99_ms = s.latency_max_ms = kNaN;
  }
  for (std::int64_t t : deadline_misses_) {
    if (t > from && t <= now_ns)
      ++s.deadline_missed;
  }
  for (const auto& c : liveliness_) {
    if (c.at_ns > from && c.at_ns <= now_ns)
      ++(c.alive ? s.liveliness_recovered : s.liveliness_lost);
  }
  // The newest sample at or before now (samples are appended in reception order).
  const Sample* newest = nullptr;
  for (auto it = samples_.rbegin(); it != samples_.rend(); ++it) {
    if (it->reception_ns <= now_ns) {
      newest = &*it;
      break;
    }
  }
  if (newest == nullptr) {
    s.last_age_ms = kNaN;
    s.deadline_being_missed = deadline_ns_ != kInfinite;
  } else {
    const std::int64_t age = now_ns - newest->reception_ns;
    s.last_age_ms = static_cast<double>(age) * 1e-6;
    if (deadline_ns_ != kInfinite && age > deadline_ns_) {
      s.deadline_being_missed = true;
      ++s.gaps_over_deadline;
    }
  }
  return s;
}

}  // namespace roachlab::monitor
