// The command-line options of a controller from the planning registry, shared by the planner
// service and `roachlab follow` so that both take the same flags with the same defaults:
//   --planner NAME (rs, cem, mppi, diff, explore, stop; default planning::kDefaultPlanner)
//   the sampling planners' settings (--samples, --horizon, --iterations, critics, ...), whose
//   defaults are planning::tuned_mpc_settings(NAME): a flag given overrides the tuned value.
// Every flag can also come from the service's --config file (keys are flag names).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "roachlab/planning/registry.hpp"

namespace roachlab::cli {

class PlannerOptions {
 public:
  // Adds the options to `app`.
  void add_to(CLI::App& app);
  // After parsing: the planner's name and its settings (the tuned defaults, then every flag
  // given). Throws std::invalid_argument for values that do not fit together.
  const std::string& planner() const { return planner_; }
  void set_planner(const std::string& name) { planner_ = name; }
  planning::ControllerSettings config() const;
  // One line naming the planner and its main settings (for logs and reports).
  static std::string describe(const std::string& planner, const planning::MpcSettings& s);

 private:
  using Copy = std::function<void(planning::MpcSettings&, const planning::MpcSettings&)>;
  std::string planner_ = planning::kDefaultPlanner;
  planning::MpcSettings given_{};  // the flags' values; only those given are applied
  std::string space_;
  std::string ensemble_mode_ = "mean";
  double min_rate_ = 2.0, max_rate_ = 9.0;
  std::vector<std::pair<CLI::Option*, Copy>> overrides_;
};

// A CLI11 check for --waypoints: the file must read and parse (planning::read_waypoints: at most
// 1 MiB and 10,000 points), so a bad path file is a start-up error (exit 2) naming the file and
// line, not a failure at the first pose.
CLI::Validator waypoint_file_check();

}  // namespace roachlab::cli
