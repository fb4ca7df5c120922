#include "roachlab/sim/simulator.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>
#include <vector>

#include "hfield_contact.hpp"
#include "model_names.hpp"
#include "roachlab/core/robot_constants.hpp"
#include "roachlab/core/splitmix64.hpp"

namespace roachlab::sim {
namespace {

using roachlab::kPi;
using roachlab::kTwoPi;
constexpr double kTick = 0.001;  // firmware period [s]
constexpr double kSettleSeconds = 0.25;

// Deterministic random numbers, independent of the standard library's distributions.
class Rng {
 public:
  void seed(std::uint64_t s) {
    state_ = s ^ core::kSplitMix64Gamma;
    have_spare_ = false;
    for (int i = 0; i < 4; ++i) {
      next();
    }
  }
  std::uint64_t next() { return core::splitmix64_next(state_); }
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {
    if (have_spare_) {
      have_spare_ = false;
      return spare_;
    }
    double u = 0.0;
    do {
      u = uniform();
    } while (u <= 1e-300);
    const double v = uniform();
    const double rad = std::sqrt(-2.0 * std::log(u));
    spare_ = rad * std::sin(kTwoPi * v);
    have_spare_ = true;
    return rad * std::cos(kTwoPi * v);
  }

 private:
  std::uint64_t state_ = 0;
  bool have_spare_ = false;
  double spare_ = 0.0;
};

std::int16_t sat16(double v) {
  const double r = std::nearbyint(v);
  return static_cast<std::int16_t>(std::clamp(r, -32768.0, 32767.0));
}

std::int32_t wrap32(std::int64_t v) {
  return static_cast<std::int32_t>(static_cast<std::uint32_t>(static_cast<std::uint64_t>(v)));
}

}  // namespace

double counts_to_rad(double counts) {
  return counts * kTwoPi / kCountsPerRev;
}
double rad_to_counts(double rad) {
  return rad * kCountsPerRev / kTwoPi;
}

struct Simulator::Impl {
  SimSettings cfg;
  std::string xml;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int substeps = 1;

  // Model indices.
  int torso_body = -1;
  int root_qpos = 0;
  int root_dof = 0;
  int crank_qpos[2] = {0, 0};
  int crank_dof[2] = {0, 0};
  int leg_qpos[6] = {0, 0, 0, 0, 0, 0};
  int actuator[2] = {0, 1};
  int gyro_adr = 0;
  int accel_adr = 0;
  std::vector<int> cell_geom;    // per arena cell
  std::vector<int> cell_hfield;  // per arena cell, -1 if not gravel

  // Per-run state.
  Rng rng;
  std::array<ActiveTerrain, kTerrainCount> active{};
  double motor_k[2] = {0.0, 0.0};
  double motor_r[2] = {0.0, 0.0};
  double gyro_bias[3] = {0.0, 0.0, 0.0};
  double accel_bias[3] = {0.0, 0.0, 0.0};
  Battery battery;
  double v_batt = 0.0;
  double current[2] = {0.0, 0.0};
  double yaw_disturbance = 0.0;  // OU state [N m]
  // Below this horizontal speed [m/s] the brushing resistance falls linearly to 0 at rest.
  static constexpr double kBrushFullSpeed = 0.02;

  // Firmware state.
  DriveMode mode = DriveMode::kStopped;
  std::int32_t setpoint[2] = {0, 0};
  std::int32_t pwm_cmd[2] = {0, 0};
  std::int16_t duty[2] = {0, 0};
  CrankPid pid[2];
  std::int64_t enc_offset[2] = {0, 0};
  std::int32_t enc[2] = {0, 0};
  std::int64_t tick_count = 0;
  bool diverged = false;
  RobotTelemetry telem{};

