// Throughput of the protocol codecs on realistic inputs (Google Benchmark; not run by ctest).
//   ninja -C build-protocol -j1 protocol_bench &&
//   build-protocol/tests/bench/protocol/protocol_bench
#include <benchmark/benchmark.h>

#include <vector>

#include "roachlab/protocol/natnet.hpp"
#include "roachlab/protocol/robot_payload.hpp"
#include "roachlab/protocol/xbee.hpp"
#include "shared_data.hpp"

namespace {

using namespace roachlab::protocol;

void BM_NatNetDecodeCaptureV3(benchmark::State& state) {
  const auto raw =
      roachlab::test::read_shared_bytes("data/natnet-captures/mocapframe_packet_v3.bin");
  const std::vector<std::uint8_t> packet(raw.begin(), raw.end());
  for (auto _ : state) {
    const auto m = natnet::split_message(packet);
    auto f = natnet::decode_frame_of_data(m->payload, natnet::Version{3, 0, 0, 0});
    benchmark::DoNotOptimize(f);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * packet.size()));
}
BENCHMARK(BM_NatNetDecodeCaptureV3);

void BM_NatNetEncode41(benchmark::State& state) {
  natnet::FrameOfData f;
  f.rigid_bodies.resize(4);
  f.labeled_markers.resize(20);
  for (auto _ : state) {
    auto p = natnet::encode_frame_of_data(f, natnet::Version{4, 1, 0, 0});
    benchmark::DoNotOptimize(p);
  }
}
BENCHMARK(BM_NatNetEncode41);

// One second of the radio link at the paper's rate is 10 telemetry replies; this measures a
// long stream of RX frames carrying telemetry, fed in 64-byte serial reads.
void BM_DeframeTelemetryStream(benchmark::State& state) {
  xbee::RxPacket16 rx;
  rx.source = 1;
  rx.rssi = 40;
  rx.rf_data = robot::encode_telemetry(robot::TelemetrySample{});
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 100; ++i) {
    const auto wire = xbee::encode_rx_packet16(rx).value();
    stream.insert(stream.end(), wire.begin(), wire.end());
  }
  std::vector<xbee::Frame> frames;
  for (auto _ : state) {
    xbee::Deframer d;
    frames.clear();
    for (std::size_t pos = 0; pos < stream.size(); pos += 64) {
      d.feed(ByteSpan(stream).subspan(pos, 64), frames);
    }
    for (const auto& f : frames) {
      auto p = xbee::parse_rx_packet16(f.data);
      auto t = robot::decode_telemetry(p->rf_data);
      benchmark::DoNotOptimize(t);
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * stream.size()));
}
BENCHMARK(BM_DeframeTelemetryStream);

}  // namespace

BENCHMARK_MAIN();
