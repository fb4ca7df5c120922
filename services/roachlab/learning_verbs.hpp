// The learning and simulation verbs of `roachlab`: collect, import-lab, train, evaluate-model,
// follow. Each registers its subcommand and returns what to run when it was chosen.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace roachlab::cli {

struct Verb {
  CLI::App* command;
  std::function<int()> run;
};

void add_learning_verbs(CLI::App& app, std::vector<Verb>& verbs);

}  // namespace roachlab::cli
