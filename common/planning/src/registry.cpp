#include "roachlab/planning/registry.hpp"

#include <stdexcept>

namespace roachlab::planning {

namespace {

std::unique_ptr<MotionModel> motion_model(const ControllerSettings& c, const char* name) {
  if (c.ensemble != nullptr) {
    if (c.ensemble->size() == 1)
      return std::make_unique<LearnedMotionModel>(c.ensemble->front(), c.model_options);
    return std::make_unique<EnsembleMotionModel>(*c.ensemble, c.ensemble_mode, c.model_options);
  }
  if (c.model == nullptr)
    throw std::invalid_argument(std::string("controller '") + name +
                                "' needs a dynamics model (train one: docs/learning.md)");
  return std::make_unique<LearnedMotionModel>(*c.model, c.model_options);
}

template <const char* kName>
std::unique_ptr<Controller> make_sampling(const ControllerSettings& c) {
  return make_sampling_mpc(kName, motion_model(c, kName), c.mpc);
}

constexpr char kRs[] = "rs";
constexpr char kCem[] = "cem";
constexpr char kMppi[] = "mppi";

std::unique_ptr<Controller> make_diff(const ControllerSettings& c) {
  return std::make_unique<DifferentialDrive>(c.diff);
}
std::unique_ptr<Controller> make_explore(const ControllerSettings& c) {
  return std::make_unique<Explore>(c.explore);
}
std::unique_ptr<Controller> make_stop(const ControllerSettings&) {
  return std::make_unique<StopController>();
}

}  // namespace

const std::vector<ControllerEntry>& controller_table() {
  static const std::vector<ControllerEntry> table{
      {kRs, "random-shooting MPC (the paper's)", true, &make_sampling<kRs>},
      {kCem, "cross-entropy-method MPC, warm-started", true, &make_sampling<kCem>},
      {kMppi, "MPPI, correlated noise, warm-started", true, &make_sampling<kMppi>},
      {"diff", "differential drive (the paper's baseline)", false, &make_diff},
      {"explore", "random exploration (data collection)", false, &make_explore},
      {"stop", "legs stopped", false, &make_stop},
  };
  return table;
}

std::vector<std::string> controller_names() {
  std::vector<std::string> names;
  for (const auto& e : controller_table())
    names.emplace_back(e.name);
  return names;
}

std::string controller_names_joined() {
  std::string s;
  for (const auto& e : controller_table())
    s += (s.empty() ? "" : ", ") + std::string(e.name);
  return s;
}

const ControllerEntry& controller_entry(const std::string& name) {
  for (const auto& e : controller_table())
    if (name == e.name)
      return e;
  throw std::invalid_argument("unknown controller '" + name + "' (" + controller_names_joined() +
                              ")");
}

std::unique_ptr<Controller> make_controller(const std::string& name,
                                            const ControllerSettings& config) {
  return controller_entry(name).make(config);
}

bool is_sampling_planner(const std::string& name) {
  return name == kRs || name == kCem || name == kMppi;
}

MpcSettings tuned_mpc_settings(const std::string& name) {
  if (!is_sampling_planner(name))
    throw std::invalid_argument("'" + name + "' is not a sampling planner (rs, cem, mppi)");
  // Tuned in the lockstep simulator on carpet, straight and left paths, tuning seeds 1000-1007,
  // the live stack's 25 ms command delay, the paper's 2 x 500 plain model trained on 200 random
  // rollouts (docs/planner.md "Tuning"). Each planner's model calls fit the planner service's
  // 12 ms budget with that model on one core (~1600 columns per step).
  MpcSettings s;
  s.fix_first_action = true;
  s.critics.heading_lookahead = 0.2;
  if (name == kRs) {
    s.samples = 300;
    s.horizon = 5;
    s.critics.w_smooth = 0.03;
  } else if (name == kCem) {
    s.samples = 100;
    s.horizon = 8;
    s.cem.iterations = 2;
    s.cem.elites = 10;
    s.cem.correlation = 0.8;
    s.cem.init_sd_speed = s.cem.init_sd_turn = 2.0;
    s.critics.w_smooth = 0.3;
  } else {
    s.samples = 100;
    s.horizon = 8;
    s.mppi.iterations = 2;
    s.mppi.temperature = 1.0;
    s.mppi.correlation = 0.8;
    s.mppi.sd_speed = s.mppi.sd_turn = 2.0;
    s.critics.w_smooth = 0.3;
  }
  return s;
}

}  // namespace roachlab::planning
