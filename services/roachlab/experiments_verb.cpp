// `roachlab experiments`: the paper's evaluation in the lockstep simulator -> a report folder.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "learning_verbs.hpp"
#include "roachlab/data/model_kinds.hpp"
#include "roachlab/experiments/suite.hpp"
#include "roachlab/runtime/cli_checks.hpp"

namespace roachlab::cli {
namespace {

// "AMD EPYC ... (2 cores)" from /proc/cpuinfo, for the report.
std::string machine_description() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return (model.empty() ? std::string("unknown CPU") : model) + ", " +
         std::to_string(std::thread::hardware_concurrency()) + " hardware threads";
}

}  // namespace

void add_experiments_verb(CLI::App& app, std::vector<Verb>& verbs) {
  struct Options {
    bool smoke = false;
    std::string out = "docs/results";
    std::vector<std::string> only;
    int runs = 0, threads = 2, rollouts = 0, epochs = 0, samples = 0;
    std::string model_frame = "world";
    int model_rollout_steps = 1, patience = 0, model_members = 1;
    std::string ensemble_mode = "mean";
    std::uint64_t seed = 1;
    bool list = false;
  };
  auto o = std::make_shared<Options>();
  // The help states the defaults the suite really uses (full and smoke configurations).
  const experiments::SuiteSettings full{};
  const experiments::SuiteSettings smoke = experiments::smoke_settings();
  auto dflt = [](int a, int b) {
    return " (default " + std::to_string(a) + "; smoke " + std::to_string(b) + ")";
  };
  auto* cmd = app.add_subcommand(
      "experiments",
      "Reproduce the paper's experiments in the lockstep simulator (collect, train, run "
      "Fig. 5, Table I, Table II, Fig. 7, the planner and latency tables, mixed terrain) and write "
      "the report: report.md, results.csv, PNGs");
  cmd->add_flag("--smoke", o->smoke, "Small configuration for CI (2 runs per cell, tiny data)");
  cmd->add_option("--out", o->out, "Report folder")->capture_default_str();
  cmd->add_option("--only", o->only,
                  "Experiments to run: fig5, table1, table2, fig7, planners, latency, mixed "
                  "(repeat)")
      ->check(CLI::IsMember({"fig5", "table1", "table2", "fig7", "planners", "latency", "mixed"}));
  cmd->add_option("--runs", o->runs, "Runs per cell" + dflt(full.runs, smoke.runs))
      ->check(roachlab::cli_checks::Range(1, 1000));
  cmd->add_option("--threads", o->threads, "Worker threads")
      ->check(roachlab::cli_checks::Range(1, 64))
      ->capture_default_str();
  cmd->add_option(
         "--rollouts", o->rollouts,
         "Rollouts per terrain" + dflt(full.rollouts_per_terrain, smoke.rollouts_per_terrain))
      ->check(roachlab::cli_checks::Range(2, 100000));
  cmd->add_option("--epochs", o->epochs, "Training epochs" + dflt(full.epochs, smoke.epochs))
      ->check(roachlab::cli_checks::Range(1, 10000));
  cmd->add_option("--samples", o->samples,
                  "MPC candidates N per iteration" + dflt(full.mpc.samples, smoke.mpc.samples))
      ->check(roachlab::cli_checks::Range(1, 100000));
  cmd->add_option("--seed", o->seed, "Suite seed")->capture_default_str();
  cmd->add_option("--model-frame", o->model_frame,
                  "Frame of every model: world (the paper's) or heading (docs/learning.md)")
      ->check(CLI::IsMember({"world", "heading"}))
      ->capture_default_str();
  cmd->add_option("--model-rollout-steps", o->model_rollout_steps,
                  "Multi-step training loss over K transitions (1: the paper's one-step loss)")
      ->check(roachlab::cli_checks::Range(1, 50))
      ->capture_default_str();
  cmd->add_option("--patience", o->patience,
                  "Early stopping of every training after N epochs without a lower validation "
                  "loss, keeping the best epoch (0: off, the paper's fixed epochs)")
      ->check(roachlab::cli_checks::Range(0, 10000))
      ->capture_default_str();
  cmd->add_option("--model-members", o->model_members,
                  "Every model an ensemble of this many members (all rollouts each, own "
                  "initialisation and order; 1: the paper's single models)")
      ->check(roachlab::cli_checks::Range(1, 64))
      ->capture_default_str();
  cmd->add_option("--ensemble-mode", o->ensemble_mode,
                  "How the MPC uses an ensemble: mean or per-candidate (docs/planner.md)")
      ->check(CLI::IsMember({"mean", "per-candidate"}))
      ->capture_default_str();
  cmd->add_flag("--list", o->list, "Print the cells and exit");
  verbs.push_back(
      {cmd, [o] {
         experiments::SuiteSettings s =
             o->smoke ? experiments::smoke_settings() : experiments::SuiteSettings{};
         if (!o->only.empty())
           s.experiments = o->only;
         if (o->runs > 0)
           s.runs = o->runs;
         if (o->rollouts > 0)
           s.rollouts_per_terrain = o->rollouts;
         if (o->epochs > 0)
           s.epochs = o->epochs;
         if (o->samples > 0)
           s.mpc.samples = o->samples;
         s.model_frame = data::frame_from_name(o->model_frame);
         s.model_rollout_steps = o->model_rollout_steps;
         s.patience = o->patience;
         s.keep_best_epoch = o->patience > 0;
         s.model_members = o->model_members;
         s.ensemble_mode = planning::ensemble_mode_from_name(o->ensemble_mode);
         s.threads = o->threads;
         s.seed = o->seed;
         const auto cells = experiments::suite_cells(s);
         if (o->list) {
           for (const auto& c : cells)
             std::printf("%s %s %s %s %g\n", c.experiment.c_str(), sim::terrain_name(c.terrain),
                         planning::path_kind_name(c.path), c.method.id.c_str(), c.speed);
           std::printf("%zu cells x %d runs\n", cells.size(), s.runs);
           return 0;
         }
         std::printf("experiments: %zu cells x %d runs, %d threads\n", cells.size(), s.runs,
                     s.threads);
         const auto t0 = std::chrono::steady_clock::now();
         auto results = experiments::run_suite(s, [&](const std::string& m) {
           const double t =
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
           std::printf("[%6.1f s] %s\n", t, m.c_str());
           std::fflush(stdout);
         });
         results.machine = machine_description();
         for (const auto& f : experiments::write_report(results, o->out))
           std::printf("wrote %s\n", f.c_str());
         std::printf("total %.1f s\n",
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
         return 0;
       }});
}

}  // namespace roachlab::cli
