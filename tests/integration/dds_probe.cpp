// dds_probe: publishes the deterministic MotorCommand stream of tests/support/probe_samples.hpp
// with the control_command QoS, then stays alive but quiet for --linger-ms (so a reader sees its
// deadline and liveliness expire while the writer still exists). Test tool, not a service.
#include <chrono>
#include <cstdio>
#include <thread>

#include "probe_samples.hpp"
#include "roachlab/core/time.hpp"
#include "roachlab/dds/participant.hpp"
#include "roachlab/runtime/service_app.hpp"

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("dds_probe", "Publishes a deterministic MotorCommand stream");
  unsigned count = 20;
  int period_ms = 20;
  int linger_ms = 1000;
  int wait_readers = 1;
  int match_timeout_ms = 15000;
  bool print = false;
  app.cli().add_option("--count", count, "Samples to publish")->capture_default_str();
  app.cli()
      .add_option("--period-ms", period_ms, "Period between samples")
      ->check(CLI::Range(1, 10000));
  app.cli().add_option("--linger-ms", linger_ms, "Stay alive this long after the last sample");
  app.cli().add_option("--wait-readers", wait_readers, "Readers to wait for before publishing");
  app.cli().add_option("--match-timeout-ms", match_timeout_ms, "Give up waiting for readers");
  app.cli().add_flag("--print", print, "Print each published sample as a text line on stdout");
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&] {
    roachlab::dds::Participant participant(app.participant_config());
    auto writer = participant.create_writer(roachlab::dds::topics::kMotorCommand);
    const auto give_up =
        std::chrono::steady_clock::now() + std::chrono::milliseconds(match_timeout_ms);
    while (writer->matched() < wait_readers) {
      if (std::chrono::steady_clock::now() > give_up || app.stop_requested()) {
        std::fprintf(stderr, "dds_probe: no reader matched within %d ms\n", match_timeout_ms);
        return 3;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    // Give the reliable reader's handshake a moment so the first sample is not raced.
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    const long long base = roachlab::wall_now_ns();
    auto next = std::chrono::steady_clock::now();
    for (unsigned seq = 0; seq < count && !app.stop_requested(); ++seq) {
      const roach::MotorCommand cmd = roachlab::test::probe_command(seq, base);
      if (!writer->write(cmd)) {
        std::fprintf(stderr, "dds_probe: write %u failed\n", seq);
        return 4;
      }
      if (print)
        std::printf("%s\n", roachlab::test::format_command(cmd).c_str());
      next += std::chrono::milliseconds(period_ms);
      std::this_thread::sleep_until(next);
    }
    std::fflush(stdout);
    app.sleep_for(std::chrono::milliseconds(linger_ms));
    return 0;
  });
}
