// One name -> factory table for every controller (MuJoCo MPC's LoadPlanners): the planner
// service, `roachlab follow` and the experiments suite all build their controllers here.
//
//   rs       random-shooting MPC (the paper's sampler)             needs a model
//   cem      cross-entropy-method MPC, warm-started                needs a model
//   mppi     MPPI with correlated noise, warm-started              needs a model
//   diff     the paper's differential-drive baseline
//   explore  the random data-collection policy
//   stop     legs stopped
//
// tuned_mpc_settings(name) are each sampling planner's defaults as tuned in the simulator
// (docs/planner.md "Tuning"); kDefaultPlanner is the best of them, what a user who passes nothing
// gets.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "roachlab/learning/model.hpp"
#include "roachlab/planning/baselines.hpp"
#include "roachlab/planning/controller.hpp"
#include "roachlab/planning/motion_model.hpp"
#include "roachlab/planning/mpc.hpp"

namespace roachlab::planning {

// Everything a controller may be built from; each factory reads only its part.
struct ControllerSettings {
  MpcSettings mpc{};  // rs, cem, mppi
  DifferentialDriveSettings diff{};
  ExploreSettings explore{};
  const learning::DynamicsModel* model = nullptr;  // rs, cem, mppi (copied by the controller)
  // rs, cem, mppi: an ensemble instead of `model` (copied); one member plans as that model,
  // more as an EnsembleMotionModel in ensemble_mode.
  const learning::Ensemble* ensemble = nullptr;
  EnsembleMode ensemble_mode = EnsembleMode::kMean;
  LearnedModelSettings model_options{};
};

struct ControllerEntry {
  const char* name;
  const char* description;
  bool needs_model;
  std::unique_ptr<Controller> (*make)(const ControllerSettings&);
};

// The table, in the order above.
const std::vector<ControllerEntry>& controller_table();
std::vector<std::string> controller_names();
// "rs, cem, mppi, diff, explore, stop" (for help texts and errors).
std::string controller_names_joined();
// The entry of `name`. Throws std::invalid_argument naming the known ones for an unknown name.
const ControllerEntry& controller_entry(const std::string& name);
// Builds controller `name`. Throws std::invalid_argument for an unknown name, a missing model
// where one is needed, or bad settings.
std::unique_ptr<Controller> make_controller(const std::string& name,
                                            const ControllerSettings& config);
// Whether `name` is a sampling MPC (rs, cem, mppi).
bool is_sampling_planner(const std::string& name);

// The planner a user gets by default.
inline constexpr const char* kDefaultPlanner = "mppi";
// A sampling planner's tuned settings (horizon, samples, iterations, critics, action in flight);
// bounds and seed stay at their defaults. Throws std::invalid_argument for a name that is not a
// sampling planner.
MpcSettings tuned_mpc_settings(const std::string& name);

}  // namespace roachlab::planning
