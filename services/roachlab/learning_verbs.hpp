// The learning and simulation verbs of `roachlab`: collect, import-lab, train, evaluate-model,
// follow, record. Each registers its subcommand and returns what to run when it was chosen.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

#include "roachlab/runtime/service_app.hpp"

namespace roachlab::cli {

struct Verb {
  CLI::App* command;
  std::function<int()> run;
};

void add_learning_verbs(CLI::App& app, std::vector<Verb>& verbs);
// `roachlab experiments`: the paper's evaluation suite (roachlab_experiments).
void add_experiments_verb(CLI::App& app, std::vector<Verb>& verbs);
// `roachlab record` needs the service runtime (DDS config, stop requests).
void add_record_verb(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs);
// `roachlab monitor participants|topics|rates|echo|health` (docs/monitor.md).
void add_monitor_verbs(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs);
// `roachlab bag record|play|info`: MCAP recordings of the topics (docs/recording.md).
void add_bag_verb(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs);
// `roachlab foxglove`: the Foxglove WebSocket bridge and the live page (docs/live-view.md).
void add_foxglove_verb(CLI::App& app, runtime::ServiceApp& service, std::vector<Verb>& verbs);
// `roachlab security roles|governance|permissions` (docs/security.md).
void add_security_verb(CLI::App& app, std::vector<Verb>& verbs);

}  // namespace roachlab::cli
