// Differential-drive gain sweep in the lockstep simulator (docs/planner.md "Differential
// drive"). Prints, per gain set, the mean over seeds and terrains of the executed-path cost
// (Eqn. 1 with the path's weights, per point and summed) on the straight and left paths.
//   dd_tuning [--steps N (straight; left runs 15/8 as long)] [--seeds K] [--latency 0|1] [--scale
//   S] [--delay SECONDS (instead of the one-step latency: the live stack's 0.025)]
//   [--first-seed K] [--nominals a,b,c] [--terrains carpet,styrofoam,...] [--help]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "roachlab/planning/planning.hpp"
#include "roachlab/sim/terrain.hpp"

using namespace roachlab;

int main(int argc, char** argv) {
  int steps = 80, seeds = 3;
  bool latency = true;
  double scale = 1.0, delay = -1.0;
  int first_seed = 1;
  std::vector<double> nominals{4.0, 6.0, 8.0};
  std::vector<sim::Terrain> terrains{sim::Terrain::kCarpet};
  for (int i = 1; i < argc; ++i)
    if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      std::printf(
          "dd_tuning: differential-drive gain sweep in the lockstep simulator\n"
          "  --steps N        straight-path steps (left: 15/8 as many), default 80\n"
          "  --seeds K        simulator seeds per cell, default 3\n"
          "  --first-seed K   first seed, default 1\n"
          "  --latency 0|1    one whole step of command latency, default 1\n"
          "  --delay S        a fractional command delay instead [s] (the live stack: 0.025)\n"
          "  --scale S        path scale, default 1\n"
          "  --nominals a,b   nominal leg rates [rev/s], default 4,6,8\n"
          "  --terrains a,b   terrains averaged over, default carpet\n");
      return 0;
    }
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--terrains") {
      terrains.clear();
      std::string list = argv[i + 1];
      for (std::size_t p = 0; p <= list.size();) {
        const std::size_t c = std::min(list.find(',', p), list.size());
        sim::Terrain t{};
        if (!sim::terrain_from_name(list.substr(p, c - p), &t)) {
          std::fprintf(stderr, "dd_tuning: unknown terrain '%s'\n", list.substr(p, c - p).c_str());
          return 2;
        }
        terrains.push_back(t);
        p = c + 1;
      }
    } else if (k == "--steps")
      steps = std::atoi(argv[i + 1]);
    else if (k == "--seeds")
      seeds = std::atoi(argv[i + 1]);
    else if (k == "--latency")
      latency = std::atoi(argv[i + 1]) != 0;
    else if (k == "--scale")
      scale = std::atof(argv[i + 1]);
    else if (k == "--delay")
      delay = std::atof(argv[i + 1]);
    else if (k == "--first-seed")
      first_seed = std::atoi(argv[i + 1]);
    else if (k == "--nominals") {
      nominals.clear();
      for (const char* p = argv[i + 1]; *p != '\0';) {
        char* end = nullptr;
        nominals.push_back(std::strtod(p, &end));
        p = *end == ',' ? end + 1 : end;
        if (end == p && *p != '\0')
          break;
      }
    }
  }
  std::vector<std::unique_ptr<sim::Simulator>> sims;
  for (sim::Terrain t : terrains) {
    sim::SimSettings cfg;
    cfg.arena = sim::ArenaSettings::uniform(t);
    sims.push_back(std::make_unique<sim::Simulator>(cfg));
  }
  planning::RunSettings rs;
  rs.max_steps = steps;
  rs.command_latency = latency && delay < 0.0;
  rs.command_delay = delay < 0.0 ? 0.0 : delay;
  rs.start = {-1.0, 0.0, 0.0};
  const planning::Task straight =
      planning::make_task(planning::PathKind::kStraight, planning::to_pose(rs.start), scale);
  const planning::Task left =
      planning::make_task(planning::PathKind::kLeft, planning::to_pose(rs.start), scale);
  std::printf("steps %d seeds %d (from %d) latency %d delay %.3f scale %.2f terrains", steps, seeds,
              first_seed, rs.command_latency ? 1 : 0, rs.command_delay, scale);
  for (sim::Terrain t : terrains)
    std::printf(" %s", sim::terrain_name(t));
  std::printf("\n");
  const double cells = static_cast<double>(seeds) * static_cast<double>(terrains.size());
  std::printf("%8s %8s %8s %8s | %12s %12s | %12s %12s\n", "nominal", "k_lat", "k_head", "max_turn",
              "straight/pt", "straight", "left/pt", "left");
  for (double nominal : nominals) {
    for (double k_lat : {2.0, 4.0, 8.0, 16.0}) {
      for (double k_h : {0.0, 3.0, 6.0, 10.0}) {
        planning::DifferentialDriveSettings ds;
        ds.nominal = nominal;
        ds.k_lateral = k_lat;
        ds.k_heading = k_h;
        ds.max_turn = 3.5;
        planning::DifferentialDrive dd(ds);
        double s_pt = 0, s_sum = 0, l_pt = 0, l_sum = 0;
        for (auto& sim : sims) {
          for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
            rs.sim_seed = static_cast<std::uint64_t>(seed);
            const auto a = planning::run_closed_loop(*sim, dd, straight, rs);
            planning::RunSettings rl = rs;
            rl.max_steps = steps * 15 / 8;  // the paper's left runs: 130-160 steps vs 80 straight
            const auto b = planning::run_closed_loop(*sim, dd, left, rl);
            s_pt += a.cost.mean();
            s_sum += a.cost.total;
            l_pt += b.cost.mean();
            l_sum += b.cost.total;
          }
        }
        std::printf("%8.1f %8.1f %8.1f %8.1f | %12.3f %12.2f | %12.3f %12.2f\n", nominal, k_lat,
                    k_h, ds.max_turn, s_pt / cells, s_sum / cells, l_pt / cells, l_sum / cells);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
