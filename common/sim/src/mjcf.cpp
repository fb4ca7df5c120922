// Generates the MJCF of the VelociRoACH and its arena (loaded from memory, see simulator.cpp).
#include <algorithm>
#include <cmath>
#include <locale>
#include <sstream>
#include <string>

#include "model_names.hpp"
#include "roachlab/core/robot_constants.hpp"
#include "roachlab/sim/simulator.hpp"

namespace roachlab::sim {
namespace {

using roachlab::kPi;

struct Xml {
  std::ostringstream s;
  Xml() {
    s.imbue(std::locale::classic());
    s.precision(9);
  }
};

void terrain_contact_attrs(std::ostringstream& s, const TerrainSettings& p) {
  s << " priority=\"1\" friction=\"" << p.friction << " 0.005 0.0001\" solref=\""
    << p.solref_timeconst << ' ' << p.solref_dampratio << "\" solimp=\"" << p.solimp_d0 << ' '
    << p.solimp_dwidth << ' ' << p.solimp_width << "\"";
}

const char* terrain_rgba(Terrain t) {
  switch (t) {
    case Terrain::kCarpet:
      return "0.55 0.2 0.2 1";
    case Terrain::kStyrofoam:
      return "0.92 0.92 0.95 1";
    case Terrain::kGravel:
      return "0.5 0.5 0.45 1";
    case Terrain::kTurf:
      return "0.2 0.6 0.2 1";
  }
  return "0.5 0.5 0.5 1";
}

// One leg: a hinge at the hip (axis +y: positive rotation walks forward) carrying three toe
// spheres on an arc of radius leg_radius; `phase` rotates the toes (0: pointing down at q = 0).
void leg(std::ostringstream& s, const RobotSettings& r, const char* name, double x, double y,
         double phase, bool actuated, const MotorSettings& motor) {
  s << "      <body name=\"" << name << "\" pos=\"" << x << ' ' << y << ' ' << r.hip_z << "\">\n";
  const double m = r.leg_mass;
  const double i_spin = m * r.leg_radius * r.leg_radius / 3.0;
  s << "        <inertial pos=\"0 0 0\" mass=\"" << m << "\" diaginertia=\"" << i_spin << ' '
    << i_spin << ' ' << i_spin << "\"/>\n";
  s << "        <joint name=\"" << name << "\" type=\"hinge\" axis=\"0 1 0\"";
  if (actuated) {
    s << " armature=\"" << motor.armature << "\" frictionloss=\"" << motor.friction << "\"";
  } else {
    s << " armature=\"" << motor.armature * 0.02 << "\"";
  }
  s << "/>\n";
  const int n = std::clamp(r.toe_count, 1, 5);
  for (int k = 0; k < n; ++k) {
    const double th = phase + (k - 0.5 * (n - 1)) * r.toe_spread;
    const double tx = -r.leg_radius * std::sin(th);
    const double tz = -r.leg_radius * std::cos(th);
    s << "        <geom name=\"" << name << "_toe" << k << "\" type=\"sphere\" size=\""
      << r.toe_radius << "\" pos=\"" << tx << " 0 " << tz << "\" friction=\"" << r.toe_friction
      << " 0.005 0.0001\" rgba=\"0.1 0.1 0.1 1\"/>\n";
  }
  const double tx = -r.leg_radius * std::sin(phase);
  const double tz = -r.leg_radius * std::cos(phase);
  s << "        <geom type=\"capsule\" fromto=\"0 0 0 " << tx << " 0 " << tz
    << "\" size=\"0.0012\" contype=\"0\" conaffinity=\"0\" group=\"1\" rgba=\"0.2 0.2 0.2 1\"/>\n";
  s << "      </body>\n";
}

}  // namespace

std::string build_mjcf(const SimSettings& cfg) {
  const ArenaSettings& a = cfg.arena;
  const RobotSettings& r = cfg.robot;
  Xml x;
  std::ostringstream& s = x.s;
  s << "<mujoco model=\"velociroach\">\n";
  s << "  <compiler angle=\"radian\" inertiafromgeom=\"auto\"/>\n";
  s << "  <option timestep=\"" << cfg.timestep
    << "\" integrator=\"Euler\" cone=\"pyramidal\" solver=\"Newton\" iterations=\"15\""
       " tolerance=\"1e-6\" gravity=\"0 0 -9.81\"/>\n";
  s << "  <size nconmax=\"64\" njmax=\"320\"/>\n";
  s << "  <default>\n    <geom contype=\"2\" conaffinity=\"1\" condim=\"3\"/>\n  </default>\n";

  // Height fields: one per gravel cell, elevations filled in at reset.
  const bool single = a.nx == 1 && a.ny == 1;
  s << "  <asset>\n";
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    if (a.cells[i] != Terrain::kGravel) {
      continue;
    }
    const TerrainSettings& p = a.params[static_cast<std::size_t>(Terrain::kGravel)];
    const int n = static_cast<int>(std::ceil(a.cell_size / p.roughness_grid)) + 1;
    const double top = std::max(p.roughness * (1.0 + p.variation), 1e-4);
    s << "    <hfield name=\"" << detail::hfield_name(static_cast<int>(i)) << "\" nrow=\"" << n
      << "\" ncol=\"" << n << "\" size=\"" << 0.5 * a.cell_size << ' ' << 0.5 * a.cell_size << ' '
      << top << " 0.02\"/>\n";
  }
  s << "  </asset>\n";

