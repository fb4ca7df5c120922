// roachlab: the one command-line entry point for the lab's tools, `roachlab <verb> ...`, the way
// `ros2 <verb>` works. Services are separate executables; verbs are tools a person runs.
#include <chrono>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>

#include "learning_verbs.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/dds/describe.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/dds/status_reporter.hpp"
#include "roachlab/runtime/cli_checks.hpp"
#include "roachlab/runtime/service_app.hpp"

namespace {

int topics(const roachlab::runtime::ServiceApp& app, bool markdown) {
  // The profiles are read through a participant on the shared-memory transport: nothing is sent.
  auto cfg = app.participant_config();
  cfg.transport = "shm";
  roachlab::dds::Participant participant(cfg);
  if (markdown) {
    std::cout << "| topic | type | QoS role | writer QoS |\n|---|---|---|---|\n";
  }
  for (const auto& r : roachlab::dds::kAllTopics) {
    const std::string qos = roachlab::dds::describe(participant.writer_qos(r.role));
    if (markdown) {
      std::cout << "| `" << r.name << "` | `" << r.type << "` | `" << r.role << "` | " << qos
                << " |\n";
    } else {
      std::cout << r.name << "\n  type " << r.type << "\n  role " << r.role << "\n  qos  " << qos
                << "\n";
    }
  }
  return 0;
}

int qos(const roachlab::runtime::ServiceApp& app, const std::string& role) {
  auto cfg = app.participant_config();
  cfg.transport = "shm";
  roachlab::dds::Participant participant(cfg);
  const std::string writer = roachlab::dds::describe(participant.writer_qos(role));
  const std::string reader = roachlab::dds::describe(participant.reader_qos(role));
  std::cout << role << ".writer: " << writer << "\n" << role << ".reader: " << reader << "\n";
  return 0;
}

struct DriveOptions {
  double left_hz = 5.0, right_hz = 5.0;
  double rate_hz = 10.0;
  double duration_s = 5.0;
  int expiry_ms = 200;
  int robot_id = 1;
  int wait_ms = 5000;
};

// Publishes a constant MotorCommand at rate_hz (each with an expiry), then a stop command. A lab
// tool for checking the radio link and gait by hand.
int drive(roachlab::runtime::ServiceApp& app, const DriveOptions& o) {
  roachlab::dds::Participant participant(app.participant_config());
  auto writer = participant.create_writer(roachlab::dds::topics::kMotorCommand);
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::milliseconds(o.wait_ms);
  while (writer->matched() == 0 && std::chrono::steady_clock::now() < give_up &&
         !app.stop_requested()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (writer->matched() == 0) {
    std::cerr << "roachlab drive: no radio_gateway is subscribed to "
              << roachlab::dds::topics::kMotorCommand.name << " (waited " << o.wait_ms << " ms)\n";
    return 3;
  }
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(1.0 / o.rate_hz));
  const auto end = std::chrono::steady_clock::now() +
                   std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(o.duration_s));
  roach::MotorCommand c;
  c.robot_id(static_cast<std::uint16_t>(o.robot_id));
  c.mode(roach::DRIVE_VELOCITY);
  c.left_rate_hz(static_cast<float>(o.left_hz));
  c.right_rate_hz(static_cast<float>(o.right_hz));
  c.source(participant.name());
  std::uint32_t seq = 0;
  auto next = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() < end && !app.stop_requested()) {
    c.sequence_number(seq++);
    c.issue_time_ns(roachlab::wall_now_ns());
    c.expiry_time_ns(c.issue_time_ns() + static_cast<std::int64_t>(o.expiry_ms) * 1'000'000);
    writer->write(c);
    next += period;
    app.sleep_until(next);
  }
  c.sequence_number(seq++);
  c.mode(roach::DRIVE_STOP);
  c.issue_time_ns(roachlab::wall_now_ns());
  c.expiry_time_ns(c.issue_time_ns() + static_cast<std::int64_t>(o.expiry_ms) * 1'000'000);
  writer->write(c);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let the reliable stop arrive
  std::cout << "sent " << seq << " commands\n";
  return 0;
}

