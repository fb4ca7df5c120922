// sim: the VelociRoACH simulator twin in real time. The robot's radio is a pseudo-terminal that
// speaks XBee API frames (point radio_gateway --device at --radio-link), OptiTrack is a NatNet
// server (point mocap --server/--command-port at it), and the onboard camera is CameraImage.
#include <sstream>

#include "roachlab/runtime/cli_checks.hpp"
#include "roachlab/sim/terrain.hpp"
#include "sim_node.hpp"

namespace {

// "carpet" or "NXxNY:cell:t1,t2,..." (e.g. "2x2:1.5:carpet,turf,gravel,styrofoam").
roachlab::sim::ArenaSettings parse_arena(const std::string& text) {
  using roachlab::sim::Terrain;
  Terrain t;
  if (roachlab::sim::terrain_from_name(text, &t))
    return roachlab::sim::ArenaSettings::uniform(t);
  int nx = 0, ny = 0;
  double cell = 0;
  char x = 0, c1 = 0, c2 = 0;
  std::istringstream in(text);
  if (!(in >> nx >> x >> ny >> c1 >> cell >> c2) || x != 'x' || c1 != ':' || c2 != ':' || nx <= 0 ||
      ny <= 0 || nx > 64 || ny > 64 || !(cell > 0.05 && cell < 100.0)) {
    throw std::invalid_argument(
        "--arena must be a terrain name or NXxNY:CELL_M:t1,t2,... (NX, NY 1-64, CELL_M in "
        "(0.05, 100) m), got '" +
        text + "'");
  }
  std::vector<Terrain> cells;
  std::string name;
  while (std::getline(in, name, ',')) {
    if (!roachlab::sim::terrain_from_name(name, &t)) {
      throw std::invalid_argument("--arena: unknown terrain '" + name + "'");
    }
    cells.push_back(t);
  }
  if (static_cast<int>(cells.size()) != nx * ny) {
    throw std::invalid_argument("--arena: " + std::to_string(nx * ny) + " cells need as many " +
                                "terrains, got " + std::to_string(cells.size()));
  }
  return roachlab::sim::ArenaSettings::patches(nx, ny, cell, cells);
}

}  // namespace

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("sim",
                                    "sim: the VelociRoACH simulator twin (radio pty, "
                                    "NatNet server, camera) in real time");
  roachlab::sim_service::SimServiceSettings cfg;
  auto& tw = cfg.twin;
  roachlab::twin::NatnetServerSettings natnet;
  std::string arena = "carpet", natnet_version = "3.0";
  bool no_natnet = false;
  int api_mode = 1;
  auto& cli = app.cli();
  cli.add_option("--arena", arena, "Terrain (carpet, styrofoam, gravel, turf) or NXxNY:CELL:t,...")
      ->capture_default_str();
  cli.add_option("--seed", tw.seed, "Seed of the run (terrain variation, noise)")
      ->check(roachlab::cli_checks::Unsigned)
      ->capture_default_str();
  cli.add_option("--start-x", tw.start.x, "Start x [m]")
      ->check(roachlab::cli_checks::Range(-50.0, 50.0))
      ->capture_default_str();
  cli.add_option("--start-y", tw.start.y, "Start y [m]")
      ->check(roachlab::cli_checks::Range(-50.0, 50.0))
      ->capture_default_str();
  cli.add_option("--start-yaw", tw.start.yaw, "Start heading [rad]")
      ->check(roachlab::cli_checks::Range(-10.0, 10.0))
      ->capture_default_str();
  tw.radio_link = "/tmp/roachlab/radio0";
  cli.add_option("--radio-link", tw.radio_link, "Symlink to the radio pty for radio_gateway")
      ->capture_default_str();
  cli.add_option("--api-mode", api_mode, "XBee API mode the emulated radio speaks: 1 or 2")
      ->check(CLI::IsMember({1, 2}))
      ->capture_default_str();
  cli.add_option("--radio-latency-ms", tw.radio.latency_ms, "Mean reply latency")
      ->check(roachlab::cli_checks::Range(0.0, 500.0))
      ->capture_default_str();
  cli.add_option("--radio-jitter-ms", tw.radio.jitter_ms, "+/- uniform jitter")
      ->check(roachlab::cli_checks::Range(0.0, 500.0))
      ->capture_default_str();
  cli.add_option("--radio-loss", tw.radio.loss_rate, "Fraction of replies lost")
      ->check(roachlab::cli_checks::Range(0.0, 1.0))
      ->capture_default_str();
  cli.add_option("--radio-corrupt", tw.radio.corrupt_rate, "Fraction of replies damaged")
      ->check(roachlab::cli_checks::Range(0.0, 1.0))
      ->capture_default_str();
  cli.add_flag("--no-natnet", no_natnet, "Do not run the NatNet (OptiTrack) emulation");
  cli.add_option("--natnet-address", natnet.address, "NatNet server address (command socket)")
      ->check(CLI::ValidIPV4)
      ->capture_default_str();
  cli.add_option("--natnet-port", natnet.command_port, "NatNet command port")
      ->capture_default_str();
  cli.add_option("--natnet-version", natnet_version, "Stream version: 3.0 or 4.1")
      ->check(CLI::IsMember({"3.0", "4.1"}))
      ->capture_default_str();
  cli.add_flag("--natnet-multicast", natnet.multicast, "Stream frames to the multicast group");
  cli.add_option("--mocap-rate", natnet.rate_hz, "Mocap frame rate [Hz]")
      ->check(roachlab::cli_checks::Range(1.0, 1000.0))
      ->capture_default_str();
  cli.add_option("--mocap-noise-m", natnet.position_noise_m, "Position noise (sd) [m]")
      ->check(roachlab::cli_checks::Range(0.0, 1.0))
      ->capture_default_str();
  cli.add_option("--mocap-dropout", natnet.dropout_rate, "Fraction of frames untracked")
      ->check(roachlab::cli_checks::Range(0.0, 1.0))
      ->capture_default_str();
  cli.add_option("--mocap-corrupt", natnet.corrupt_rate, "Fraction of frames cut short")
      ->check(roachlab::cli_checks::Range(0.0, 1.0))
      ->capture_default_str();
  cli.add_option("--body-id", natnet.body_id, "Rigid-body id of the robot")
      ->check(roachlab::cli_checks::NonNegativeNumber)
      ->capture_default_str();
  cli.add_option("--camera-rate", cfg.camera_rate_hz, "CameraImage rate [Hz], 0 = off")
      ->check(roachlab::cli_checks::Range(0.0, 60.0))
      ->capture_default_str();
  cli.add_option("--camera-noise", cfg.camera.noise_sigma, "Camera noise (sd, grey levels)")
      ->check(roachlab::cli_checks::Range(0.0, 255.0))
      ->capture_default_str();
  cli.add_option("--camera-blur", cfg.camera.blur_sigma, "Camera blur (sd, px)")
      ->check(roachlab::cli_checks::Range(0.0, 50.0))
      ->capture_default_str();
  cli.add_option("--ground-truth-rate", cfg.ground_truth_rate_hz, "SimGroundTruth rate, 0 = off")
      ->check(roachlab::cli_checks::Range(0.0, 1000.0))
      ->capture_default_str();
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&] {
    tw.sim.arena = parse_arena(arena);
    tw.radio.api_mode = api_mode == 2 ? roachlab::protocol::xbee::ApiMode::escaped
                                      : roachlab::protocol::xbee::ApiMode::unescaped;
    if (!no_natnet) {
      natnet.version = natnet_version == "4.1" ? roachlab::protocol::natnet::Version{4, 1, 0, 0}
                                               : roachlab::protocol::natnet::Version{3, 0, 0, 0};
      natnet.seed = static_cast<std::uint32_t>(tw.seed);
      tw.natnet = natnet;
    }
    roachlab::dds::Participant participant(app.participant_config());
    roachlab::sim_service::SimNode node(app, participant, cfg);
    node.run();
    return 0;
  });
}
