// roachlab: the one command-line entry point for the lab's tools, `roachlab <verb> ...`, the way
// `ros2 <verb>` works. Services are separate executables; verbs are tools a person runs.
#include <iostream>
#include <string>

#include "roachlab/dds/describe.hpp"
#include "roachlab/dds/participant.hpp"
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

  app.set_default_log_level("warn");
  if (auto rc = app.parse(argc, argv))
    return *rc;
  return app.run([&] {
    if (topics_cmd->parsed())
      return topics(app, markdown);
    if (qos_cmd->parsed())
      return qos(app, role);
    if (version_cmd->parsed()) {
      std::cout << "roachlab " << ROACHLAB_VERSION << "\n";
      return 0;
    }
    return 2;
  });
}