  explicit Impl(const SimSettings& c) : cfg(c) {
    cfg.arena.validate();
    const double ratio = kTick / cfg.timestep;
    substeps = static_cast<int>(std::lround(ratio));
    if (!(cfg.timestep > 0.0) || substeps < 1 || std::abs(ratio - substeps) > 1e-9) {
      throw std::invalid_argument("SimSettings: timestep must divide 1 ms");
    }
    if (cfg.firmware.pwm_limit <= 0 || cfg.firmware.pwm_limit > kPwmFullScale) {
      throw std::invalid_argument("SimSettings: pwm_limit must be in 1..4000");
    }
    pid[0].set_gains(cfg.firmware.left);
    pid[1].set_gains(cfg.firmware.right);
    // Sphere- and box-height-field contacts (gravel): cheaper than MuJoCo's prism/MPR path.
    detail::install_hfield_collision();
    xml = build_mjcf(cfg);
    load();
  }

  ~Impl() {
    if (d != nullptr) {
      mj_deleteData(d);
    }
    if (m != nullptr) {
      mj_deleteModel(m);
    }
  }

  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void load() {
    // The MJCF lives only in memory: a one-file virtual file system.
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const char* fname = "velociroach.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), fname, static_cast<int>(xml.size())) != 0) {
      throw std::runtime_error("roachlab_sim: cannot create the in-memory MJCF file");
    }
    const int idx = mj_findFileVFS(vfs.get(), fname);
    std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
    char err[1024] = {0};
    m = mj_loadXML(fname, vfs.get(), err, sizeof(err));
    mj_deleteVFS(vfs.get());
    if (m == nullptr) {
      throw std::runtime_error(std::string("roachlab_sim: MJCF rejected: ") + err);
    }
    d = mj_makeData(m);
    if (d == nullptr) {
      throw std::runtime_error("roachlab_sim: mj_makeData failed");
    }
    torso_body = mj_name2id(m, mjOBJ_BODY, detail::kTorso);
    const int root = mj_name2id(m, mjOBJ_JOINT, "root");
    root_qpos = m->jnt_qposadr[root];
    root_dof = m->jnt_dofadr[root];
    for (int i = 0; i < 6; ++i) {
      const int j = mj_name2id(m, mjOBJ_JOINT, detail::kLegs[i]);
      leg_qpos[i] = m->jnt_qposadr[j];
    }
    for (int s = 0; s < 2; ++s) {
      const int j = mj_name2id(m, mjOBJ_JOINT, detail::kLegs[3 * s]);
      crank_qpos[s] = m->jnt_qposadr[j];
      crank_dof[s] = m->jnt_dofadr[j];
    }
    actuator[0] = mj_name2id(m, mjOBJ_ACTUATOR, "motor_l");
    actuator[1] = mj_name2id(m, mjOBJ_ACTUATOR, "motor_r");
    gyro_adr = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, "gyro")];
    accel_adr = m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, "accel")];
    const std::size_t n = cfg.arena.cells.size();
    cell_geom.assign(n, -1);
    cell_hfield.assign(n, -1);
    for (std::size_t i = 0; i < n; ++i) {
      cell_geom[i] = mj_name2id(m, mjOBJ_GEOM, detail::cell_geom_name(static_cast<int>(i)).c_str());
      if (cfg.arena.cells[i] == Terrain::kGravel) {
        cell_hfield[i] =
            mj_name2id(m, mjOBJ_HFIELD, detail::hfield_name(static_cast<int>(i)).c_str());
      }
    }
  }

  // Gravel: i.i.d. stone heights smoothed by a 3x3 binomial kernel, scaled to [0, 1] * (drawn
  // peak-to-peak / nominal top), surface centred on z = 0.
  void fill_hfield(int cell, double peak_to_peak) {
    const int h = cell_hfield[static_cast<std::size_t>(cell)];
    const int nr = m->hfield_nrow[h];
    const int nc = m->hfield_ncol[h];
    float* data = m->hfield_data + m->hfield_adr[h];
    std::vector<double> raw(static_cast<std::size_t>(nr) * static_cast<std::size_t>(nc));
    for (double& v : raw) {
      v = rng.uniform();
    }
    auto at = [&](int rr, int cc) {
      rr = std::clamp(rr, 0, nr - 1);
      cc = std::clamp(cc, 0, nc - 1);
      return raw[static_cast<std::size_t>(rr) * static_cast<std::size_t>(nc) +
                 static_cast<std::size_t>(cc)];
    };
    std::vector<double> sm(raw.size());
    double lo = std::numeric_limits<double>::max();
    double hi = -lo;
    const double w[3] = {1.0, 2.0, 1.0};
    for (int rr = 0; rr < nr; ++rr) {
      for (int cc = 0; cc < nc; ++cc) {
        double acc = 0.0;
        for (int a = -1; a <= 1; ++a) {
          for (int b = -1; b <= 1; ++b) {
            acc += w[a + 1] * w[b + 1] * at(rr + a, cc + b);
          }
        }
        acc /= 16.0;
        sm[static_cast<std::size_t>(rr) * static_cast<std::size_t>(nc) +
           static_cast<std::size_t>(cc)] = acc;
        lo = std::min(lo, acc);
        hi = std::max(hi, acc);
      }
    }
    const double top = m->hfield_size[4 * h + 2];
    const double frac = std::clamp(peak_to_peak / top, 0.0, 1.0);
    const double span = hi > lo ? hi - lo : 1.0;
    for (std::size_t i = 0; i < sm.size(); ++i) {
      data[i] = static_cast<float>(frac * (sm[i] - lo) / span);
    }
    const int g = cell_geom[static_cast<std::size_t>(cell)];
    m->geom_pos[3 * g + 2] = -0.5 * peak_to_peak;
  }

  // Surface height of the terrain under (x, y) (height fields: bilinear in the grid).
  double surface_height(double x, double y) const {
    const int cell = cfg.arena.cell_index(x, y);
    const int h = cell_hfield[static_cast<std::size_t>(cell)];
    if (h < 0) {
      return 0.0;
    }
    const int g = cell_geom[static_cast<std::size_t>(cell)];
    const double sx = m->hfield_size[4 * h + 0];
    const double sy = m->hfield_size[4 * h + 1];
    const double top = m->hfield_size[4 * h + 2];
    const int nr = m->hfield_nrow[h];
    const int nc = m->hfield_ncol[h];
    const double u = std::clamp((x - m->geom_pos[3 * g + 0] + sx) / (2 * sx), 0.0, 1.0) * (nc - 1);
    const double v = std::clamp((y - m->geom_pos[3 * g + 1] + sy) / (2 * sy), 0.0, 1.0) * (nr - 1);
    const int c0 = std::min(static_cast<int>(u), nc - 2);
    const int r0 = std::min(static_cast<int>(v), nr - 2);
    const float* data = m->hfield_data + m->hfield_adr[h];
    double mx = 0.0;
    for (int a = 0; a < 2; ++a) {
      for (int b = 0; b < 2; ++b) {
        mx = std::max(mx, static_cast<double>(data[(r0 + a) * nc + (c0 + b)]));
      }
    }
    return m->geom_pos[3 * g + 2] + mx * top;
  }

  void reset(std::uint64_t seed, const StartState& start) {
    rng.seed(seed);
    // Terrain draws (every terrain drawn, in a fixed order, whatever the arena holds).
    for (int t = 0; t < kTerrainCount; ++t) {
      const TerrainSettings& p = cfg.arena.params[static_cast<std::size_t>(t)];
      const double v = cfg.terrain_variation ? p.variation : 0.0;
      ActiveTerrain& at = active[static_cast<std::size_t>(t)];
      at.terrain = static_cast<Terrain>(t);
      at.friction = p.friction * (1.0 + v * rng.uniform(-1.0, 1.0));
      at.solref_timeconst = p.solref_timeconst * (1.0 + v * rng.uniform(-1.0, 1.0));
      at.roughness = p.roughness * (1.0 + v * rng.uniform(-1.0, 1.0));
    }
    for (std::size_t i = 0; i < cfg.arena.cells.size(); ++i) {
      const ActiveTerrain& at = active[static_cast<std::size_t>(cfg.arena.cells[i])];
      const int g = cell_geom[i];
      m->geom_friction[3 * g] = at.friction;
      // MuJoCo requires the contact time constant >= 2 physics steps.
      m->geom_solref[mjNREF * g] = std::max(at.solref_timeconst, 2.0 * cfg.timestep);
      if (cell_hfield[i] >= 0) {
        fill_hfield(static_cast<int>(i), at.roughness);
      }
    }
    // Motors: small per-side strength differences.
    for (int s = 0; s < 2; ++s) {
      const double sv = cfg.motor.strength_variation;
      motor_k[s] = cfg.motor.k * (1.0 + sv * rng.uniform(-1.0, 1.0));
      motor_r[s] = cfg.motor.resistance * (1.0 + sv * rng.uniform(-1.0, 1.0));
      m->dof_damping[crank_dof[s]] =
          cfg.motor.efficiency * motor_k[s] * motor_k[s] / motor_r[s] + cfg.motor.viscous;
    }
    battery.reset(cfg.battery, rng.uniform(cfg.battery.charge_min, cfg.battery.charge_max));
    const NoiseSettings& nz = cfg.noise;
    for (int a = 0; a < 3; ++a) {
      gyro_bias[a] = nz.enabled ? nz.gyro_bias_lsb * rng.normal() : 0.0;
      accel_bias[a] = nz.enabled ? nz.accel_bias_lsb * rng.normal() : 0.0;
    }

    // Pose: standing on the front/rear left + middle right tripod, legs vertical.
    mj_resetData(m, d);
    const RobotSettings& r = cfg.robot;
    double ground = 0.0;
    for (int i = -1; i <= 1; ++i) {
      for (int j = -1; j <= 1; ++j) {
        ground =
            std::max(ground, surface_height(start.x + i * r.hip_spacing, start.y + j * r.hip_y));
      }
    }
    d->qpos[root_qpos + 0] = start.x;
    d->qpos[root_qpos + 1] = start.y;
    d->qpos[root_qpos + 2] = ground + r.leg_radius + r.toe_radius - r.hip_z + 0.002;
    d->qpos[root_qpos + 3] = std::cos(0.5 * start.yaw);
    d->qpos[root_qpos + 4] = 0.0;
    d->qpos[root_qpos + 5] = 0.0;
    d->qpos[root_qpos + 6] = std::sin(0.5 * start.yaw);
    for (int i = 0; i < 6; ++i) {
      d->qpos[leg_qpos[i]] = 0.0;
    }
    // Let it settle with the motors unpowered (the crank's back-EMF damping holds the legs).
    d->ctrl[actuator[0]] = 0.0;
    d->ctrl[actuator[1]] = 0.0;
    const int settle = static_cast<int>(std::lround(kSettleSeconds / cfg.timestep));
    for (int i = 0; i < settle; ++i) {
      mj_step(m, d);
    }
    d->time = 0.0;
    diverged = false;

    // Firmware: stopped, encoders zeroed at the settled pose.
    mode = DriveMode::kStopped;
    setpoint[0] = setpoint[1] = 0;
    pwm_cmd[0] = pwm_cmd[1] = 0;
    duty[0] = duty[1] = 0;
    current[0] = current[1] = 0.0;
    yaw_disturbance = 0.0;
    tick_count = 0;
    for (int s = 0; s < 2; ++s) {
      enc_offset[s] = 0;
    }
    read_encoders();
    for (int s = 0; s < 2; ++s) {
      enc_offset[s] = enc[s];
      enc[s] = 0;
      pid[s].start(0);
    }
    update_battery_voltage();
    sample_telemetry();
  }

  void read_encoders() {
    for (int s = 0; s < 2; ++s) {
      const double q = d->qpos[crank_qpos[s]];
      double lsb14 = q / kTwoPi * 16384.0;
      if (cfg.noise.enabled && cfg.noise.encoder_lsb14 > 0.0) {
        lsb14 += cfg.noise.encoder_lsb14 * rng.normal();
      }
      const auto counts = static_cast<std::int64_t>(std::floor(lsb14)) * 4;
      enc[s] = wrap32(counts - enc_offset[s]);
    }
  }

  void update_battery_voltage() {
    const double df[2] = {duty[0] / static_cast<double>(kPwmFullScale),
                          duty[1] / static_cast<double>(kPwmFullScale)};
    const double w[2] = {d->qvel[crank_dof[0]], d->qvel[crank_dof[1]]};
    v_batt = battery.terminal_voltage(df, w, motor_k, motor_r);
  }

  void tick() {
    // Firmware: PID (or open loop) from the encoders read at the end of the previous tick.
    for (int s = 0; s < 2; ++s) {
      switch (mode) {
        case DriveMode::kVelocity:
          duty[s] = pid[s].tick(setpoint[s], enc[s], cfg.firmware);
          break;
        case DriveMode::kPwm:
          duty[s] = static_cast<std::int16_t>(std::clamp<std::int32_t>(
              pwm_cmd[s], -cfg.firmware.pwm_limit, cfg.firmware.pwm_limit));
          break;
        case DriveMode::kStopped:
          duty[s] = 0;
          break;
      }
    }
    // Electrical: battery sag, motor drive torque (back-EMF is the crank joint's damping).
    update_battery_voltage();
    double supply = cfg.battery.idle_current;
    for (int s = 0; s < 2; ++s) {
      const double df = duty[s] / static_cast<double>(kPwmFullScale);
      const double w = d->qvel[crank_dof[s]];
      current[s] = (df * v_batt - motor_k[s] * w) / motor_r[s];
      supply += df * current[s];
      d->ctrl[actuator[s]] = cfg.motor.efficiency * motor_k[s] * df * v_batt / motor_r[s];
    }
    battery.drain(std::max(0.0, supply), kTick);
    const RobotSettings& rp = cfg.robot;
    if (rp.yaw_disturbance > 0.0) {
      const double a = kTick / rp.yaw_disturbance_tau;
      yaw_disturbance +=
          -a * yaw_disturbance + rp.yaw_disturbance * std::sqrt(2.0 * a) * rng.normal();
    }
    // The drift torque of the terrain under the torso (arena params: nominal, per terrain).
    const mjtNum* q = d->qpos + root_qpos;
    const mjtNum* v = d->qvel + root_dof;  // free joint: world-frame linear velocity first
    const TerrainSettings& under =
        cfg.arena.params[static_cast<std::size_t>(cfg.arena.terrain_at(q[0], q[1]))];
    const double speed = std::hypot(v[0], v[1]);
    const double brush = under.brush_force / std::max(speed, kBrushFullSpeed);
    d->xfrc_applied[6 * torso_body + 0] = -brush * v[0];
    d->xfrc_applied[6 * torso_body + 1] = -brush * v[1];
    d->xfrc_applied[6 * torso_body + 5] = rp.yaw_bias_torque + under.drift_torque + yaw_disturbance;
    for (int i = 0; i < substeps; ++i) {
      mj_step(m, d);
    }
    check_divergence();
    ++tick_count;
    read_encoders();
    sample_telemetry();
  }

  void check_divergence() {
    bool bad = d->warning[mjWARN_BADQACC].number > 0;
    for (int i = 0; i < 7 && !bad; ++i) {
      bad = !std::isfinite(d->qpos[root_qpos + i]);
    }
    if (!bad) {
      return;
    }
    // Put the robot back at rest where it was (keeps the run going; reported in ground truth).
    diverged = true;
    double x = d->qpos[root_qpos + 0];
    double y = d->qpos[root_qpos + 1];
    if (!std::isfinite(x) || !std::isfinite(y)) {
      x = 0.0;
      y = 0.0;
    }
    const double cl = d->qpos[crank_qpos[0]];
    const double cr = d->qpos[crank_qpos[1]];
    mj_resetData(m, d);
    d->qpos[root_qpos + 0] = x;
    d->qpos[root_qpos + 1] = y;
    d->qpos[root_qpos + 2] = surface_height(x, y) + cfg.robot.leg_radius + 0.01;
    for (int s = 0; s < 2; ++s) {
      const double q = s == 0 ? cl : cr;
      for (int k = 0; k < 3; ++k) {
        d->qpos[leg_qpos[3 * s + k]] = std::isfinite(q) ? q : 0.0;
      }
    }
    mj_forward(m, d);
  }

  void sample_telemetry() {
    const NoiseSettings& nz = cfg.noise;
    const bool noisy = nz.enabled;
    auto noise = [&](double sd) { return noisy && sd > 0.0 ? sd * rng.normal() : 0.0; };
    RobotTelemetry& t = telem;
    t.sample_index = static_cast<std::uint32_t>(tick_count);
    t.time_us = static_cast<std::uint32_t>(tick_count * 1000);
    t.posL = enc[0];
    t.posR = enc[1];
    t.composL = pid[0].reference();
    t.composR = pid[1].reference();
    if (mode != DriveMode::kVelocity) {
      t.composL = enc[0];
      t.composR = enc[1];
    }
    t.dcL = duty[0];
    t.dcR = duty[1];
    const double deg = 180.0 / kPi;
    const mjtNum* g = d->sensordata + gyro_adr;
    const mjtNum* a = d->sensordata + accel_adr;
    const double gs = kGyroLsbPerDegS * deg;
    const double as = kAccelLsbPerG / kStandardGravity;
    t.gyroX = sat16(g[0] * gs + gyro_bias[0] + noise(nz.gyro_lsb));
    t.gyroY = sat16(g[1] * gs + gyro_bias[1] + noise(nz.gyro_lsb));
    t.gyroZ = sat16(g[2] * gs + gyro_bias[2] + noise(nz.gyro_lsb));
    t.accelX = sat16(a[0] * as + accel_bias[0] + noise(nz.accel_lsb));
    t.accelY = sat16(a[1] * as + accel_bias[1] + noise(nz.accel_lsb));
    t.accelZ = sat16(a[2] * as + accel_bias[2] + noise(nz.accel_lsb));
    const double el = motor_k[0] * d->qvel[crank_dof[0]];
    const double er = motor_k[1] * d->qvel[crank_dof[1]];
    t.bemfL = sat16(std::clamp(nz.bemf_gain * el + noise(nz.bemf_raw), -1023.0, 1023.0));
    t.bemfR = sat16(std::clamp(-nz.bemf_gain * er + noise(nz.bemf_raw), -1023.0, 1023.0));
    t.vBatt = sat16(std::clamp(nz.vbatt_gain * v_batt + noise(nz.vbatt_raw), 0.0, 1023.0));
  }

  GroundTruth truth() const {
    GroundTruth gt;
    gt.time = static_cast<double>(tick_count) * kTick;
    const mjtNum* q = d->qpos + root_qpos;
    const mjtNum* v = d->qvel + root_dof;
    gt.position = {q[0], q[1], q[2]};
    gt.quaternion = {q[3], q[4], q[5], q[6]};
    const double w = q[3], x = q[4], y = q[5], z = q[6];
    gt.roll = std::atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y));
    gt.pitch = std::asin(std::clamp(2.0 * (w * y - z * x), -1.0, 1.0));
    gt.yaw = std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
    gt.velocity_world = {v[0], v[1], v[2]};
    mjtNum rot[9];
    mju_quat2Mat(rot, q + 3);  // body -> world, row-major
    mjtNum vb[3];
    mju_mulMatTVec(vb, rot, v, 3, 3);
    gt.velocity_body = {vb[0], vb[1], vb[2]};
    gt.angular_velocity_body = {v[3], v[4], v[5]};
    gt.yaw_rate = rot[6] * v[3] + rot[7] * v[4] + rot[8] * v[5];
    for (int s = 0; s < 2; ++s) {
      gt.crank_angle[static_cast<std::size_t>(s)] = d->qpos[crank_qpos[s]];
      gt.crank_rate[static_cast<std::size_t>(s)] = d->qvel[crank_dof[s]];
      gt.motor_current[static_cast<std::size_t>(s)] = current[s];
    }
    gt.battery_voltage = v_batt;
    gt.battery_charge = battery.charge();
    gt.terrain = cfg.arena.terrain_at(q[0], q[1]);
    gt.diverged = diverged;
    return gt;
  }
};

