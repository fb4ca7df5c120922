// TopicStats with synthetic timestamps: rate, jitter, latency percentiles, deadline gaps and
// events, liveliness changes, and the window edges.
#include "roachlab/monitor/stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace {
using roachlab::monitor::kInfinite;
using roachlab::monitor::TopicStats;
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kS = 1'000'000'000;
constexpr std::int64_t kT0 = 1'700'000'000 * kS;  // an epoch-like origin

TEST(TopicStats, SteadyStreamGivesItsRateNoJitterAndTheLatency) {
  TopicStats s(50 * kMs);
  // 120 Hz for 2 s, 3 ms latency each.
  const std::int64_t period = kS / 120;
  for (int i = 0; i < 240; ++i) {
    const std::int64_t rx = kT0 + i * period;
    s.add_sample(rx - 3 * kMs, rx);
  }
  const std::int64_t now = kT0 + 239 * period + 1 * kMs;
  const auto r = s.summarize(now, 1 * kS);
  EXPECT_EQ(r.total_samples, 240u);
  EXPECT_EQ(r.samples, 120u);  // (now - 1 s, now]
  EXPECT_NEAR(r.rate_hz, 120.0, 0.1);
  EXPECT_NEAR(r.interval_mean_ms, 1000.0 / 120, 1e-3);
  EXPECT_NEAR(r.jitter_ms, 0.0, 1e-3);
  EXPECT_NEAR(r.latency_p50_ms, 3.0, 1e-9);
  EXPECT_NEAR(r.latency_p99_ms, 3.0, 1e-9);
  EXPECT_EQ(r.gaps_over_deadline, 0u);
  EXPECT_FALSE(r.deadline_being_missed);
  EXPECT_NEAR(r.last_age_ms, 1.0, 1e-9);
}

TEST(TopicStats, JitterIsTheStandardDeviationOfTheIntervals) {
  TopicStats s;
  // Intervals alternate 90 ms and 110 ms: mean 100, sd 10.
  std::int64_t rx = kT0;
  for (int i = 0; i < 11; ++i) {
    s.add_sample(rx, rx);
    rx += (i % 2 == 0 ? 90 : 110) * kMs;
  }
  const auto r = s.summarize(kT0 + 1000 * kMs, 10 * kS);
  EXPECT_EQ(r.samples, 11u);
  EXPECT_NEAR(r.interval_mean_ms, 100.0, 1e-9);
  EXPECT_NEAR(r.jitter_ms, 10.0, 1e-6);
  EXPECT_NEAR(r.interval_max_ms, 110.0, 1e-9);
  EXPECT_NEAR(r.rate_hz, 10.0, 1e-9);
}

TEST(TopicStats, LatencyPercentilesByNearestRank) {
  TopicStats s;
  // Latencies 1..100 ms in a scrambled order.
  for (int i = 0; i < 100; ++i) {
    const int lat = (i * 37) % 100 + 1;
    const std::int64_t rx = kT0 + i * 10 * kMs;
    s.add_sample(rx - lat * kMs, rx);
  }
  const auto r = s.summarize(kT0 + 2 * kS, 10 * kS);
  EXPECT_DOUBLE_EQ(r.latency_p50_ms, 50.0);
  EXPECT_DOUBLE_EQ(r.latency_p99_ms, 99.0);
  EXPECT_DOUBLE_EQ(r.latency_max_ms, 100.0);
}

TEST(TopicStats, GapsLongerThanTheDeadlineAreCountedAndTheOpenGapToo) {
  TopicStats s(120 * kMs);
  // 10 Hz with one 300 ms hole, then silence.
  std::int64_t rx = kT0;
  for (int i = 0; i < 10; ++i) {
    s.add_sample(rx, rx);
    rx += (i == 4 ? 300 : 100) * kMs;
  }
  const std::int64_t last = rx - 100 * kMs;
  auto r = s.summarize(last + 50 * kMs, 5 * kS);
  EXPECT_EQ(r.gaps_over_deadline, 1u);
  EXPECT_FALSE(r.deadline_being_missed);
  r = s.summarize(last + 500 * kMs, 5 * kS);
  EXPECT_EQ(r.gaps_over_deadline, 2u);
  EXPECT_TRUE(r.deadline_being_missed);
  EXPECT_NEAR(r.last_age_ms, 500.0, 1e-9);
}

TEST(TopicStats, NoSampleAtAllWithADeadlineIsBeingMissedWithoutOneIsNot) {
  TopicStats with(100 * kMs), without(kInfinite);
  const auto a = with.summarize(kT0, kS);
  const auto b = without.summarize(kT0, kS);
  EXPECT_TRUE(a.deadline_being_missed);
  EXPECT_FALSE(b.deadline_being_missed);
  EXPECT_TRUE(std::isnan(a.last_age_ms));
  EXPECT_TRUE(std::isnan(a.latency_p50_ms));
  EXPECT_TRUE(std::isnan(a.jitter_ms));
  EXPECT_EQ(a.samples, 0u);
  EXPECT_DOUBLE_EQ(a.rate_hz, 0.0);
}

TEST(TopicStats, EventsCountOnlyInsideTheWindow) {
  TopicStats s(100 * kMs);
  s.add_deadline_miss(kT0 + 100 * kMs);
  s.add_deadline_miss(kT0 + 1500 * kMs);
  s.add_deadline_miss(kT0 + 1600 * kMs);
  s.add_liveliness_change(kT0 + 200 * kMs, false);
  s.add_liveliness_change(kT0 + 1700 * kMs, true);
  s.add_liveliness_change(kT0 + 1800 * kMs, false);
  const auto r = s.summarize(kT0 + 2 * kS, 1 * kS);
  EXPECT_EQ(r.deadline_missed, 2u);
  EXPECT_EQ(r.liveliness_recovered, 1u);
  EXPECT_EQ(r.liveliness_lost, 1u);
  const auto all = s.summarize(kT0 + 2 * kS, 10 * kS);
  EXPECT_EQ(all.deadline_missed, 3u);
  EXPECT_EQ(all.liveliness_lost, 2u);
}

TEST(TopicStats, HistoryOlderThanKeepIsForgottenButTheTotalStays) {
  TopicStats s(kInfinite, 1 * kS);
  for (int i = 0; i < 30; ++i)
    s.add_sample(kT0 + i * 100 * kMs, kT0 + i * 100 * kMs);
  const auto r = s.summarize(kT0 + 3 * kS, 60 * kS);
  EXPECT_EQ(r.total_samples, 30u);
  EXPECT_LE(r.samples, 11u);  // only the last second is kept
  EXPECT_GE(r.samples, 10u);
}

TEST(TopicStats, OneSampleGivesCountOverWindowAndNegativeLatencyIsKept) {
  TopicStats s;
  // A writer whose clock is 2 ms ahead: the latency is negative, not clamped (clock skew shows).
  s.add_sample(kT0 + 2 * kMs, kT0);
  const auto r = s.summarize(kT0 + 1 * kMs, 2 * kS);
  EXPECT_DOUBLE_EQ(r.rate_hz, 0.5);
  EXPECT_DOUBLE_EQ(r.latency_p50_ms, -2.0);
}

}  // namespace
