#include "roachlab/sim/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace roachlab::sim {

const char* terrain_name(Terrain t) {
  switch (t) {
    case Terrain::kCarpet:
      return "carpet";
    case Terrain::kStyrofoam:
      return "styrofoam";
    case Terrain::kGravel:
      return "gravel";
    case Terrain::kTurf:
      return "turf";
  }
  return "unknown";
}

bool terrain_from_name(const std::string& name, Terrain* out) {
  for (int i = 0; i < kTerrainCount; ++i) {
    const auto t = static_cast<Terrain>(i);
    if (name == terrain_name(t)) {
      *out = t;
      return true;
    }
  }
  return false;
}

TerrainSettings default_terrain_params(Terrain t) {
  TerrainSettings p;
  switch (t) {
    case Terrain::kCarpet:  // grippy, slightly compliant pile
      p.friction = 1.0;
      p.solref_timeconst = 0.005;
      p.solref_dampratio = 1.0;
      p.solimp_d0 = 0.9;
      p.solimp_dwidth = 0.95;
      p.solimp_width = 0.001;
      p.drift_torque = 0.00036;
      break;
    case Terrain::kStyrofoam:  // hard and slippery
      // 0.5 (was 0.35): with the lab's command delay the slipperier foam gave 0.61x of the real
      // speed-per-Hz slope under the real command sequences (calibration cell e).
      p.friction = 0.5;
      p.solref_timeconst = 0.003;
      p.solref_dampratio = 1.0;
      p.solimp_d0 = 0.95;
      p.solimp_dwidth = 0.99;
      p.solimp_width = 0.001;
      p.drift_torque = 0.00023;
      break;
    case Terrain::kGravel:  // bumpy height field of loose stones (they shift: moderate friction)
      // 0.6 (was 0.5): with the lab's command delay 0.5 gave 0.66-0.70x of the real
      // speed-per-Hz slope under the real command sequences (calibration cell e).
      p.friction = 0.6;
      p.solref_timeconst = 0.004;
      p.solref_dampratio = 1.0;
      p.solimp_d0 = 0.9;
      p.solimp_dwidth = 0.95;
      p.solimp_width = 0.001;
      p.roughness = 0.011;
      p.roughness_grid = 0.016;
      p.drift_torque = 0.0001;
      break;
    case Terrain::kTurf:  // soft, damped, the feet sink in, the blades brush the belly and legs
      // 0.5 (was 0.35) with a brushing resistance of 25 mN: the real turf is the slowest terrain
      // at every command (speed intercept c0 0.116 m/s against carpet's 0.148) with about
      // carpet's slope; a stiffer turf alone (below) ran 1.33x too fast, like carpet, and a
      // model of either terrain predicted the other as well as its own.
      p.friction = 0.5;
      p.brush_force = 0.025;
      // 30 ms (was 80 ms): the softer contact damped the body's pitching to 0.16-0.27x of the
      // real robot's under the real command sequences (calibration cell a).
      p.solref_timeconst = 0.03;
      p.solref_dampratio = 0.8;
      p.solimp_d0 = 0.6;
      p.solimp_dwidth = 0.9;
      p.solimp_width = 0.006;
      p.drift_torque = 0.00007;
      break;
  }
  return p;
}

ArenaSettings ArenaSettings::uniform(Terrain t, double size) {
  ArenaSettings a;
  a.nx = 1;
  a.ny = 1;
  a.cell_size = size;
  a.cells = {t};
  return a;
}

ArenaSettings ArenaSettings::patches(int nx, int ny, double cell_size, std::vector<Terrain> cells) {
  ArenaSettings a;
  a.nx = nx;
  a.ny = ny;
  a.cell_size = cell_size;
  a.cells = std::move(cells);
  a.validate();
  return a;
}

void ArenaSettings::validate() const {
  if (nx < 1 || ny < 1 || nx > 64 || ny > 64) {
    throw std::invalid_argument("ArenaSettings: nx, ny must be in 1..64");
  }
  if (!(cell_size > 0.05) || !(cell_size < 100.0)) {
    throw std::invalid_argument("ArenaSettings: cell_size must be in (0.05, 100) m");
  }
  if (cells.size() != static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)) {
    throw std::invalid_argument("ArenaSettings: cells must have nx*ny entries");
  }
  if (params.size() != static_cast<std::size_t>(kTerrainCount)) {
    throw std::invalid_argument("ArenaSettings: params must have one entry per terrain");
  }
  for (const auto& p : params) {
    if (!(p.friction > 0.0) || !(p.solref_timeconst > 0.0) || p.roughness < 0.0 ||
        !(p.roughness_grid > 0.001) || p.variation < 0.0 || p.variation >= 1.0) {
      throw std::invalid_argument("ArenaSettings: terrain parameter out of range");
    }
  }
}

int ArenaSettings::cell_index(double x, double y) const {
  const double x0 = -0.5 * nx * cell_size;
  const double y0 = -0.5 * ny * cell_size;
  int ix = static_cast<int>(std::floor((x - x0) / cell_size));
  int iy = static_cast<int>(std::floor((y - y0) / cell_size));
  ix = std::clamp(ix, 0, nx - 1);
  iy = std::clamp(iy, 0, ny - 1);
  return iy * nx + ix;
}

void ArenaSettings::cell_center(int index, double* x, double* y) const {
  const int ix = index % nx;
  const int iy = index / nx;
  *x = (-0.5 * nx + ix + 0.5) * cell_size;
  *y = (-0.5 * ny + iy + 0.5) * cell_size;
}

Terrain ArenaSettings::terrain_at(double x, double y) const {
  return cells[static_cast<std::size_t>(cell_index(x, y))];
}

}  // namespace roachlab::sim
