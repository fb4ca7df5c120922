#include "roachlab/runtime/service_app.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <iostream>
#include <stdexcept>

#include "roachlab/core/log.hpp"
#include "roachlab/runtime/cli_checks.hpp"

namespace roachlab::runtime {

std::string default_qos_file() {
  if (const char* env = std::getenv("ROACHLAB_QOS_FILE"); env != nullptr && *env != '\0') {
    return env;
  }
  return ROACHLAB_DEFAULT_QOS_FILE;
}

std::string local_host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof(buf) - 1) != 0 || buf[0] == '\0')
    return "localhost";
  return buf;
}

namespace {
// Signals are turned into bytes on a pipe by an async-signal-safe handler, and a dedicated thread
// reads the pipe. This works whichever thread the kernel delivers the signal to (libraries may
// start threads before main() that do not inherit any signal mask).
int g_signal_pipe[2] = {-1, -1};

extern "C" void on_stop_signal(int sig) {
  const unsigned char byte = static_cast<unsigned char>(sig);
  const ssize_t ignored = write(g_signal_pipe[1], &byte, 1);
  (void)ignored;
}

void install_stderr_sink(const std::string& who) {
  log::set_sink([who](log::Level level, std::string_view message) {
    timespec ts{};
    clock_gettime(CLOCK_REALTIME, &ts);
    std::tm tm{};
    gmtime_r(&ts.tv_sec, &tm);
    char stamp[32];
    std::snprintf(stamp, sizeof(stamp), "%02d:%02d:%02d.%03ld", tm.tm_hour, tm.tm_min, tm.tm_sec,
                  ts.tv_nsec / 1'000'000);
    std::string line;
    line.reserve(message.size() + 64);
    line.append(stamp).append(" ").append(who).append(" ");
    line.append(log::level_name(level)).append(": ").append(message).append("\n");
    std::fwrite(line.data(), 1, line.size(), stderr);
  });
}
}  // namespace

ServiceApp::ServiceApp(std::string service, std::string description)
    : service_(std::move(service)), cli_(std::move(description), service_) {
  if (g_signal_pipe[0] < 0 && pipe2(g_signal_pipe, O_CLOEXEC) != 0) {
    throw std::runtime_error("cannot create the signal pipe");
  }
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  signal_thread_ = std::thread([this] { signal_loop(); });

  host_ = local_host_name();
  qos_file_ = default_qos_file();
  cli_.set_config("--config", "", "Read flags from a TOML/INI file (keys are flag names)");
  cli_.allow_config_extras(false);
  cli_.fallthrough();  // `roachlab drive --domain 3` as well as `roachlab --domain 3 drive`
  cli_.add_option("--domain", domain_id_, "DDS domain id (env ROACHLAB_DOMAIN)")
      ->envname("ROACHLAB_DOMAIN")
      ->check(roachlab::cli_checks::Range(0, 232))
      ->capture_default_str();
  cli_.add_option("--qos-file", qos_file_, "Fast DDS QoS XML file (env ROACHLAB_QOS_FILE)")
      ->check(CLI::ExistingFile)
      ->capture_default_str();
  cli_.add_option("--transport", transport_,
                  "DDS transport: default (shared memory + UDP), udp, loopback (127.0.0.1 only) or "
                  "shm (env ROACHLAB_TRANSPORT)")
      ->envname("ROACHLAB_TRANSPORT")
      ->check(CLI::IsMember({"default", "udp", "loopback", "shm"}))
      ->capture_default_str();
  cli_.add_option("--security", security_dir_,
                  "DDS Security bundle folder of this participant's identity, made by "
                  "deploy/security (env ROACHLAB_SECURITY; empty: security off)")
      ->envname("ROACHLAB_SECURITY")
      ->check(CLI::ExistingDirectory);
  cli_.add_option("--host-name", host_, "Host name used in the participant name service@host")
      ->capture_default_str();
  cli_.add_option("--log-level", log_level_, "debug, info, warn, error or off")
      ->check(CLI::IsMember({"debug", "info", "warn", "error", "off"}))
      ->capture_default_str();
}

ServiceApp::~ServiceApp() {
  exiting_ = true;
  if (signal_thread_.joinable()) {
    const unsigned char wake = 0;
    const ssize_t ignored = write(g_signal_pipe[1], &wake, 1);
    (void)ignored;
    signal_thread_.join();
  }
}

void ServiceApp::signal_loop() {
  while (true) {
    unsigned char sig = 0;
    const ssize_t n = read(g_signal_pipe[0], &sig, 1);
    if (n < 0 && errno == EINTR)
      continue;
    if (n <= 0 || exiting_)
      return;
    log::info("received ", sig == SIGINT ? "SIGINT" : "SIGTERM", ", stopping");
    request_stop();
  }
}

std::optional<int> ServiceApp::parse(int argc, char** argv) {
  try {
    cli_.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = cli_.exit(e);  // prints help (rc 0) or "error message + --help hint"
    return rc == 0 ? 0 : 2;
  }
  log::Level level = log::Level::kInfo;
  log::parse_level(log_level_, level);
  log::set_level(level);
  install_stderr_sink(service_ + "@" + host_);
  return std::nullopt;
}

int ServiceApp::run(const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::invalid_argument& e) {
    // A value given on the command line, in the config file or in a file it names that cannot
    // work: a usage error, as a bad flag is in parse().
    std::cerr << service_ << ": error: " << e.what() << std::endl;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << service_ << ": error: " << e.what() << std::endl;
    return 1;
  }
}

dds::ParticipantSettings ServiceApp::participant_config() const {
  dds::ParticipantSettings cfg;
  cfg.service = service_;
  cfg.host = host_;
  cfg.domain_id = domain_id_;
  cfg.qos_file = qos_file_;
  cfg.transport = transport_;
  cfg.security_dir = security_dir_;
  return cfg;
}

void ServiceApp::request_stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  cv_.notify_all();
}

void ServiceApp::wait_for_stop() {
  std::unique_lock<std::mutex> lock(mutex_);
  cv_.wait(lock, [this] { return stop_.load(); });
}

bool ServiceApp::sleep_until(std::chrono::steady_clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(mutex_);
  return !cv_.wait_until(lock, deadline, [this] { return stop_.load(); });
}

}  // namespace roachlab::runtime