  s << "  <worldbody>\n";
  for (std::size_t i = 0; i < a.cells.size(); ++i) {
    const Terrain t = a.cells[i];
    const TerrainSettings& p = a.params[static_cast<std::size_t>(t)];
    double cx = 0.0;
    double cy = 0.0;
    a.cell_center(static_cast<int>(i), &cx, &cy);
    const std::string name = detail::cell_geom_name(static_cast<int>(i));
    s << "    <geom name=\"" << name << "\" contype=\"1\" conaffinity=\"2\" rgba=\""
      << terrain_rgba(t) << "\"";
    terrain_contact_attrs(s, p);
    if (t == Terrain::kGravel) {
      s << " type=\"hfield\" hfield=\"" << detail::hfield_name(static_cast<int>(i)) << "\" pos=\""
        << cx << ' ' << cy << " 0\"/>\n";
    } else if (single) {
      s << " type=\"plane\" size=\"" << 0.5 * a.cell_size << ' ' << 0.5 * a.cell_size
        << " 0.1\" pos=\"" << cx << ' ' << cy << " 0\"/>\n";
    } else {
      s << " type=\"box\" size=\"" << 0.5 * a.cell_size << ' ' << 0.5 * a.cell_size
        << " 0.05\" pos=\"" << cx << ' ' << cy << " -0.05\"/>\n";
    }
  }

  // Robot. Torso frame: x forward, y left, z up; the IMU site is at the torso origin.
  const double bl = r.body_length;
  const double bw = r.body_width;
  const double bh = r.body_height;
  s << "    <body name=\"" << detail::kTorso << "\" pos=\"0 0 0.05\">\n";
  s << "      <freejoint name=\"root\"/>\n";
  s << "      <inertial pos=\"" << r.com_x << ' ' << r.com_y << " 0\" mass=\"" << r.body_mass
    << "\" diaginertia=\"" << r.body_mass * (bw * bw + bh * bh) / 12.0 << ' '
    << r.body_mass * (bl * bl + bh * bh) / 12.0 << ' ' << r.body_mass * (bl * bl + bw * bw) / 12.0
    << "\"/>\n";
  s << "      <geom name=\"shell\" type=\"box\" size=\"" << 0.5 * bl << ' ' << 0.5 * bw << ' '
    << 0.5 * bh << "\" priority=\"2\" friction=\"" << r.shell_friction
    << " 0.005 0.0001\" rgba=\"0.8 0.6 0.1 1\"/>\n";
  s << "      <site name=\"imu\" pos=\"0 0 0\" size=\"0.004\"/>\n";
  const double hx = r.hip_spacing;
  const double hy = r.hip_y;
  // Left: front and rear down at q = 0, middle up. Right: the opposite tripod (180 degrees).
  leg(s, r, detail::kLegs[0], hx, hy, 0.0, true, cfg.motor);
  leg(s, r, detail::kLegs[1], 0.0, hy, kPi, false, cfg.motor);
  leg(s, r, detail::kLegs[2], -hx, hy, 0.0, false, cfg.motor);
  leg(s, r, detail::kLegs[3], hx, -hy, kPi, true, cfg.motor);
  leg(s, r, detail::kLegs[4], 0.0, -hy, 0.0, false, cfg.motor);
  leg(s, r, detail::kLegs[5], -hx, -hy, kPi, false, cfg.motor);
  s << "    </body>\n";
  s << "  </worldbody>\n";

  // The three legs of a side turn together (the crank linkage): joint equalities to the front leg.
  s << "  <equality>\n";
  for (int side = 0; side < 2; ++side) {
    for (int k = 1; k < 3; ++k) {
      s << "    <joint joint1=\"" << detail::kLegs[3 * side + k] << "\" joint2=\""
        << detail::kLegs[3 * side] << "\" polycoef=\"0 1 0 0 0\" solref=\"" << r.coupling_timeconst
        << " 1\" solimp=\"0.95 0.99 0.001\"/>\n";
    }
  }
  s << "  </equality>\n";
  s << "  <actuator>\n";
  s << "    <motor name=\"motor_l\" joint=\"" << detail::kLegs[0] << "\" gear=\"1\"/>\n";
  s << "    <motor name=\"motor_r\" joint=\"" << detail::kLegs[3] << "\" gear=\"1\"/>\n";
  s << "  </actuator>\n";
  s << "  <sensor>\n    <gyro name=\"gyro\" site=\"imu\"/>\n"
       "    <accelerometer name=\"accel\" site=\"imu\"/>\n  </sensor>\n";
  s << "</mujoco>\n";
  return s.str();
}

}  // namespace roachlab::sim