Simulator::Simulator(const SimSettings& cfg) : impl_(std::make_unique<Impl>(cfg)) {
  impl_->reset(0, StartState{});
}
Simulator::~Simulator() = default;
Simulator::Simulator(Simulator&&) noexcept = default;
Simulator& Simulator::operator=(Simulator&&) noexcept = default;

void Simulator::reset(std::uint64_t seed, const StartState& start) {
  impl_->reset(seed, start);
}

void Simulator::set_velocity_setpoint(std::int32_t left, std::int32_t right) {
  Impl& s = *impl_;
  if (s.mode != DriveMode::kVelocity) {
    s.pid[0].start(s.enc[0]);
    s.pid[1].start(s.enc[1]);
    s.mode = DriveMode::kVelocity;
  } else if (s.cfg.firmware.restart_reference_on_command) {
    s.pid[0].restart_reference(s.enc[0]);
    s.pid[1].restart_reference(s.enc[1]);
  }
  // The radio carries int16.
  s.setpoint[0] = std::clamp<std::int32_t>(left, -32768, 32767);
  s.setpoint[1] = std::clamp<std::int32_t>(right, -32768, 32767);
}

void Simulator::set_pwm(std::int32_t left, std::int32_t right) {
  Impl& s = *impl_;
  s.mode = DriveMode::kPwm;
  s.pwm_cmd[0] = std::clamp<std::int32_t>(left, -32768, 32767);
  s.pwm_cmd[1] = std::clamp<std::int32_t>(right, -32768, 32767);
}

