// planner: learned-model MPC (random shooting, CEM or MPPI; or the differential-drive baseline, or
// the random exploration policy) following a path at 10 Hz: RigidBodyPose + RobotTelemetry +
// TerrainFeatures + PathSpec
// -> MotorCommand + PlannerStatus.
#include "planner_node.hpp"
#include "planner_options.hpp"
#include "roachlab/runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("planner",
                                    "planner: path following at 10 Hz (learned-model MPC: rs, cem, "
                                    "mppi; diff, explore, stop)");
  roachlab::planner_service::PlannerSettings cfg;
  auto& cli = app.cli();
  double arena = 4.0;
  // The command deadline is 120 ms: the 100 ms period plus 20 ms of jitter (docs/topics.md).
  // Commands are released 15 ms after their tick, so they are evenly spaced as long as a step is
  // planned within 15 ms; the 12 ms budget plus one chunk (~2 ms for N = 500's chunks of 100)
  // fits, and a step stalled by up to 35 ms is still inside the deadline (docs/planner.md).
  double budget_ms = 12.0;
  double release_ms = cfg.release_s * 1e3;
  roachlab::cli::PlannerOptions planner;
  planner.add_to(cli);
  std::string mode;
  cli.add_option("--mode", mode,
                 "Deprecated alias of --planner: mpc (the default sampling planner, or --planner's "
                 "if that names one), diff, explore or stop")
      ->check(CLI::IsMember({"mpc", "diff", "explore", "stop"}));
  cli.add_option("--model", cfg.model_path, "Trained dynamics model (mode mpc)");
  cli.add_option("--path", cfg.path,
                 "straight, left, right, zigzag (relative to the start pose) or none (wait for a "
                 "PathSpec)")
      ->check(CLI::IsMember({"straight", "left", "right", "zigzag", "none"}))
      ->capture_default_str();
  cli.add_option("--waypoints", cfg.waypoints_file,
                 "Custom path file, 'x y' per line [m] (at most 1 MiB, 10,000 points; checked at "
                 "start-up)")
      ->check(roachlab::cli::waypoint_file_check());
  cli.add_option("--path-scale", cfg.path_scale, "Scale the path (small arenas)")
      ->check(roachlab::cli_checks::Range(0.05, 10.0))
      ->capture_default_str();
  cli.add_option("--robot-id", cfg.robot_id, "Robot radio address")->capture_default_str();
  cli.add_option("--body-id", cfg.body_id, "Mocap rigid body (-1: the first one seen)")
      ->capture_default_str();
  cli.add_option("--rate", cfg.rate_hz, "Control rate [Hz]")
      ->check(roachlab::cli_checks::Range(1.0, 50.0))
      ->capture_default_str();
  cli.add_option("--expiry", cfg.expiry_s, "Command expiry after issue [s]")
      ->check(roachlab::cli_checks::Range(0.02, 2.0))
      ->capture_default_str();
  cli.add_option("--arena-half-size", arena, "Stop when |x| or |y| exceeds this [m]")
      ->check(roachlab::cli_checks::Range(0.2, 100.0))
      ->capture_default_str();
  cli.add_option("--release-ms", release_ms,
                 "Send each planned command this long after its tick, or when planned if later "
                 "(fixed input-to-command delay, evenly spaced commands, stops too; 0: as soon as "
                 "planned)")
      ->check(roachlab::cli_checks::Range(0.0, 90.0))
      ->capture_default_str();
  cli.add_option("--planning-budget-ms", budget_ms,
                 "MPC time budget per step [ms]: no further chunk of candidates starts after it, "
                 "so a step the machine slows down plans with fewer candidates instead of sending "
                 "late (0: always all N; docs/planner.md)")
      ->check(roachlab::cli_checks::Range(0.0, 1000.0))
      ->capture_default_str();
  cli.add_option("--plot", cfg.plot_file,
                 "Write desired vs executed path as a PNG when the path ends (finish or "
                 "--max-steps)");
  cli.add_option("--ownership-strength", cfg.ownership_strength,
                 "MotorCommand ownership strength: the gateway follows the strongest live planner; "
                 "run a hot standby with a lower value (e.g. 50; docs/services.md)")
      ->check(roachlab::cli_checks::Unsigned)
      ->capture_default_str();
  cli.add_option("--max-steps", cfg.max_steps, "Stop after this many steps (0: no limit)")
      ->capture_default_str();
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&] {
    if (!mode.empty() &&
        (mode != "mpc" || !roachlab::planning::is_sampling_planner(planner.planner())))
      planner.set_planner(mode == "mpc" ? roachlab::planning::kDefaultPlanner : mode);
    cfg.planner = planner.planner();
    cfg.mode = roachlab::planning::is_sampling_planner(cfg.planner) ? "mpc" : cfg.planner;
    const auto cc = planner.config();
    cfg.mpc = cc.mpc;
    cfg.ensemble_mode = cc.ensemble_mode;
    cfg.diff = cc.diff;
    cfg.explore = cc.explore;
    cfg.planner_description = roachlab::cli::PlannerOptions::describe(cfg.planner, cfg.mpc);
    cfg.arena = {-arena, arena, -arena, arena};
    cfg.mpc.time_budget_s = budget_ms * 1e-3;
    cfg.release_s = release_ms * 1e-3;
    roachlab::dds::Participant participant(app.participant_config());
    roachlab::planner_service::PlannerNode node(app, participant, cfg);
    node.run();
    return 0;
  });
}
