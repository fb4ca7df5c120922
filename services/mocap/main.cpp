// mocap: OptiTrack NatNet (unicast or multicast) -> RigidBodyPose in the roachlab world frame.
#include <sstream>

#include "mocap_node.hpp"
#include "roachlab/runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("mocap", "mocap: OptiTrack NatNet -> RigidBodyPose");
  roachlab::mocap_service::MocapSettings cfg;
  auto& cli = app.cli();
  std::string up = "y", version;
  std::vector<int> bodies;
  cli.add_option("--server", cfg.server,
                 "Motive's IPv4 address (only its datagrams are read; others are counted in "
                 "foreign_datagrams and dropped)")
      ->check(CLI::Validator(
          [](const std::string& s) {
            return roachlab::mocap::is_ipv4_address(s) ? std::string()
                                                       : "'" + s + "' is not an IPv4 address";
          },
          "IPV4"))
      ->capture_default_str();
  cli.add_option("--command-port", cfg.command_port, "NatNet command port")->capture_default_str();
  cli.add_option("--data-port", cfg.data_port, "NatNet data port (multicast)")
      ->capture_default_str();
  cli.add_flag("--multicast", cfg.multicast, "Receive frames by multicast (else unicast)");
  cli.add_option("--multicast-group", cfg.multicast_group, "Multicast group")
      ->check(CLI::ValidIPV4)
      ->capture_default_str();
  cli.add_option("--interface", cfg.interface_address,
                 "Local IPv4 address to bind and to join the multicast group on")
      ->check(CLI::ValidIPV4)
      ->capture_default_str();
  cli.add_option("--natnet-version", version,
                 "Stream version, e.g. 3.0 or 4.1 (default: what SERVERINFO says)");
  cli.add_option("--up-axis", up, "Motive's up axis: y (Motive default) or z")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
  cli.add_option("--body", bodies, "Rigid-body id to publish (repeat; default: all)")
      ->check(roachlab::cli_checks::NonNegativeNumber);
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&] {
    if (!version.empty()) {
      int major = 0, minor = 0;
      char dot = 0;
      std::istringstream in(version);
      if (!(in >> major >> dot >> minor) || dot != '.' || !in.eof()) {
        throw std::invalid_argument("--natnet-version must look like 3.0, got '" + version + "'");
      }
      roachlab::protocol::natnet::Version v{static_cast<std::uint8_t>(major),
                                            static_cast<std::uint8_t>(minor), 0, 0};
      if (!roachlab::protocol::natnet::is_supported_stream_version(v)) {
        throw std::invalid_argument("--natnet-version " + version + " is not supported (2.0-4.1)");
      }
      cfg.version = v;
    }
    cfg.converter.up = up == "z" ? roachlab::mocap::UpAxis::kZ : roachlab::mocap::UpAxis::kY;
    cfg.converter.body_ids.assign(bodies.begin(), bodies.end());
    roachlab::dds::Participant participant(app.participant_config());
    roachlab::mocap_service::MocapNode node(app, participant, cfg);
    node.run();
    return 0;
  });
}