void Simulator::stop_motors() {
  Impl& s = *impl_;
  s.mode = DriveMode::kStopped;
  s.setpoint[0] = s.setpoint[1] = 0;
  s.pwm_cmd[0] = s.pwm_cmd[1] = 0;
}

std::array<std::int32_t, 2> Simulator::zero_position() {
  Impl& s = *impl_;
  const std::array<std::int32_t, 2> before{s.enc[0], s.enc[1]};
  for (int i = 0; i < 2; ++i) {
    s.enc_offset[i] += s.enc[i];
    s.enc[i] = 0;
    s.pid[i].rebase(0);
  }
  s.telem.posL = s.telem.posR = 0;
  s.telem.composL = s.telem.composR = 0;
  return before;
}

void Simulator::set_pid_gains(const PidGains& left, const PidGains& right) {
  impl_->pid[0].set_gains(left);
  impl_->pid[1].set_gains(right);
}

void Simulator::advance(double seconds) {
  if (!(seconds > 0.0)) {
    return;
  }
  advance_ticks(std::llround(seconds / kTick));
}

void Simulator::advance_ticks(std::int64_t n) {
  for (std::int64_t i = 0; i < n; ++i) {
    impl_->tick();
  }
}

RobotTelemetry Simulator::telemetry() const {
  return impl_->telem;
}
GroundTruth Simulator::ground_truth() const {
  return impl_->truth();
}
double Simulator::time() const {
  return static_cast<double>(impl_->tick_count) * kTick;
}
std::int64_t Simulator::ticks() const {
  return impl_->tick_count;
}
DriveMode Simulator::mode() const {
  return impl_->mode;
}
std::array<std::int32_t, 2> Simulator::setpoint() const {
  return {impl_->setpoint[0], impl_->setpoint[1]};
}
const SimSettings& Simulator::config() const {
  return impl_->cfg;
}
std::array<ActiveTerrain, kTerrainCount> Simulator::active_terrains() const {
  return impl_->active;
}
const std::string& Simulator::mjcf() const {
  return impl_->xml;
}

}  // namespace roachlab::sim
