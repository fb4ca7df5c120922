// Terrains of the VelociRoACH simulator and the arena (one terrain, or a grid of terrain cells).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace roachlab::sim {

enum class Terrain : std::uint8_t { kCarpet = 0, kStyrofoam = 1, kGravel = 2, kTurf = 3 };

inline constexpr int kTerrainCount = 4;

// "carpet", "styrofoam", "gravel", "turf".
const char* terrain_name(Terrain t);
// Inverse of terrain_name; returns false for an unknown name.
bool terrain_from_name(const std::string& name, Terrain* out);

// Contact parameters of one terrain (nominal values; each run draws a variation, see SimSettings).
// MuJoCo semantics: friction = sliding coefficient (torsional/rolling are fixed small values),
// solref = (time constant [s], damping ratio), solimp = (d0, dwidth, width [m]).
struct TerrainSettings {
  double friction = 1.0;
  double solref_timeconst = 0.004;
  double solref_dampratio = 1.0;
  double solimp_d0 = 0.9;
  double solimp_dwidth = 0.95;
  double solimp_width = 0.001;
  // Gravel only: peak-to-peak height of the random height field [m] and its grid spacing [m].
  double roughness = 0.0;
  double roughness_grid = 0.01;
  // Counter-clockwise body torque [N m] while the torso is over this terrain: the real robot's
  // drift on straight commands (a left-right asymmetry of the strides whose yaw effect depends on
  // the ground; STATS.md and calibration cell d), applied about world z. A phenomenological
  // parameter, calibrated per terrain (docs/simulator.md); 0 = a left-right symmetric robot.
  double drift_torque = 0.0;
  // Brushing resistance [N] on the torso while it is over this terrain: a horizontal force of
  // this size against its horizontal velocity (scaled down linearly below 2 cm/s so that a robot
  // at rest feels none), the blades of turf dragging on the belly and legs. Of about constant
  // size, it lowers the speed at every command alike (the intercept of speed per Hz) where a
  // viscous drag would flatten the slope. 0 = none.
  double brush_force = 0.0;
  // Relative per-run variation (uniform +/- this fraction) of friction, solref time constant and
  // roughness.
  double variation = 0.1;
};

// Calibrated defaults (docs/simulator.md has the table).
TerrainSettings default_terrain_params(Terrain t);

// The arena: nx x ny square cells of side cell_size [m], centred on the world origin.
// cells[iy*nx+ix] is the terrain of cell (ix, iy), ix along +x. Outside the grid terrain_at()
// returns the nearest cell's terrain (the floor is extended by the border cells).
struct ArenaSettings {
  int nx = 1;
  int ny = 1;
  double cell_size = 8.0;
  std::vector<Terrain> cells{Terrain::kCarpet};
  // Per-terrain nominal parameters, indexed by Terrain.
  std::vector<TerrainSettings> params{
      default_terrain_params(Terrain::kCarpet), default_terrain_params(Terrain::kStyrofoam),
      default_terrain_params(Terrain::kGravel), default_terrain_params(Terrain::kTurf)};

  // One terrain over a square of side `size` [m].
  static ArenaSettings uniform(Terrain t, double size = 8.0);
  // A grid of patches; `cells` has nx*ny entries, row-major with ix fastest.
  static ArenaSettings patches(int nx, int ny, double cell_size, std::vector<Terrain> cells);

  Terrain terrain_at(double x, double y) const;
  // Index of the cell that holds (x, y), clamped to the grid.
  int cell_index(double x, double y) const;
  // Centre of cell `index`.
  void cell_center(int index, double* x, double* y) const;
  // Throws std::invalid_argument when the grid is inconsistent.
  void validate() const;
};

}  // namespace roachlab::sim
