// The process side of every roachlab executable: flags and config file (CLI11), the DDS flags
// every service shares, the stderr log sink, and SIGINT/SIGTERM handling. Libraries in common/
// never do any of this; a service's main.cpp is a ServiceApp plus the adapter it wires up.
//
//   int main(int argc, char** argv) {
//     roachlab::runtime::ServiceApp app("mocap", "OptiTrack NatNet -> RigidBodyPose");
//     double rate = 120; app.cli().add_option("--rate", rate, "...")->check(CLI::PositiveNumber);
//     if (auto rc = app.parse(argc, argv)) return *rc;
//     return app.run([&] { ...; app.wait_for_stop(); return 0; });
//   }
#pragma once

#include <CLI/CLI.hpp>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "roachlab/dds/participant.hpp"

namespace roachlab::runtime {

// Where the QoS file is looked for when neither --qos-file nor ROACHLAB_QOS_FILE is given.
std::string default_qos_file();
std::string local_host_name();

class ServiceApp {
 public:
  // Installs the SIGINT/SIGTERM handlers and starts the thread that turns them into a stop
  // request. Construct one per process, first thing in main().
  ServiceApp(std::string service, std::string description);
  ~ServiceApp();
  ServiceApp(const ServiceApp&) = delete;
  ServiceApp& operator=(const ServiceApp&) = delete;

  CLI::App& cli() { return cli_; }
  // Log level when --log-level is not given ("info" unless changed before parse()).
  void set_default_log_level(std::string level) { log_level_ = std::move(level); }

  // Parses the command line and the --config file. Returns an exit code to return from main
  // (0 after --help, 2 with a message on stderr for a bad flag or config value), or nullopt to go
  // on. Sets up logging.
  std::optional<int> parse(int argc, char** argv);

  // Runs body(); an exception escaping it is printed as "<service>: error: ..." and gives exit 2
  // for std::invalid_argument (a value given that cannot work: a usage error, like a bad flag)
  // and exit 1 for anything else (a device, the network, a disk).
  int run(const std::function<int()>& body);

  const std::string& service() const { return service_; }
  dds::ParticipantSettings participant_config() const;

  bool stop_requested() const { return stop_.load(); }
  void request_stop();
  void wait_for_stop();
  // Sleeps until `deadline` or until a stop is requested; false if stopped.
  bool sleep_until(std::chrono::steady_clock::time_point deadline);
  bool sleep_for(std::chrono::steady_clock::duration d) {
    return sleep_until(std::chrono::steady_clock::now() + d);
  }

 private:
  void signal_loop();

  std::string service_;
  CLI::App cli_;
  int domain_id_ = 0;
  std::string qos_file_;
  std::string transport_ = "default";
  std::string security_dir_;
  std::string host_;
  std::string log_level_ = "info";

  std::atomic<bool> stop_{false};
  std::atomic<bool> exiting_{false};
  std::mutex mutex_;
  std::condition_variable cv_;
  std::thread signal_thread_;
};

}  // namespace roachlab::runtime
