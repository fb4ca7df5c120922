// Differential-drive gain sweep on carpet in the lockstep simulator (docs/planner.md
// "Differential drive"). Prints, per gain set, the mean over seeds of the executed-path cost
// (Eqn. 1 with the path's weights, per point and summed) on the straight and left paths.
//   dd_tuning [--steps N (straight; left runs 15/8 as long)] [--seeds K] [--latency 0|1] [--scale
//   S] [--delay SECONDS (instead of the one-step latency: the live stack's 0.025)]
//   [--first-seed K] [--nominals a,b,c]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "roachlab/planning/planning.hpp"

using namespace roachlab;

int main(int argc, char** argv) {
  int steps = 80, seeds = 3;
  bool latency = true;
  double scale = 1.0, delay = -1.0;
  int first_seed = 1;
  std::vector<double> nominals{4.0, 6.0, 8.0};
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--steps")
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
  sim::SimConfig cfg;
  sim::Simulator sim(cfg);
  planning::RunSettings rs;
  rs.max_steps = steps;
  rs.command_latency = latency && delay < 0.0;
  rs.command_delay = delay < 0.0 ? 0.0 : delay;
  rs.start = {-1.0, 0.0, 0.0};
  const planning::Task straight =
      planning::make_task(planning::PathKind::kStraight, planning::to_pose(rs.start), scale);
  const planning::Task left =
      planning::make_task(planning::PathKind::kLeft, planning::to_pose(rs.start), scale);
  std::printf("steps %d seeds %d (from %d) latency %d delay %.3f scale %.2f\n", steps, seeds,
              first_seed, rs.command_latency ? 1 : 0, rs.command_delay, scale);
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
        for (int seed = first_seed; seed < first_seed + seeds; ++seed) {
          rs.sim_seed = static_cast<std::uint64_t>(seed);
          const auto a = planning::run_closed_loop(sim, dd, straight, rs);
          planning::RunSettings rl = rs;
          rl.max_steps = steps * 15 / 8;  // the paper's left runs: 130-160 steps vs 80 straight
          const auto b = planning::run_closed_loop(sim, dd, left, rl);
          s_pt += a.cost.mean();
          s_sum += a.cost.total;
          l_pt += b.cost.mean();
          l_sum += b.cost.total;
        }
        std::printf("%8.1f %8.1f %8.1f %8.1f | %12.3f %12.2f | %12.3f %12.2f\n", nominal, k_lat,
                    k_h, ds.max_turn, s_pt / seeds, s_sum / seeds, l_pt / seeds, l_sum / seeds);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