// Collects every service's latched ServiceStatus for `wait_ms` and prints one line each (with
// --counters, every counter too). Exit code 0 when every service reported is running or in
// failsafe by design, 1 when any is degraded or in error, 2 when none answered.
int status(roachlab::runtime::ServiceApp& app, int wait_ms, bool counters) {
  roachlab::dds::Participant participant(app.participant_config());
  std::mutex m;
  std::map<std::string, roach::ServiceStatus> latest;
  auto reader = participant.create_reader(
      roachlab::dds::topics::kServiceStatus,
      [&](const roach::ServiceStatus& s, const roachlab::dds::SampleMeta&) {
        std::lock_guard<std::mutex> lock(m);
        latest[std::string(s.service())] = s;
      });
  app.sleep_for(std::chrono::milliseconds(wait_ms));
  std::lock_guard<std::mutex> lock(m);
  if (latest.empty()) {
    std::cout << "no service answered on domain " << participant.domain_id() << " within "
              << wait_ms << " ms\n";
    return 2;
  }
  int rc = 0;
  const std::int64_t now = roachlab::wall_now_ns();
  for (const auto& [name, s] : latest) {
    const double age = (now - s.stamp_ns()) * 1e-9;
    std::cout << name << "  " << roachlab::dds::service_state_name(s.state()) << "  pid " << s.pid()
              << "  (" << age << " s ago)";
    if (!std::string(s.last_error()).empty())
      std::cout << "  last: " << s.last_error();
    std::cout << "\n";
    if (counters) {
      for (const auto& c : s.counters())
        std::cout << "    " << c.name() << " = " << c.value() << "\n";
    }
    if (s.state() == roach::SERVICE_DEGRADED || s.state() == roach::SERVICE_ERROR)
      rc = 1;
  }
  return rc;
}

}  // namespace

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("roachlab", "roachlab: lab tools for the VelociRoACH stack");
  auto& cli = app.cli();
  cli.require_subcommand(1);

  bool markdown = false;
  auto* topics_cmd = cli.add_subcommand("topics", "List every topic with its type and QoS role");
  topics_cmd->add_flag("--markdown", markdown, "Print a Markdown table (as in docs/topics.md)");

  std::string role;
  auto* qos_cmd = cli.add_subcommand("qos", "Show the writer and reader QoS of a role");
  qos_cmd->add_option("role", role, "QoS role, e.g. control_command")->required();

  auto* version_cmd = cli.add_subcommand("version", "Print the roachlab version");

  int status_wait_ms = 1500;
  bool status_counters = false;
  auto* status_cmd = cli.add_subcommand(
      "status", "Print every service's state (exit 1 if any is degraded or in error)");
  status_cmd->add_option("--wait-ms", status_wait_ms, "Listen this long for services")
      ->check(roachlab::cli_checks::Range(100, 60000))
      ->capture_default_str();
  status_cmd->add_flag("--counters", status_counters, "Print every counter too");

  DriveOptions drive_opts;
  auto* drive_cmd = cli.add_subcommand(
      "drive",
      "Publish a constant leg-rate command for a while, then stop (checks the radio link)");
  drive_cmd->add_option("--left", drive_opts.left_hz, "Left leg rate [rev/s]")
      ->check(roachlab::cli_checks::Range(-15.0, 15.0))
      ->capture_default_str();
  drive_cmd->add_option("--right", drive_opts.right_hz, "Right leg rate [rev/s]")
      ->check(roachlab::cli_checks::Range(-15.0, 15.0))
      ->capture_default_str();
  drive_cmd->add_option("--rate", drive_opts.rate_hz, "Command rate [Hz]")
      ->check(roachlab::cli_checks::Range(1.0, 100.0))
      ->capture_default_str();
  drive_cmd->add_option("--duration", drive_opts.duration_s, "How long to drive [s]")
      ->check(roachlab::cli_checks::Range(0.0, 3600.0))
      ->capture_default_str();
  drive_cmd->add_option("--expiry-ms", drive_opts.expiry_ms, "Each command's expiry after issue")
      ->check(roachlab::cli_checks::Range(10, 2000))
      ->capture_default_str();
  drive_cmd->add_option("--robot-id", drive_opts.robot_id, "Robot radio address")
      ->check(roachlab::cli_checks::Range(0, 0xFFFE))
      ->capture_default_str();
  drive_cmd->add_option("--wait-ms", drive_opts.wait_ms, "Wait this long for a gateway")
      ->capture_default_str();

  std::vector<roachlab::cli::Verb> verbs;
  roachlab::cli::add_learning_verbs(cli, verbs);
  roachlab::cli::add_experiments_verb(cli, verbs);
  roachlab::cli::add_record_verb(cli, app, verbs);
  roachlab::cli::add_monitor_verbs(cli, app, verbs);
  roachlab::cli::add_security_verb(cli, verbs);
  roachlab::cli::add_bag_verb(cli, app, verbs);
  roachlab::cli::add_foxglove_verb(cli, app, verbs);

  app.set_default_log_level("warn");
  if (auto rc = app.parse(argc, argv))
    return *rc;
  return app.run([&] {
    if (topics_cmd->parsed())
      return topics(app, markdown);
    if (qos_cmd->parsed())
      return qos(app, role);
    if (drive_cmd->parsed())
      return drive(app, drive_opts);
    if (status_cmd->parsed())
      return status(app, status_wait_ms, status_counters);
    for (const auto& v : verbs) {
      if (v.command->parsed())
        return v.run();
    }
    if (version_cmd->parsed()) {
      std::cout << "roachlab " << ROACHLAB_VERSION << "\n";
      return 0;
    }
    return 2;
  });
}
