// fastdds_peer: roachlab's own DDS endpoints (roachlab::dds::Participant, each topic's QoS role
// from the XML file) on every topic of roachlab::dds::topics, the Fast DDS side of the interop
// test. Test tool, not a service.
//
//   fastdds_peer --mode write --rounds N --period-ms P   wait for a reader on every topic, then
//       write N samples of every topic (sample i filled from seed i) and print each one
//   fastdds_peer --mode read --rounds N --timeout-s T    print every sample received until every
//       topic has N samples
//
// Lines are "<Type> name=value ..." as tests/interop/cyclone_peer.c prints them (both come from
// gen_samples.py). Exit 0 on success, 1 on a timeout (which topics fell short goes to stderr).
#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <type_traits>
#include <vector>

#include "roachlab/dds/participant.hpp"
#include "roachlab/runtime/service_app.hpp"
#include "samples_fastdds.hpp"

namespace {

namespace ri = roachlab::interop;

struct Endpoints {
  std::vector<std::function<std::int32_t()>> matched;
  std::vector<std::function<bool(std::uint64_t)>> write;  // fill from the seed, write, print
  std::vector<std::string> names;
  std::vector<std::unique_ptr<std::atomic<int>>> received;
  std::vector<std::shared_ptr<void>> keep;  // the writers / readers
};

}  // namespace

int main(int argc, char** argv) {
  roachlab::runtime::ServiceApp app("fastdds_peer",
                                    "roachlab's endpoints on every topic (interop test peer)");
  std::string mode;
  int rounds = 20;
  int period_ms = 30;
  int timeout_s = 30;
  app.cli()
      .add_option("--mode", mode, "write or read")
      ->required()
      ->check(CLI::IsMember({"write", "read"}));
  app.cli().add_option("--rounds", rounds, "Samples per topic")->check(CLI::Range(1, 100000));
  app.cli()
      .add_option("--period-ms", period_ms, "Pause between rounds (write)")
      ->check(CLI::Range(1, 10000));
  app.cli()
      .add_option("--timeout-s", timeout_s, "Give up after this long (read)")
      ->check(CLI::Range(1, 3600));
  if (auto rc = app.parse(argc, argv))
    return *rc;

  return app.run([&]() -> int {
    roachlab::dds::Participant participant(app.participant_config());
    const bool writing = mode == "write";
    std::mutex out_mutex;
    Endpoints ep;
    ri::for_each_topic([&](const auto& topic, const char* type, auto fill, auto print) {
      using T = typename std::decay_t<decltype(topic)>::Type;
      ep.names.emplace_back(topic.name);
      ep.received.push_back(std::make_unique<std::atomic<int>>(0));
      std::atomic<int>* count = ep.received.back().get();
      auto emit = [&out_mutex, type, print](const T& sample) {
        ri::interop_buf out;
        ri::interop_printf(&out, "%s", type);
        print(&out, &sample);
        std::lock_guard<std::mutex> lock(out_mutex);
        std::printf("%s\n", out.text.c_str());
      };
      if (writing) {
        std::shared_ptr<roachlab::dds::Writer<T>> writer = participant.create_writer(topic);
        ep.matched.push_back([writer] { return writer->matched(); });
        ep.write.push_back([writer, fill, emit](std::uint64_t seed) {
          T sample{};
          fill(&sample, seed);
          if (!writer->write(sample))
            return false;
          emit(sample);
          return true;
        });
        ep.keep.push_back(writer);
      } else {
        std::shared_ptr<roachlab::dds::Reader<T>> reader = participant.create_reader(
            topic, [emit, count](const T& sample, const roachlab::dds::SampleMeta&) {
              emit(sample);
              count->fetch_add(1);
            });
        ep.keep.push_back(reader);
      }
    });

    if (writing) {
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(20);
      for (std::size_t i = 0; i < ep.matched.size(); ++i) {
        while (ep.matched[i]() < 1) {
          if (std::chrono::steady_clock::now() > give_up || app.stop_requested()) {
            std::fprintf(stderr, "fastdds_peer: no reader matched on %s within 20 s\n",
                         ep.names[i].c_str());
            return 1;
          }
          std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      for (int r = 0; r < rounds && !app.stop_requested(); ++r) {
        for (std::size_t i = 0; i < ep.write.size(); ++i) {
          if (!ep.write[i](static_cast<std::uint64_t>(r))) {
            std::fprintf(stderr, "fastdds_peer: write %d on %s failed\n", r, ep.names[i].c_str());
            return 1;
          }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(period_ms));
      }
      std::fflush(stdout);
      app.sleep_for(std::chrono::milliseconds(1000));
      return 0;
    }

    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(timeout_s);
    auto complete = [&] {
      for (const auto& c : ep.received)
        if (c->load() < rounds)
          return false;
      return true;
    };
    while (!complete() && std::chrono::steady_clock::now() < give_up && !app.stop_requested())
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    int rc = 0;
    for (std::size_t i = 0; i < ep.received.size(); ++i) {
      if (ep.received[i]->load() < rounds) {
        std::fprintf(stderr, "fastdds_peer: %s: %d of %d samples before the timeout\n",
                     ep.names[i].c_str(), ep.received[i]->load(), rounds);
        rc = 1;
      }
    }
    ep.keep.clear();  // readers stop delivering before the output is flushed
    std::lock_guard<std::mutex> lock(out_mutex);
    std::fflush(stdout);
    return rc;
  });
}
