// Collection speed: N random-policy rollouts x 50 steps on one terrain, lockstep, 2 threads (one
// Simulator each), recorded live with DatasetWriter. Target: 200 rollouts in <= 2 minutes on the
// 2-core lab machine.
//
//   data_collect_bench [--rollouts 200] [--terrain carpet] [--threads 2] [--out DIR]
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "roachlab/data/collection.hpp"
#include "roachlab/data/dataset.hpp"

using namespace roachlab;

int main(int argc, char** argv) {
  std::size_t rollouts = 200;
  std::string terrain = "carpet";
  int threads = 2;
  std::string out;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--rollouts")
      rollouts = std::stoul(argv[i + 1]);
    else if (a == "--terrain")
      terrain = argv[i + 1];
    else if (a == "--threads")
      threads = std::stoi(argv[i + 1]);
    else if (a == "--out")
      out = argv[i + 1];
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  sim::Terrain t;
  if (!sim::terrain_from_name(terrain, &t)) {
    std::fprintf(stderr, "unknown terrain %s\n", terrain.c_str());
    return 2;
  }
  data::CollectionSettings cs;
  cs.sim.arena = sim::ArenaSettings::uniform(t);
  cs.rollouts = rollouts;
  cs.threads = threads;
  std::optional<data::DatasetWriter> writer;
  if (!out.empty()) {
    data::DatasetInfo info;
    info.source = "data_collect_bench " + terrain;
    writer.emplace(data::DatasetWriter::create(out, info));
    cs.on_rollout = [&](const data::Dataset& r) { writer->write_rollout(r, 0, r.size()); };
  }
  data::CollectionReport rep;
  const data::Dataset ds = data::collect(cs, &rep);
  std::printf(
      "terrain %s: %zu rollouts x %d steps (%zu rows, %zu diverged) in %.1f s wall with %d "
      "threads = %.2f rollouts/s, %.0fx real time; steer-back on %.1f%% of steps%s%s\n",
      terrain.c_str(), rep.rollouts, cs.steps, ds.size(), rep.diverged_rollouts, rep.wall_seconds,
      threads, rep.rollouts / rep.wall_seconds, rep.simulated_seconds / rep.wall_seconds,
      100.0 * static_cast<double>(rep.steered_steps) / static_cast<double>(ds.size()),
      out.empty() ? "" : ", recorded to ", out.c_str());
  return rep.wall_seconds <= 120.0 ? 0 : 1;
}
