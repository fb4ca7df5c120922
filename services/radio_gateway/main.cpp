// radio_gateway: the host end of the VelociRoACH radio link. Subscribes MotorCommand, drives the
// robot through the XBee (or the simulator's pseudo-terminal) and publishes RobotTelemetry.
#include <string>

#include "gateway_node.hpp"
#include "roachlab/core/log.hpp"
#include "roachlab/runtime/cli_checks.hpp"

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("radio_gateway",
                                    "radio_gateway: MotorCommand -> XBee radio -> RobotTelemetry");
  roachlab::radio_gateway_service::GatewaySettings cfg;
  auto& cli = app.cli();
  std::string robot_address = "0x0001";
  int api_mode = 1;
  int timeout_ms = 250, reply_timeout_ms = 80, period_ms = 25;
  cli.add_option("--device", cfg.device, "Serial device of the XBee (or the simulator's pty)")
      ->capture_default_str();
  cli.add_option("--baud", cfg.baud, "Baud rate: 57600, 111111, 115200 or 230400")
      ->check(CLI::IsMember({57600, 111111, 115200, 230400}))
      ->capture_default_str();
  cli.add_option("--api-mode", api_mode, "XBee API mode: 1 (no escaping) or 2 (escaped)")
      ->check(CLI::IsMember({1, 2}))
      ->capture_default_str();
  cli.add_option("--robot-address", robot_address, "Robot radio short address (also the robot id)")
      ->capture_default_str();
  cli.add_option("--timeout-ms", timeout_ms, "Failsafe after this long without a valid command")
      ->check(roachlab::cli_checks::Range(20, 5000))
      ->capture_default_str();
  cli.add_option("--reply-timeout-ms", reply_timeout_ms, "Wait this long for a robot reply")
      ->check(roachlab::cli_checks::Range(5, 1000))
      ->capture_default_str();
  cli.add_option("--period-ms", period_ms,
                 "Exchange period while no new command arrives: the current setpoint (or zero) is "
                 "sent again, so telemetry is at most this old (the planner's state uses it)")
      ->check(roachlab::cli_checks::Range(10, 1000))
      ->capture_default_str();
  cli.add_option("--max-rate-hz", cfg.gate.max_rate_hz, "Clamp leg-rate setpoints to +/- this")
      ->check(roachlab::cli_checks::Range(0.0, 30.0))
      ->capture_default_str();
  cli.add_option("--max-pwm", cfg.gate.max_pwm, "Clamp open-loop duty to +/- this fraction")
      ->check(roachlab::cli_checks::Range(0.0, 0.95))
      ->capture_default_str();
  cli.add_option("--kp", cfg.link.gains.kp, "PID Kp (both sides)")->capture_default_str();
  cli.add_option("--ki", cfg.link.gains.ki, "PID Ki")->capture_default_str();
  cli.add_option("--kd", cfg.link.gains.kd, "PID Kd")->capture_default_str();
  cli.add_option("--kaw", cfg.link.gains.kaw, "PID anti-windup gain")->capture_default_str();
  cli.add_option("--kff", cfg.link.gains.kff, "PID feed-forward gain")->capture_default_str();
  cli.add_option("--bemf-v-per-count", cfg.scales.bemf_v_per_count, "Back-EMF ADC scale [V]")
      ->capture_default_str();
  cli.add_option("--battery-v-per-count", cfg.scales.battery_v_per_count, "Battery ADC scale [V]")
      ->capture_default_str();
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&] {
    std::size_t used = 0;
    unsigned long address = 0;
    try {
      address = std::stoul(robot_address, &used, 0);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != robot_address.size() || address > 0xFFFE) {
      throw std::invalid_argument("--robot-address must be 0x0000..0xFFFE, got '" + robot_address +
                                  "'");
    }
    cfg.link.robot_address = static_cast<std::uint16_t>(address);
    cfg.gate.robot_id = cfg.link.robot_address;
    cfg.link.api_mode = api_mode == 2 ? roachlab::protocol::xbee::ApiMode::escaped
                                      : roachlab::protocol::xbee::ApiMode::unescaped;
    cfg.gate.timeout_ns = static_cast<std::int64_t>(timeout_ms) * 1'000'000;
    cfg.link.reply_timeout = std::chrono::milliseconds(reply_timeout_ms);
    cfg.period = std::chrono::milliseconds(period_ms);
    if (roachlab::radio_gateway_service::GatewayNode::stop_robot_at_start(cfg))
      roachlab::log::info("robot motors stopped at start-up");
    roachlab::dds::Participant participant(app.participant_config());
    roachlab::radio_gateway_service::GatewayNode node(app, participant, cfg);
    node.run();
    return 0;
  });
}
