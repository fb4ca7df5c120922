#include "planner_options.hpp"

#include <sstream>
#include <stdexcept>

#include "roachlab/runtime/cli_checks.hpp"

namespace roachlab::cli {

namespace {
// The firmware clamps setpoints at 12 rev/s (radio::CommandGate::max_rate_hz).
constexpr double kFirmwareMaxRate = 12.0;
}  // namespace

void PlannerOptions::add_to(CLI::App& app) {
  using planning::MpcSettings;
  app.add_option("--planner", planner_,
                 "Controller: " + planning::controller_names_joined() +
                     " (rs / cem / mppi: learned-model MPC; docs/planner.md)")
      ->check(CLI::IsMember(planning::controller_names()))
      ->capture_default_str();
  const std::string tuned = " (default: the planner's tuned value, docs/planner.md)";
  auto opt = [&](const std::string& flag, auto& field, const std::string& help, Copy copy) {
    CLI::Option* o = app.add_option(flag, field, help + tuned);
    overrides_.emplace_back(o, std::move(copy));
    return o;
  };
  opt("--samples", given_.samples, "MPC candidates per iteration N",
      [](MpcSettings& d, const MpcSettings& s) { d.samples = s.samples; })
      ->check(roachlab::cli_checks::Range(1, 100000));
  opt("--horizon", given_.horizon, "MPC horizon H: free actions after the one in flight",
      [](MpcSettings& d, const MpcSettings& s) { d.horizon = s.horizon; })
      ->check(roachlab::cli_checks::Range(1, 15));
  overrides_.emplace_back(
      app.add_flag(
          "--fix-first-action,!--no-fix-first-action", given_.fix_first_action,
          "Latency compensation: every candidate starts with the action in flight" + tuned),
      [](MpcSettings& d, const MpcSettings& s) { d.fix_first_action = s.fix_first_action; });
  overrides_.emplace_back(
      app.add_flag("--legacy-horizon", given_.legacy_horizon,
                   "H counts the action in flight (roachlab before 2026-12: H = 5 with "
                   "--fix-first-action meant 4 free actions)"),
      [](MpcSettings& d, const MpcSettings& s) { d.legacy_horizon = s.legacy_horizon; });
  opt("--iterations", given_.cem.iterations, "CEM / MPPI iterations per step",
      [](MpcSettings& d, const MpcSettings& s) {
        d.cem.iterations = s.cem.iterations;
        d.mppi.iterations = s.cem.iterations;
      })
      ->check(roachlab::cli_checks::Range(1, 50));
  opt("--elites", given_.cem.elites, "CEM elites per iteration",
      [](MpcSettings& d, const MpcSettings& s) { d.cem.elites = s.cem.elites; })
      ->check(roachlab::cli_checks::Range(1, 100000));
  opt("--temperature", given_.mppi.temperature, "MPPI temperature (cost units)",
      [](MpcSettings& d, const MpcSettings& s) { d.mppi.temperature = s.mppi.temperature; })
      ->check(roachlab::cli_checks::PositiveNumber);
  opt("--noise-correlation", given_.mppi.correlation,
      "CEM / MPPI noise correlation along the horizon [0, 1)",
      [](MpcSettings& d, const MpcSettings& s) {
        d.mppi.correlation = s.mppi.correlation;
        d.cem.correlation = s.mppi.correlation;
      })
      ->check(roachlab::cli_checks::Range(0.0, 0.999));
  opt("--sd-speed", given_.mppi.sd_speed, "CEM initial / MPPI noise sd of speed (or left) [rev/s]",
      [](MpcSettings& d, const MpcSettings& s) {
        d.mppi.sd_speed = s.mppi.sd_speed;
        d.cem.init_sd_speed = s.mppi.sd_speed;
      })
      ->check(roachlab::cli_checks::PositiveNumber);
  opt("--sd-turn", given_.mppi.sd_turn, "CEM initial / MPPI noise sd of turn (or right) [rev/s]",
      [](MpcSettings& d, const MpcSettings& s) {
        d.mppi.sd_turn = s.mppi.sd_turn;
        d.cem.init_sd_turn = s.mppi.sd_turn;
      })
      ->check(roachlab::cli_checks::PositiveNumber);
  overrides_.emplace_back(
      app.add_option("--action-space", space_,
                     "CEM / MPPI sampling space: speed-turn or left-right" + tuned)
          ->check(CLI::IsMember({"speed-turn", "left-right"})),
      [this](MpcSettings& d, const MpcSettings&) {
        const auto sp = space_ == "left-right" ? planning::ActionSpace::kLeftRight
                                               : planning::ActionSpace::kSpeedTurn;
        d.cem.space = d.mppi.space = sp;
      });
  opt("--heading-lookahead", given_.critics.heading_lookahead,
      "Heading critic towards the path point this far ahead [m]; 0: the paper's term",
      [](MpcSettings& d, const MpcSettings& s) {
        d.critics.heading_lookahead = s.critics.heading_lookahead;
      })
      ->check(roachlab::cli_checks::Range(0.0, 10.0));
  opt("--w-smooth", given_.critics.w_smooth, "Smoothness critic weight per (rev/s)^2",
      [](MpcSettings& d, const MpcSettings& s) { d.critics.w_smooth = s.critics.w_smooth; })
      ->check(roachlab::cli_checks::Range(0.0, 1e6));
  opt("--w-terminal-lateral", given_.critics.w_terminal_lateral,
      "Terminal critic weight per m of final lateral offset",
      [](MpcSettings& d, const MpcSettings& s) {
        d.critics.w_terminal_lateral = s.critics.w_terminal_lateral;
      })
      ->check(roachlab::cli_checks::Range(0.0, 1e6));
  opt("--w-terminal-remaining", given_.critics.w_terminal_remaining,
      "Terminal critic weight per m of path left after the horizon",
      [](MpcSettings& d, const MpcSettings& s) {
        d.critics.w_terminal_remaining = s.critics.w_terminal_remaining;
      })
      ->check(roachlab::cli_checks::Range(0.0, 1e6));
  opt("--w-uncertainty", given_.critics.w_uncertainty,
      "Uncertainty critic weight per m of summed ensemble spread (needs an ensemble model and "
      "--ensemble-mode mean)",
      [](MpcSettings& d, const MpcSettings& s) {
        d.critics.w_uncertainty = s.critics.w_uncertainty;
      })
      ->check(roachlab::cli_checks::Range(0.0, 1e6));
  app.add_option("--ensemble-mode", ensemble_mode_,
                 "How an ensemble model plans: mean (every member, the mean, spread for "
                 "--w-uncertainty) or per-candidate (one member per candidate, one model's cost)")
      ->check(CLI::IsMember({"mean", "per-candidate"}))
      ->capture_default_str();
  opt("--correction-gain", given_.correction.gain,
      "Online pose-bias correction of the model: filter gain per step in [0, 1], 0 off "
      "(docs/planner.md, \"Pose-bias correction\")",
      [](MpcSettings& d, const MpcSettings& s) { d.correction.gain = s.correction.gain; })
      ->check(roachlab::cli_checks::Range(0.0, 1.0));
  app.add_option("--min-rate", min_rate_, "Lowest leg-rate setpoint [rev/s]")
      ->check(roachlab::cli_checks::Range(0.0, kFirmwareMaxRate))
      ->capture_default_str();
  app.add_option("--max-rate", max_rate_,
                 "Highest leg-rate setpoint [rev/s] (firmware limit 12; keep within the model's "
                 "training data, 2-9 for the random-policy data)")
      ->check(roachlab::cli_checks::Range(0.0, kFirmwareMaxRate))
      ->capture_default_str();
}

planning::ControllerSettings PlannerOptions::config() const {
  planning::ControllerSettings c;
  if (min_rate_ > max_rate_)
    throw std::invalid_argument("--min-rate must not exceed --max-rate");
  if (planning::is_sampling_planner(planner_)) {
    c.mpc = planning::tuned_mpc_settings(planner_);
    for (const auto& [option, copy] : overrides_)
      if (option->count() > 0)
        copy(c.mpc, given_);
    if (c.mpc.cem.elites > c.mpc.samples)
      c.mpc.cem.elites = c.mpc.samples;
  }
  c.ensemble_mode = planning::ensemble_mode_from_name(ensemble_mode_);
  c.mpc.left = c.mpc.right = {min_rate_, max_rate_};
  c.diff.left = c.diff.right = c.mpc.left;
  c.explore.left = c.explore.right = c.mpc.left;
  return c;
}

std::string PlannerOptions::describe(const std::string& planner, const planning::MpcSettings& s) {
  std::ostringstream o;
  o << planner;
  if (!planning::is_sampling_planner(planner))
    return o.str();
  o << " (N=" << s.samples;
  if (planner == "cem")
    o << " x " << s.cem.iterations << " iterations, " << s.cem.elites << " elites";
  if (planner == "mppi")
    o << " x " << s.mppi.iterations << " iterations, temperature " << s.mppi.temperature;
  o << ", H=" << s.free_actions() << (s.fix_first_action ? " after the action in flight" : "")
    << ", lookahead " << s.critics.heading_lookahead << " m";
  if (s.critics.w_smooth > 0)
    o << ", smooth " << s.critics.w_smooth;
  if (s.critics.w_terminal_lateral > 0 || s.critics.w_terminal_remaining > 0)
    o << ", terminal " << s.critics.w_terminal_lateral << " / " << s.critics.w_terminal_remaining;
  if (s.critics.w_uncertainty > 0)
    o << ", uncertainty " << s.critics.w_uncertainty;
  if (s.correction.enabled())
    o << ", pose correction " << s.correction.gain;
  o << ", rates " << s.left.min << "-" << s.left.max << " rev/s)";
  return o.str();
}

CLI::Validator waypoint_file_check() {
  return CLI::Validator(
      [](const std::string& file) {
        try {
          planning::read_waypoints(file);
        } catch (const std::exception& e) {
          return std::string(e.what());
        }
        return std::string();
      },
      "WAYPOINTS");
}

}  // namespace roachlab::cli
