#include "roachlab/twin/realtime_twin.hpp"

#include <vector>

namespace roachlab::twin {

RealtimeTwin::RealtimeTwin(TwinSettings config)
    : config_(std::move(config)),
      pty_(config_.radio_link),
      sim_(std::make_unique<sim::Simulator>(config_.sim)) {
  sim_->reset(config_.seed, config_.start);
  backend_ = std::make_unique<SimRobotBackend>(*sim_);
  radio_ = std::make_unique<RobotRadioEmulator>(*backend_, config_.radio);
  if (config_.natnet)
    natnet_ = std::make_unique<NatnetServer>(*config_.natnet);
  snapshot_.truth = sim_->ground_truth();
}

RealtimeTwin::~RealtimeTwin() {
  stop();
}

void RealtimeTwin::start() {
  if (running_.exchange(true))
    return;
  thread_ = std::thread([this] { loop(); });
}

void RealtimeTwin::stop() {
  running_ = false;
  if (thread_.joinable())
    thread_.join();
}

std::string RealtimeTwin::radio_device() const {
  return pty_.link_path().empty() ? pty_.slave_path() : pty_.link_path();
}

TwinSnapshot RealtimeTwin::snapshot() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return snapshot_;
}

void RealtimeTwin::request_reset(std::uint64_t seed, const sim::StartState& start,
                                 std::uint32_t run) {
  std::lock_guard<std::mutex> lock(mutex_);
  pending_reset_ = Reset{seed, start, run};
}

void RealtimeTwin::set_tick_observer(std::function<void(const TwinSnapshot&)> observer) {
  std::lock_guard<std::mutex> lock(mutex_);
  observer_ = std::move(observer);
}

void RealtimeTwin::loop() {
  using Clock = std::chrono::steady_clock;
  constexpr auto kTick = std::chrono::milliseconds(1);
  constexpr std::int64_t kMaxCatchUpTicks = 250;
  auto origin = Clock::now();
  std::int64_t origin_ticks = sim_->ticks();
  std::int64_t overruns = 0;
  std::uint8_t buf[1024];
  auto next = origin;
  while (running_) {
    std::optional<Reset> reset;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reset.swap(pending_reset_);
    }
    if (reset) {
      sim_->reset(reset->seed, reset->start);
      backend_->stop_motors();  // a new run starts at rest, as after power-up
      origin = Clock::now();
      origin_ticks = sim_->ticks();
      next = origin;
    }
    const auto now = Clock::now();
    // Firmware ticks due by now. After a scheduling stall the loop catches up (the model runs
    // ~40-90x real time); only a stall beyond kMaxCatchUp is dropped and counted as an overrun.
    const std::int64_t due =
        origin_ticks + std::chrono::duration_cast<std::chrono::milliseconds>(now - origin).count();
    std::int64_t behind = due - sim_->ticks();
    if (behind > kMaxCatchUpTicks) {
      ++overruns;
      origin_ticks -= behind - kMaxCatchUpTicks;
      behind = kMaxCatchUpTicks;
    }
    if (behind > 0)
      sim_->advance_ticks(behind);

    // Radio: host bytes in (they act from the next tick), due replies out.
    for (int reads = 0; reads < 8; ++reads) {
      const std::size_t n = pty_.read_some(buf, sizeof(buf), std::chrono::milliseconds(0));
      if (n == 0)
        break;
      radio_->receive(buf, n, now);
    }
    const auto out = radio_->take_due(now);
    if (!out.empty())
      pty_.write_all(out.data(), out.size());

    const sim::GroundTruth truth = sim_->ground_truth();
    if (natnet_) {
      natnet_->poll(now);
      natnet_->maybe_send_frame(truth, now);
    }

    std::function<void(const TwinSnapshot&)> observer;
    TwinSnapshot snap;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      // The run number changes together with the state: a reader never sees the new run's
      // number with the previous run's pose.
      if (reset)
        snapshot_.run = reset->run;
      snapshot_.truth = truth;
      if (natnet_)
        snapshot_.natnet = natnet_->stats();
      snapshot_.ticks = sim_->ticks();
      snapshot_.radio = radio_->stats();
      snapshot_.overruns = overruns;
      observer = observer_;
      if (observer)
        snap = snapshot_;
    }
    if (observer)
      observer(snap);

    next += kTick;
    if (next < Clock::now() - std::chrono::milliseconds(50))
      next = Clock::now();
    std::this_thread::sleep_until(next);
  }
}

}  // namespace roachlab::twin
