// The simulator twin in real time: the MuJoCo robot, advanced with the wall clock, behind a
// pseudo-terminal that behaves like the XBee on the host's USB port, and optionally a NatNet
// server that behaves like Motive.
//
// Thread ownership: one loop thread owns the Simulator, the radio emulator and the
// pseudo-terminal; it wakes every millisecond, runs the firmware ticks that are due, moves radio
// bytes both ways, and publishes a ground-truth snapshot. Every public method is safe to call
// from other threads (they read snapshots or post requests to the loop).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "roachlab/io/pseudo_terminal.hpp"
#include "roachlab/sim/simulator.hpp"
#include "roachlab/twin/natnet_server.hpp"
#include "roachlab/twin/robot_radio_emulator.hpp"
#include "roachlab/twin/sim_robot_backend.hpp"

namespace roachlab::twin {

struct TwinSettings {
  sim::SimSettings sim{};
  RadioEmulatorSettings radio{};
  std::string radio_link;  // symlink to the pty slave (e.g. /tmp/roachlab/radio0); "" = none
  std::uint64_t seed = 1;
  sim::StartState start{};
  std::optional<NatnetServerSettings> natnet;  // the OptiTrack emulation, off when empty
};

struct TwinSnapshot {
  sim::GroundTruth truth;
  std::int64_t ticks = 0;
  std::uint32_t run = 0;  // the request id of the last reset (0: the initial run)
  RadioEmulatorStats radio;
  NatnetServerStats natnet;
  std::int64_t overruns = 0;  // stalls longer than 250 ms: that much simulated time was skipped
};

class RealtimeTwin {
 public:
  explicit RealtimeTwin(TwinSettings config);
  ~RealtimeTwin();
  RealtimeTwin(const RealtimeTwin&) = delete;
  RealtimeTwin& operator=(const RealtimeTwin&) = delete;

  void start();
  void stop();

  // Port of the NatNet command socket (0 without the emulation).
  std::uint16_t natnet_command_port() const { return natnet_ ? natnet_->command_port() : 0; }
  // Path the gateway opens (the symlink if configured, else /dev/pts/N).
  std::string radio_device() const;
  TwinSnapshot snapshot() const;
  const TwinSettings& config() const { return config_; }

  // Resets the run (new seed, start pose) at the loop's next iteration.
  void request_reset(std::uint64_t seed, const sim::StartState& start, std::uint32_t run = 0);

  // Called on the loop thread after each millisecond with the fresh snapshot; keep it short.
  void set_tick_observer(std::function<void(const TwinSnapshot&)> observer);

 private:
  void loop();

  TwinSettings config_;
  io::PseudoTerminal pty_;
  std::unique_ptr<sim::Simulator> sim_;
  std::unique_ptr<SimRobotBackend> backend_;
  std::unique_ptr<RobotRadioEmulator> radio_;
  std::unique_ptr<NatnetServer> natnet_;

  mutable std::mutex mutex_;
  TwinSnapshot snapshot_;
  struct Reset {
    std::uint64_t seed;
    sim::StartState start;
    std::uint32_t run;
  };
  std::optional<Reset> pending_reset_;
  std::function<void(const TwinSnapshot&)> observer_;

  std::atomic<bool> running_{false};
  std::thread thread_;
};

}  // namespace roachlab::twin
