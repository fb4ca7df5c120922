// Simulated seconds per wall second of roachlab_sim (one thread).
#include <benchmark/benchmark.h>

#include <cstdint>

#include "roachlab/sim/simulator.hpp"

namespace rs = roachlab::sim;

namespace {

void run(benchmark::State& state, rs::Terrain terrain) {
  rs::SimSettings cfg;
  cfg.arena = rs::ArenaSettings::uniform(terrain);
  rs::Simulator sim(cfg);
  sim.reset(7);
  std::uint64_t step = 0;
  double simulated = 0.0;
  for (auto _ : state) {
    // The random policy: a new pair of setpoints every 0.1 s.
    const std::int32_t l = 150 + static_cast<std::int32_t>((step * 7919) % 440);
    const std::int32_t r = 150 + static_cast<std::int32_t>((step * 104729) % 440);
    sim.set_velocity_setpoint(l, r);
    sim.advance(0.1);
    simulated += 0.1;
    ++step;
    if (step % 100 == 0) {
      state.PauseTiming();  // a new run near the origin (reset is not stepping: not timed)
      sim.reset(step);
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(sim.telemetry());
  }
  state.counters["sim_s_per_wall_s"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

void BM_Carpet(benchmark::State& s) {
  run(s, rs::Terrain::kCarpet);
}
void BM_Styrofoam(benchmark::State& s) {
  run(s, rs::Terrain::kStyrofoam);
}
void BM_Gravel(benchmark::State& s) {
  run(s, rs::Terrain::kGravel);
}
void BM_Turf(benchmark::State& s) {
  run(s, rs::Terrain::kTurf);
}

}  // namespace

BENCHMARK(BM_Carpet)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Styrofoam)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gravel)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Turf)->Unit(benchmark::kMillisecond)->UseRealTime();

BENCHMARK_MAIN();
