// sim_calibrate: runs the paper's random policy in the simulator on each terrain and prints the
// simulated figures in the bins of shared/data/velociroach-lab/STATS.md (sections 2, 3, 4, 7)
// beside the real ones and the ratio sim/real.
//
//   sim_calibrate [--rollouts N] [--seed S] [--terrain NAME|all] [--set key=value ...]
//
// The real figures below are transcribed from STATS.md for the group the simulator is matched to
// on each terrain: carpet B, styrofoam B, turf B (2-9 Hz) and gravel A (4-12 Hz).
//
// The NEW cells (issue 16: roll/pitch oscillation per command bin, yaw-rate spectrum peak, crank
// lag b2, straight-command yaw drift, speed per Hz) are not transcribed: they are computed by the
// same code (roachlab/data/calibration.hpp) on the real logs (--lab, imported with
// roachlab::data::import_lab_logs) and on simulated rollouts that replay the real rollouts'
// command sequences of the same group (roachlab::data::collect with CollectionSettings::replay).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/data/calibration.hpp"
#include "roachlab/data/collection.hpp"
#include "roachlab/data/lab_import.hpp"
#include "roachlab/data/transfer.hpp"
#include "roachlab/sim/simulator.hpp"

namespace rs = roachlab::sim;
namespace rd = roachlab::data;

namespace {

using roachlab::kPi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// ---- real figures (STATS.md) ----------------------------------------------------------------
struct Real {
  const char* group;
  double min_hz, max_hz;
  // section 2: mean v_fwd per (L+R)/2 bin 2-3 ... 11-12 (NaN = blank), mean w_z per bin
  double v_sum[10];
  double w_sum[10];
  // section 3: mean w_z per (L-R) bin
  double w_diff[9];
  double c0, c1, k;  // fits
  // section 4
  double median_ratio, b0, b1, b2, b3, mean_err, rms_err;
  double f_set[12];  // mean crank rate per setpoint bin 1-2 ... 12-13
  // section 7
  double v_mean, v_p50, v_p90, abs_w, gyro_slope, vbat;
};

const double N = kNaN;
const Real kRealCarpetB{"carpet B",
                        131.0 / 65.536,
                        590.0 / 65.536,
                        {0.182, 0.206, 0.223, 0.224, 0.245, 0.270, 0.279, 0.268, 0.288, N},
                        {0.12, 0.26, 0.08, -0.03, 0.20, 0.37, 0.40, 0.37, -0.03, N},
                        {1.13, 1.10, 0.56, 0.31, 0.31, 0.19, -0.01, -0.84, -0.80},
                        0.148,
                        0.0150,
                        -0.156,
                        0.94,
                        0.25,
                        0.60,
                        0.24,
                        0.02,
                        -0.55,
                        1.67,
                        {2.83, 2.77, 3.49, 4.37, 5.01, 5.69, 6.37, 7.10, 7.32, 7.93, 8.55, 9.15},
                        0.231,
                        0.228,
                        0.367,
                        1.58,
                        848,
                        887};
const Real kRealStyroB{"styrofoam B",
                       131.0 / 65.536,
                       590.0 / 65.536,
                       {0.202, 0.210, 0.201, 0.183, 0.218, 0.238, 0.238, 0.245, 0.261, N},
                       {0.19, 0.28, 0.34, 0.13, 0.31, 0.44, 0.40, 0.25, -0.02, N},
                       {1.06, 0.86, 0.61, 0.45, 0.26, 0.35, 0.10, -0.36, -0.48},
                       0.153,
                       0.0083,
                       -0.104,
                       0.95,
                       0.15,
                       0.52,
                       0.36,
                       0.02,
                       -0.40,
                       1.76,
                       {3.33, 2.93, 3.58, 4.69, 5.22, 5.70, 6.66, 7.28, 7.27, 7.99, 8.64, 7.62},
                       0.199,
                       0.197,
                       0.318,
                       1.49,
                       881,
                       898};
const Real kRealGravelA{"gravel A",
                        4.0,
                        12.0,
                        {N, N, 0.225, 0.221, 0.231, 0.244, 0.249, 0.282, 0.286, 0.283},
                        {N, N, -0.06, 0.16, 0.09, 0.32, 0.27, 0.24, 0.28, 0.13},
                        {1.00, 0.93, 0.32, 0.29, 0.15, 0.06, -0.06, -0.43, -0.70},
                        0.144,
                        0.0130,
                        -0.128,
                        0.93,
                        0.61,
                        0.48,
                        0.31,
                        0.03,
                        -0.89,
                        2.22,
                        {N, N, N, 4.71, 5.28, 6.47, 6.91, 7.47, 8.00, 8.94, 9.30, N},
                        0.249,
                        0.251,
                        0.406,
                        1.66,
                        896,
                        886};
const Real kRealTurfB{"turf B",
                      131.0 / 65.536,
                      590.0 / 65.536,
                      {0.155, 0.170, 0.187, 0.176, 0.207, 0.221, 0.239, 0.236, 0.272, N},
                      {-0.01, 0.01, 0.10, 0.05, 0.11, 0.12, 0.09, 0.35, 0.33, N},
                      {1.07, 0.87, 0.41, 0.23, 0.13, -0.08, -0.28, -0.75, -1.18},
                      0.116,
                      0.0131,
                      -0.156,
                      0.93,
                      0.49,
                      0.59,
                      0.19,
                      0.01,
                      -0.70,
                      1.83,
                      {2.45, 2.72, 3.43, 4.29, 5.00, 5.49, 6.29, 6.75, 7.38, 7.87, 7.81, N},
                      0.189,
                      0.191,
                      0.335,
                      1.22,
                      940,
                      880};

const Real& real_for(rs::Terrain t) {
  switch (t) {
    case rs::Terrain::kCarpet:
      return kRealCarpetB;
    case rs::Terrain::kStyrofoam:
      return kRealStyroB;
    case rs::Terrain::kGravel:
      return kRealGravelA;
    case rs::Terrain::kTurf:
      return kRealTurfB;
  }
  return kRealCarpetB;
}

const double kDiffEdges[10] = {-11, -6, -4, -2, -0.5, 0.5, 2, 4, 6, 11};
const char* kDiffLabels[9] = {"[-11, -6)", "[-6, -4)", "[-4, -2)", "[-2, -0.5)", "[-0.5, 0.5)",
                              "[0.5, 2)",  "[2, 4)",   "[4, 6)",   "[6, 11)"};

// ---- simulated data -------------------------------------------------------------------------
struct Row {            // one logged 10 Hz step
  double cmd_l, cmd_r;  // Hz (a_t, applied during (t, t+1])
  double x, y, yaw;
  std::int32_t pos_l, pos_r;
  std::int16_t gyro_z, vbat;
};

struct Transition {
  double sum, diff;           // (L+R)/2, L-R of a_t [Hz]
  double v_fwd, w_z;          // over (t, t+1]
  double f[2];                // crank rate L, R [Hz]
  double a[2], a1[2], a2[2];  // a_t, a_{t-1}, a_{t-2} per side [Hz]
  bool has_lag2;
  double gyro_z_next;
  double vbat;
};

double wrap(double a) {
  while (a > kPi)
    a -= 2 * kPi;
  while (a < -kPi)
    a += 2 * kPi;
  return a;
}

struct Uniform {  // the policy's own random stream (xorshift)
  std::uint64_t s;
  double next() {
    s ^= s << 13;
    s ^= s >> 7;
    s ^= s << 17;
    return static_cast<double>(s >> 11) * (1.0 / 9007199254740992.0);
  }
  double in(double lo, double hi) { return lo + (hi - lo) * next(); }
};

std::vector<Transition> run_terrain(rs::Terrain t, const rs::SimSettings& base, int rollouts,
                                    std::uint64_t seed, double command_delay) {
  const Real& real = real_for(t);
  rs::SimSettings cfg = base;
  cfg.arena.cells = {t};
  cfg.arena.nx = cfg.arena.ny = 1;
  rs::Simulator sim(cfg);
  Uniform u{seed * 7919 + 17 + static_cast<std::uint64_t>(t)};
  const double lo = real.min_hz * rs::kCountsPerMsPerHz;  // counts per ms
  const double hi = real.max_hz * rs::kCountsPerMsPerHz;
  std::vector<Transition> out;
  for (int r = 0; r < rollouts; ++r) {
    const double ang = u.in(-kPi, kPi);
    const double rad = 0.5 * std::sqrt(u.next());
    sim.reset(seed * 1000 + static_cast<std::uint64_t>(r),
              {rad * std::cos(ang), rad * std::sin(ang), u.in(-kPi, kPi)});
    std::vector<Row> rows;
    double cmd[2] = {0.0, 0.0};
    for (int step = 0; step < 50; ++step) {
      // Policy (automated_data_collect.py): uniform inside 0.8 m of the centre, else steer back.
      if (step > 0) {
        const rs::GroundTruth g = sim.ground_truth();
        const double dist = std::hypot(g.position[0], g.position[1]);
        if (dist < 0.8) {
          cmd[0] = u.in(lo, hi);
          cmd[1] = u.in(lo, hi);
        } else {
          const double to_centre = std::atan2(-g.position[1], -g.position[0]);
          const bool left = wrap(to_centre - g.yaw) > 0.0;
          const double slow = u.in(lo, lo + 100.0);
          const double fast = u.in(hi - 100.0, hi);
          cmd[0] = left ? slow : fast;
          cmd[1] = left ? fast : slow;
        }
      }
      const auto il = static_cast<std::int32_t>(cmd[0]);  // pack('hh') truncates
      const auto ir = static_cast<std::int32_t>(cmd[1]);
      const rs::RobotTelemetry tel = sim.telemetry();
      const rs::GroundTruth g = sim.ground_truth();
      rows.push_back({il / rs::kCountsPerMsPerHz, ir / rs::kCountsPerMsPerHz, g.position[0],
                      g.position[1], g.yaw, tel.posL, tel.posR, tel.gyroZ, tel.vBatt});
      // The command reaches the robot command_delay after the state was sampled.
      sim.advance(command_delay);
      if (step == 0) {
        sim.stop_motors();
      } else {
        sim.set_velocity_setpoint(il, ir);
      }
      sim.advance(0.1 - command_delay);
    }
    for (std::size_t i = 2; i + 1 < rows.size(); ++i) {
      const Row& a = rows[i];
      const Row& b = rows[i + 1];
      Transition tr{};
      tr.sum = 0.5 * (a.cmd_l + a.cmd_r);
      tr.diff = a.cmd_l - a.cmd_r;
      const double h = a.yaw + 0.5 * wrap(b.yaw - a.yaw);
      tr.v_fwd = ((b.x - a.x) * std::cos(h) + (b.y - a.y) * std::sin(h)) / 0.1;
      tr.w_z = wrap(b.yaw - a.yaw) / 0.1;
      tr.f[0] = (b.pos_l - a.pos_l) / 65536.0 / 0.1;
      tr.f[1] = (b.pos_r - a.pos_r) / 65536.0 / 0.1;
      tr.a[0] = a.cmd_l;
      tr.a[1] = a.cmd_r;
      tr.a1[0] = rows[i - 1].cmd_l;
      tr.a1[1] = rows[i - 1].cmd_r;
      tr.has_lag2 = i >= 3;
      tr.a2[0] = tr.has_lag2 ? rows[i - 2].cmd_l : 0.0;
      tr.a2[1] = tr.has_lag2 ? rows[i - 2].cmd_r : 0.0;
      tr.gyro_z_next = b.gyro_z;
      tr.vbat = a.vbat;
      out.push_back(tr);
    }
  }
  return out;
}

// ---- statistics -----------------------------------------------------------------------------
double mean(const std::vector<double>& v) {
  if (v.empty())
    return kNaN;
  double s = 0;
  for (double x : v)
    s += x;
  return s / static_cast<double>(v.size());
}
double sd(const std::vector<double>& v) {
  if (v.size() < 2)
    return kNaN;
  const double m = mean(v);
  double s = 0;
  for (double x : v)
    s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
double quantile(std::vector<double> v, double q) {
  if (v.empty())
    return kNaN;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

// Least squares y = X b: the calibration library's solver (the new cells use the same).
std::vector<double> lstsq(const std::vector<std::vector<double>>& x, const std::vector<double>& y) {
  return rd::least_squares(x, y, x.empty() ? 0 : x[0].size());
}

std::string num(double v, int prec = 3) {
  if (std::isnan(v))
    return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%+.*f", prec, v);
  return buf;
}
std::string unum(double v, int prec = 3) {
  if (std::isnan(v))
    return "";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", prec, v);
  return buf;
}
struct Score {
  int ok = 0, out = 0;
  int gaps = 0;  // new cells out of tolerance that are known gaps (kKnownGaps), not counted in out
};

// New cells the twin does not meet yet (docs/simulator.md, "New calibration cells"; issue 16's
// physics work): terrain and the start of the metric's name. They are printed as known gaps and
// do not fail --check; every other scored cell does. Remove an entry once the twin meets it.
struct KnownGap {
  const char* terrain;  // nullptr: every terrain
  const char* metric_prefix;
};
constexpr KnownGap kKnownGaps[] = {
    // The real spectra are nearly flat: the argmax jumps between neighbouring 0.3125 Hz bins.
    {nullptr, "b. yaw-rate PSD peak frequency"},
    // The twin puts 2-4x the real power into the lowest bins on gravel and turf.
    {"gravel", "b. yaw-rate PSD at the peak"},
    {"turf", "b. yaw-rate PSD at the peak"},
};
std::string g_cell_terrain;  // terrain of the new-cells table being printed

bool known_gap(const std::string& terrain, const char* metric) {
  for (const KnownGap& g : kKnownGaps) {
    if ((g.terrain == nullptr || terrain == g.terrain) &&
        std::strncmp(metric, g.metric_prefix, std::strlen(g.metric_prefix)) == 0)
      return true;
  }
  return false;
}
std::string ratio(double sim, double real, Score* sc) {
  if (std::isnan(sim) || std::isnan(real) || std::abs(real) < 1e-9)
    return "";
  const double r = sim / real;
  const bool ok = r >= 1.0 / 1.5 && r <= 1.5;
  if (sc != nullptr)
    (ok ? sc->ok : sc->out)++;
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.2f%s", r, ok ? "" : " **OUT**");
  return buf;
}

void report(rs::Terrain t, const std::vector<Transition>& tr, Score* total) {
  const Real& real = real_for(t);
  Score sc;
  std::printf("\n### %s (sim) vs %s (real): %zu transitions\n\n", rs::terrain_name(t), real.group,
              tr.size());

  // Section 2.
  std::printf(
      "(L+R)/2 bins (STATS §2): n, mean v_fwd [m/s] sim / real / ratio; mean w_z [rad/s]"
      " sim / real\n\n");
  std::printf("| (L+R)/2 Hz | n | v_fwd sim | v_fwd real | ratio | w_z sim | w_z real |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  for (int b = 0; b < 10; ++b) {
    const double lo = 2.0 + b;
    std::vector<double> v, w;
    for (const auto& x : tr) {
      if (x.sum >= lo && x.sum < lo + 1) {
        v.push_back(x.v_fwd);
        w.push_back(x.w_z);
      }
    }
    if (v.size() < 20 || std::isnan(real.v_sum[b]))
      continue;
    std::printf("| %g-%g | %zu | %s±%s | %s | %s | %s | %s |\n", lo, lo + 1, v.size(),
                unum(mean(v)).c_str(), unum(sd(v)).c_str(), unum(real.v_sum[b]).c_str(),
                ratio(mean(v), real.v_sum[b], &sc).c_str(), num(mean(w), 2).c_str(),
                num(real.w_sum[b], 2).c_str());
  }

  // Section 3.
  std::printf("\n(L-R) bins (STATS §3): mean w_z [rad/s] sim / real (+ = CCW)\n\n");
  std::printf("| (L-R) Hz | n | w_z sim | w_z real | same sign |\n|---|---|---|---|---|\n");
  int sign_ok = 0, sign_n = 0;
  for (int b = 0; b < 9; ++b) {
    std::vector<double> w;
    for (const auto& x : tr) {
      if (x.diff >= kDiffEdges[b] && x.diff < kDiffEdges[b + 1])
        w.push_back(x.w_z);
    }
    if (w.size() < 20)
      continue;
    const double mw = mean(w);
    std::string same;
    if (std::abs(real.w_diff[b]) >= 0.3) {
      const bool s = (mw > 0) == (real.w_diff[b] > 0);
      same = s ? "yes" : "NO";
      sign_n++;
      sign_ok += s ? 1 : 0;
    }
    std::printf("| %s | %zu | %s | %s | %s |\n", kDiffLabels[b], w.size(), num(mw, 2).c_str(),
                num(real.w_diff[b], 2).c_str(), same.c_str());
  }

  // Fits.
  std::vector<std::vector<double>> xs, xd;
  std::vector<double> yv, yw;
  for (const auto& x : tr) {
    xs.push_back({1.0, x.sum});
    yv.push_back(x.v_fwd);
    xd.push_back({x.diff});
    yw.push_back(x.w_z);
  }
  const auto cv = lstsq(xs, yv);
  const auto kw = lstsq(xd, yw);
  std::printf("\nFits: v_fwd = c0 + c1*(L+R)/2, w_z = k*(L-R)\n\n");
  std::printf("| figure | sim | real | ratio |\n|---|---|---|---|\n");
  std::printf("| c0 [m/s] | %s | %s | %s |\n", unum(cv[0]).c_str(), unum(real.c0).c_str(),
              ratio(cv[0], real.c0, nullptr).c_str());
  std::printf("| c1 [m/s per Hz] | %s | %s | %s |\n", unum(cv[1], 4).c_str(),
              unum(real.c1, 4).c_str(), ratio(cv[1], real.c1, nullptr).c_str());
  std::printf("| k [rad/s per Hz] | %s | %s | %s |\n", num(kw[0]).c_str(), num(real.k).c_str(),
              ratio(kw[0], real.k, &sc).c_str());

  // Section 4.
  std::vector<double> ratios, errs;
  std::vector<std::vector<double>> xl;
  std::vector<double> yl;
  std::vector<double> fbin[12];
  for (const auto& x : tr) {
    for (int s = 0; s < 2; ++s) {
      if (x.a[s] > 0.5)
        ratios.push_back(x.f[s] / x.a[s]);
      errs.push_back(x.f[s] - x.a[s]);
      if (x.has_lag2) {
        xl.push_back({1.0, x.a[s], x.a1[s], x.a2[s]});
        yl.push_back(x.f[s]);
      }
      const int b = static_cast<int>(std::floor(x.a[s])) - 1;
      if (b >= 0 && b < 12)
        fbin[b].push_back(x.f[s]);
    }
  }
  const auto bl = lstsq(xl, yl);
  double rms = 0;
  for (double e : errs)
    rms += e * e;
  rms = std::sqrt(rms / static_cast<double>(std::max<std::size_t>(1, errs.size())));
  std::printf("\nCrank tracking (STATS §4), left and right pooled\n\n");
  std::printf("| figure | sim | real | ratio |\n|---|---|---|---|\n");
  std::printf("| median f/a_t | %s | %s | %s |\n", unum(quantile(ratios, 0.5)).c_str(),
              unum(real.median_ratio, 2).c_str(),
              ratio(quantile(ratios, 0.5), real.median_ratio, &sc).c_str());
  std::printf("| mean err [Hz] | %s | %s | |\n", num(mean(errs), 2).c_str(),
              num(real.mean_err, 2).c_str());
  std::printf("| RMS err [Hz] | %s | %s | %s |\n", unum(rms, 2).c_str(),
              unum(real.rms_err, 2).c_str(), ratio(rms, real.rms_err, nullptr).c_str());
  std::printf("| lag b0 [Hz] | %s | %s | |\n", num(bl[0], 2).c_str(), num(real.b0, 2).c_str());
  std::printf("| lag b1 (a_t) | %s | %s | %s |\n", unum(bl[1], 2).c_str(), unum(real.b1, 2).c_str(),
              ratio(bl[1], real.b1, nullptr).c_str());
  std::printf("| lag b2 (a_t-1) | %s | %s | %s |\n", unum(bl[2], 2).c_str(),
              unum(real.b2, 2).c_str(), ratio(bl[2], real.b2, nullptr).c_str());
  std::printf("| lag b3 (a_t-2) | %s | %s | |\n", num(bl[3], 2).c_str(), num(real.b3, 2).c_str());
  std::printf("\n| setpoint Hz | n | mean f sim | mean f real | ratio |\n|---|---|---|---|---|\n");
  for (int b = 0; b < 12; ++b) {
    if (fbin[b].size() < 20 || std::isnan(real.f_set[b]))
      continue;
    std::printf("| %d-%d | %zu | %s | %s | %s |\n", b + 1, b + 2, fbin[b].size(),
                unum(mean(fbin[b]), 2).c_str(), unum(real.f_set[b], 2).c_str(),
                ratio(mean(fbin[b]), real.f_set[b], &sc).c_str());
  }

  // Section 7.
  std::vector<double> v, aw, vb;
  std::vector<std::vector<double>> xg;
  std::vector<double> yg;
  for (const auto& x : tr) {
    v.push_back(x.v_fwd);
    aw.push_back(std::abs(x.w_z));
    vb.push_back(x.vbat);
    xg.push_back({1.0, x.w_z});
    yg.push_back(x.gyro_z_next);
  }
  const auto gs = lstsq(xg, yg);
  std::printf("\nSummary (STATS §7)\n\n| figure | sim | real | ratio |\n|---|---|---|---|\n");
  std::printf("| v_fwd mean [m/s] | %s | %s | %s |\n", unum(mean(v)).c_str(),
              unum(real.v_mean).c_str(), ratio(mean(v), real.v_mean, &sc).c_str());
  std::printf("| v_fwd p50 | %s | %s | %s |\n", unum(quantile(v, 0.5)).c_str(),
              unum(real.v_p50).c_str(), ratio(quantile(v, 0.5), real.v_p50, nullptr).c_str());
  std::printf("| v_fwd p90 | %s | %s | %s |\n", unum(quantile(v, 0.9)).c_str(),
              unum(real.v_p90).c_str(), ratio(quantile(v, 0.9), real.v_p90, nullptr).c_str());
  std::printf("| mean abs w_z [rad/s] | %s | %s | %s |\n", unum(mean(aw), 2).c_str(),
              unum(real.abs_w, 2).c_str(), ratio(mean(aw), real.abs_w, &sc).c_str());
  std::printf("| gyroZ slope [LSB per rad/s] | %s | %s | %s |\n", unum(gs[1], 0).c_str(),
              unum(real.gyro_slope, 0).c_str(), ratio(gs[1], real.gyro_slope, nullptr).c_str());
  std::printf("| median vBat raw | %s | %s | %s |\n", unum(quantile(vb, 0.5), 0).c_str(),
              unum(real.vbat, 0).c_str(), ratio(quantile(vb, 0.5), real.vbat, nullptr).c_str());
  std::printf("\nyaw sign agreement (bins with |real| >= 0.3 rad/s): %d of %d\n", sign_ok, sign_n);
  std::printf("scored cells within 1.5x: %d of %d\n", sc.ok, sc.ok + sc.out);
  total->ok += sc.ok;
  total->out += sc.out;
}

// ---- new cells: same code on the real logs and on replayed simulated rollouts ---------------
constexpr std::size_t kMinBinSamples = 50;  // oscillation bins scored when both sides have this

rd::LabGroup group_for(rs::Terrain t) {
  return t == rs::Terrain::kGravel ? rd::LabGroup::kA : rd::LabGroup::kB;
}

bool in_group(const std::string& name, const std::string& terrain, rd::LabGroup g) {
  return name.rfind(terrain + "_", 0) == 0 && rd::lab_group(name) == g;
}

struct LabLogs {
  rd::Dataset rows;
  std::vector<rd::LabRolloutCommands> commands;
};

// One row of the new-cells table; scored when `scored`.
void cell(const char* metric, std::size_t n_sim, std::size_t n_real, double sim, double real,
          int prec, bool scored, Score* sc) {
  std::string r, pass;
  if (!std::isnan(sim) && !std::isnan(real) && std::abs(real) > 1e-12) {
    const double q = sim / real;
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.2f", q);
    r = buf;
    if (scored) {
      const bool ok = q >= 1.0 / 1.5 && q <= 1.5;
      const bool gap = !ok && known_gap(g_cell_terrain, metric);
      pass = ok ? "pass" : gap ? "**FAIL** (known gap)" : "**FAIL**";
      (ok ? sc->ok : gap ? sc->gaps : sc->out)++;
    }
  } else if (scored) {
    pass = "**FAIL** (no value)";
    sc->out++;
  }
  if (!scored && pass.empty())
    pass = "(not scored)";
  std::printf("| %s | %zu | %zu | %s | %s | %s | %s |\n", metric, n_sim, n_real,
              num(sim, prec).c_str(), num(real, prec).c_str(), r.c_str(), pass.c_str());
}

std::string psd_line(const rd::YawSpectrum& s) {
  std::string out;
  for (std::size_t k = 1; k < s.psd.size(); ++k) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%s%.3f", k > 1 ? " " : "", s.psd[k]);
    out += buf;
  }
  return out;
}

void report_new_cells(rs::Terrain t, const rs::SimSettings& base, const LabLogs& lab, int rollouts,
                      std::uint64_t seed, double command_delay, Score* total) {
  const std::string terrain = rs::terrain_name(t);
  g_cell_terrain = terrain;
  const rd::LabGroup g = group_for(t);
  // Real side: the group's imported rows.
  std::vector<std::int32_t> ids;
  for (const auto& [id, name] : lab.rows.info.rollout_names)
    if (in_group(name, terrain, g))
      ids.push_back(id);
  const rd::Dataset real_rows = rd::select_rollouts(lab.rows, ids);
  const std::vector<rd::CalibrationStep> real = rd::calibration_steps(real_rows);
  // Simulated side: replay `rollouts` of the group's command sequences, evenly spread over them
  // (every session represented), from step 0 (stopped) as recorded.
  std::vector<const rd::LabRolloutCommands*> pool;
  for (const auto& c : lab.commands)
    if (in_group(c.name, terrain, g))
      pool.push_back(&c);
  rd::CollectionSettings cs;
  cs.sim = base;
  cs.sim.arena.cells = {t};
  cs.sim.arena.nx = cs.sim.arena.ny = 1;
  cs.rollouts = static_cast<std::size_t>(rollouts);
  cs.steps = 50;
  cs.seed = seed;
  cs.threads = 2;  // collect's result does not depend on the thread count
  cs.command_delay = command_delay;
  const std::size_t n_replay = std::min(pool.size(), cs.rollouts);
  for (std::size_t i = 0; i < n_replay; ++i)
    cs.replay.push_back(pool[i * pool.size() / n_replay]->actions);
  rd::CollectionReport rep;
  const rd::Dataset sim_rows = rd::collect(cs, &rep);
  const std::vector<rd::CalibrationStep> sim = rd::calibration_steps(sim_rows, 2);

  const rd::CalibrationSettings settings;
  const rd::CalibrationCells cs_sim = rd::calibration_cells(sim, settings);
  const rd::CalibrationCells cs_real = rd::calibration_cells(real, settings);

  std::printf(
      "\n### NEW cells, %s (sim, %zu replayed real command sequences of %zu, %zu diverged) vs "
      "%s %s (real, %zu rollouts)\n\n",
      terrain.c_str(), rep.rollouts, pool.size(), rep.diverged_rollouts, terrain.c_str(),
      rd::lab_group_name(g), ids.size());
  std::printf("| metric | n sim | n real | sim | real | ratio | pass (within 1.5x) |\n");
  std::printf("|---|---|---|---|---|---|---|\n");
  Score sc;
  for (int which = 0; which < 2; ++which) {
    for (std::size_t b = 0; b < cs_sim.oscillation.size(); ++b) {
      const rd::OscillationBin& s = cs_sim.oscillation[b];
      const rd::OscillationBin& r = cs_real.oscillation[b];
      if (s.n < kMinBinSamples && r.n < kMinBinSamples)
        continue;
      char name[96];
      std::snprintf(name, sizeof(name), "a. %s sd [rad], (L+R)/2 of a_t-1 %g-%g Hz",
                    which == 0 ? "roll" : "pitch", s.lo, s.hi);
      const bool scored = s.n >= kMinBinSamples && r.n >= kMinBinSamples;
      cell(name, s.n, r.n, which == 0 ? s.roll_sd : s.pitch_sd, which == 0 ? r.roll_sd : r.pitch_sd,
           3, scored, &sc);
    }
  }
  const rd::YawSpectrum& ps = cs_sim.spectrum;
  const rd::YawSpectrum& pr = cs_real.spectrum;
  cell("b. yaw-rate PSD peak frequency [Hz]", ps.segments, pr.segments, ps.peak_hz, pr.peak_hz, 3,
       true, &sc);
  cell("b. yaw-rate PSD at the peak [(rad/s)^2/Hz]", ps.segments, pr.segments, ps.peak_power,
       pr.peak_power, 3, true, &sc);
  cell("b. yaw-rate variance (PSD integral) [(rad/s)^2]", ps.segments, pr.segments, ps.variance,
       pr.variance, 3, false, &sc);
  cell("b. yaw-rate PSD centroid [Hz]", ps.segments, pr.segments, ps.centroid_hz, pr.centroid_hz, 3,
       false, &sc);
  cell("c. crank lag b2 (a_t-1)", cs_sim.lag.n, cs_real.lag.n, cs_sim.lag.b2, cs_real.lag.b2, 3,
       true, &sc);
  cell("c. crank lag b0 [Hz]", cs_sim.lag.n, cs_real.lag.n, cs_sim.lag.b0, cs_real.lag.b0, 3, false,
       &sc);
  cell("c. crank lag b1 (a_t)", cs_sim.lag.n, cs_real.lag.n, cs_sim.lag.b1, cs_real.lag.b1, 3,
       false, &sc);
  cell("c. crank lag b3 (a_t-2)", cs_sim.lag.n, cs_real.lag.n, cs_sim.lag.b3, cs_real.lag.b3, 3,
       false, &sc);
  cell("c. yaw lag b1 (R-L of a_t) [rad/s per Hz]", cs_sim.yaw_lag.n, cs_real.yaw_lag.n,
       cs_sim.yaw_lag.b1, cs_real.yaw_lag.b1, 3, false, &sc);
  cell("c. yaw lag b2 (R-L of a_t-1) [rad/s per Hz]", cs_sim.yaw_lag.n, cs_real.yaw_lag.n,
       cs_sim.yaw_lag.b2, cs_real.yaw_lag.b2, 3, false, &sc);
  cell("c. yaw lag b3 (R-L of a_t-2) [rad/s per Hz]", cs_sim.yaw_lag.n, cs_real.yaw_lag.n,
       cs_sim.yaw_lag.b3, cs_real.yaw_lag.b3, 3, false, &sc);
  cell("d. mean yaw rate, abs(L-R) of a_t < 0.5 Hz [rad/s]", cs_sim.drift.n, cs_real.drift.n,
       cs_sim.drift.mean, cs_real.drift.mean, 3, true, &sc);
  cell("d. its standard error [rad/s]", cs_sim.drift.n, cs_real.drift.n,
       cs_sim.drift.standard_error, cs_real.drift.standard_error, 3, false, &sc);
  cell("e. speed per Hz c1 [m/s per Hz]", cs_sim.speed.n, cs_real.speed.n, cs_sim.speed.slope,
       cs_real.speed.slope, 4, true, &sc);
  cell("e. intercept c0 [m/s]", cs_sim.speed.n, cs_real.speed.n, cs_sim.speed.intercept,
       cs_real.speed.intercept, 3, false, &sc);
  std::string freqs;
  for (std::size_t k = 1; k < ps.frequency.size(); ++k)
    freqs += (k > 1 ? " " : "") + unum(ps.frequency[k], 3);
  std::printf("\nyaw-rate PSD [(rad/s)^2/Hz] at %s Hz:\n", freqs.c_str());
  std::printf("  sim:  %s\n  real: %s\n", psd_line(ps).c_str(), psd_line(pr).c_str());
  std::printf("\nNEW scored cells within 1.5x (%s): %d of %d (%d of them known gaps)\n",
              terrain.c_str(), sc.ok, sc.ok + sc.out + sc.gaps, sc.gaps);
  total->ok += sc.ok;
  total->out += sc.out;
  total->gaps += sc.gaps;
}

// ---- cell f: cross-terrain transfer, same code on the real logs and on the twin ---------------
std::string session_of_name(const std::string& name) {
  return name.substr(0, name.find('/'));
}

void print_transfer_matrix(const char* what, const rd::TransferResult& t,
                           const std::vector<rs::Terrain>& terrains) {
  std::printf("\n%s: k = 5 position RMSE [m], row = trained on, column = evaluated on\n\n| |",
              what);
  for (rs::Terrain b : terrains)
    std::printf(" %s |", rs::terrain_name(b));
  std::printf("\n|---|");
  for (std::size_t b = 0; b < terrains.size(); ++b)
    std::printf("---|");
  std::printf("\n");
  for (std::size_t a = 0; a < terrains.size(); ++a) {
    std::printf("| %s (%zu train / %zu test rollouts, %zu / %zu sessions) |",
                rs::terrain_name(terrains[a]), t.train_rollouts[a], t.test_rollouts[a],
                t.train_sessions[a], t.test_sessions[a]);
    for (std::size_t b = 0; b < terrains.size(); ++b)
      std::printf(" %.4f |", t.error[a][b]);
    std::printf("\n");
  }
}

void report_transfer(const std::vector<rs::Terrain>& terrains, const rs::SimSettings& base,
                     const LabLogs& lab, std::uint64_t seed, int epochs, double command_delay,
                     Score* total) {
  std::vector<std::int32_t> labels;
  for (rs::Terrain t : terrains)
    labels.push_back(static_cast<std::int32_t>(t));
  // Real: the matched groups' imported rows.
  std::vector<std::int32_t> ids;
  for (const auto& [id, name] : lab.rows.info.rollout_names)
    for (rs::Terrain t : terrains)
      if (in_group(name, rs::terrain_name(t), group_for(t)))
        ids.push_back(id);
  const rd::Dataset real = rd::select_rollouts(lab.rows, ids);
  // Twin: every command sequence of the matched groups replayed once; each simulated rollout
  // belongs to the session of the sequence it replays. Steps 0-1 dropped as the importer does.
  std::map<std::int32_t, std::string> sim_session;
  rd::Dataset sim;
  for (rs::Terrain t : terrains) {
    rd::CollectionSettings cs;
    cs.sim = base;
    cs.sim.arena.cells = {t};
    cs.sim.arena.nx = cs.sim.arena.ny = 1;
    cs.steps = 50;
    cs.seed = seed;
    cs.threads = 2;  // collect's result does not depend on the thread count
    cs.first_rollout_id = 100000 * (static_cast<std::int32_t>(t) + 1);
    cs.command_delay = command_delay;
    for (const auto& c : lab.commands) {
      if (!in_group(c.name, rs::terrain_name(t), group_for(t)))
        continue;
      sim_session[cs.first_rollout_id + static_cast<std::int32_t>(cs.replay.size())] =
          session_of_name(c.name);
      cs.replay.push_back(c.actions);
    }
    cs.rollouts = cs.replay.size();
    const rd::Dataset d = rd::collect(cs);
    for (std::size_t i = 0; i < d.size(); ++i)
      if (d.step[i] >= 2)
        sim.add_row(d.t[i], d.rollout[i], d.step[i], static_cast<std::int32_t>(t), d.states[i],
                    d.actions[i]);
  }
  rd::TransferSettings ts;
  ts.epochs = epochs;
  ts.seed = seed;
  std::fprintf(stderr, "transfer: training %zu plain models per side, %d epochs...\n",
               terrains.size(), epochs);
  const rd::TransferResult tr_real = rd::transfer_ratios(
      real, labels,
      [&](std::int32_t id) { return session_of_name(lab.rows.info.rollout_names.at(id)); }, ts);
  const rd::TransferResult tr_sim = rd::transfer_ratios(
      sim, labels, [&](std::int32_t id) { return sim_session.at(id); }, ts);

  std::printf(
      "\n## NEW cell f: cross-terrain transfer ratio (plain %dx%d model, %d epochs, sessions "
      "split 80/20, seed %llu)\n",
      ts.hidden[0], ts.hidden.size() > 1 ? ts.hidden[1] : 0, ts.epochs,
      static_cast<unsigned long long>(seed));
  print_transfer_matrix("real", tr_real, terrains);
  print_transfer_matrix("sim", tr_sim, terrains);
  std::printf(
      "\nratio = error(trained on A, on B) / error(trained on B, on B)\n\n"
      "| trained on A | evaluated on B | sim ratio | real ratio | sim / real | pass (within 1.5x)"
      " | real >= 1.2: sim >= 1.2 |\n|---|---|---|---|---|---|---|\n");
  Score sc;
  int above_ok = 0, above_n = 0;
  for (std::size_t a = 0; a < terrains.size(); ++a) {
    for (std::size_t b = 0; b < terrains.size(); ++b) {
      if (a == b)
        continue;
      const double rs_ = tr_sim.ratio[a][b], rr = tr_real.ratio[a][b];
      const double q = rs_ / rr;
      const bool ok = q >= 1.0 / 1.5 && q <= 1.5;
      (ok ? sc.ok : sc.out)++;
      std::string above;
      if (rr >= 1.2) {
        ++above_n;
        above_ok += rs_ >= 1.2 ? 1 : 0;
        above = rs_ >= 1.2 ? "yes" : "**NO**";
      }
      std::printf("| %s | %s | %.2f | %.2f | %.2f | %s | %s |\n", rs::terrain_name(terrains[a]),
                  rs::terrain_name(terrains[b]), rs_, rr, q, ok ? "pass" : "**FAIL**",
                  above.c_str());
    }
  }
  std::printf("\ntransfer cells within 1.5x: %d of %d; sim >= 1.2 where real >= 1.2: %d of %d\n",
              sc.ok, sc.ok + sc.out, above_ok, above_n);
  total->ok += sc.ok;
  total->out += sc.out;
}

bool apply_setting(rs::SimSettings* c, const std::string& kv) {
  const auto eq = kv.find('=');
  if (eq == std::string::npos)
    return false;
  const std::string k = kv.substr(0, eq);
  const double v = std::atof(kv.c_str() + eq + 1);
  auto& tp = c->arena.params;
  const std::map<std::string, double*> keys = {
      {"p_div", &c->firmware.p_div},
      {"i_div", &c->firmware.i_div},
      {"d_div", &c->firmware.d_div},
      {"i_term_limit", &c->firmware.i_term_limit},
      {"motor_k", &c->motor.k},
      {"motor_r", &c->motor.resistance},
      {"motor_friction", &c->motor.friction},
      {"motor_viscous", &c->motor.viscous},
      {"armature", &c->motor.armature},
      {"leg_radius", &c->robot.leg_radius},
      {"toe_spread", &c->robot.toe_spread},
      {"hip_z", &c->robot.hip_z},
      {"hip_y", &c->robot.hip_y},
      {"hip_spacing", &c->robot.hip_spacing},
      {"body_height", &c->robot.body_height},
      {"yaw_dist", &c->robot.yaw_disturbance},
      {"yaw_tau", &c->robot.yaw_disturbance_tau},
      {"yaw_bias", &c->robot.yaw_bias_torque},
      {"shell_mu", &c->robot.shell_friction},
      {"toe_radius", &c->robot.toe_radius},
      {"com_x", &c->robot.com_x},
      {"com_y", &c->robot.com_y},
      {"body_mass", &c->robot.body_mass},
      {"timestep", &c->timestep},
      {"carpet_mu", &tp[0].friction},
      {"styrofoam_mu", &tp[1].friction},
      {"gravel_mu", &tp[2].friction},
      {"turf_mu", &tp[3].friction},
      {"carpet_tc", &tp[0].solref_timeconst},
      {"styrofoam_tc", &tp[1].solref_timeconst},
      {"gravel_tc", &tp[2].solref_timeconst},
      {"turf_tc", &tp[3].solref_timeconst},
      {"turf_dr", &tp[3].solref_dampratio},
      {"turf_width", &tp[3].solimp_width},
      {"turf_d0", &tp[3].solimp_d0},
      {"carpet_drift", &tp[0].drift_torque},
      {"styrofoam_drift", &tp[1].drift_torque},
      {"gravel_drift", &tp[2].drift_torque},
      {"turf_drift", &tp[3].drift_torque},
      {"carpet_brush", &tp[0].brush_force},
      {"styrofoam_brush", &tp[1].brush_force},
      {"gravel_brush", &tp[2].brush_force},
      {"turf_brush", &tp[3].brush_force},
      {"gravel_rough", &tp[2].roughness},
      {"gravel_grid", &tp[2].roughness_grid},
  };
  if (k == "toes") {
    c->robot.toe_count = static_cast<int>(v);
    return true;
  }
  if (k == "restart") {
    c->firmware.restart_reference_on_command = v != 0.0;
    return true;
  }
  if (k == "max_err") {
    c->firmware.max_position_error = static_cast<std::int32_t>(v);
    return true;
  }
  const auto it = keys.find(k);
  if (it == keys.end())
    return false;
  *it->second = v;
  return true;
}

// Steady state: both sides held at one setpoint for 3 s; mean over the last 2 s.
void sweep(rs::Terrain t, const rs::SimSettings& base, std::uint64_t seed) {
  rs::SimSettings cfg = base;
  cfg.arena.cells = {t};
  cfg.arena.nx = cfg.arena.ny = 1;
  rs::Simulator sim(cfg);
  std::printf("\n### %s: steady state, both sides at one setpoint (3 s, last 2 s averaged)\n\n",
              rs::terrain_name(t));
  std::printf(
      "| setpoint Hz | crank L/R Hz | v_fwd m/s | m per rev | w_z rad/s | roll sd rad |"
      " pitch sd rad | mean duty L/R | vBat raw |\n|---|---|---|---|---|---|---|---|---|\n");
  for (double hz : {2.0, 4.0, 6.0, 8.0, 10.0, 12.0}) {
    sim.reset(seed);
    const auto sp = static_cast<std::int32_t>(hz * rs::kCountsPerMsPerHz);
    sim.set_velocity_setpoint(sp, sp);
    sim.advance(1.0);
    const rs::GroundTruth g0 = sim.ground_truth();
    const rs::RobotTelemetry t0 = sim.telemetry();
    std::vector<double> roll, pitch;
    double duty[2] = {0, 0};
    double yaw_acc = 0.0, prev_yaw = g0.yaw;
    for (int i = 0; i < 2000; ++i) {
      sim.advance_ticks(1);
      const rs::GroundTruth g = sim.ground_truth();
      roll.push_back(g.roll);
      pitch.push_back(g.pitch);
      yaw_acc += wrap(g.yaw - prev_yaw);
      prev_yaw = g.yaw;
      duty[0] += sim.telemetry().dcL / 2000.0;
      duty[1] += sim.telemetry().dcR / 2000.0;
    }
    const rs::GroundTruth g1 = sim.ground_truth();
    const rs::RobotTelemetry t1 = sim.telemetry();
    const double fl = (t1.posL - t0.posL) / 65536.0 / 2.0;
    const double fr = (t1.posR - t0.posR) / 65536.0 / 2.0;
    const double h = g0.yaw + 0.5 * wrap(g1.yaw - g0.yaw);
    const double dist = (g1.position[0] - g0.position[0]) * std::cos(h) +
                        (g1.position[1] - g0.position[1]) * std::sin(h);
    std::printf("| %.0f | %.2f / %.2f | %.3f | %.4f | %+.2f | %.3f | %.3f | %.0f / %.0f | %d |\n",
                hz, fl, fr, dist / 2.0, dist / (fl + fr), yaw_acc / 2.0, sd(roll), sd(pitch),
                duty[0], duty[1], t1.vBatt);
  }
}

}  // namespace

int main(int argc, char** argv) {
  int rollouts = 60;
  std::uint64_t seed = 1;
  std::string which = "all";
  rs::SimSettings cfg;
  bool do_sweep = false;
  std::string cells = "all";
  bool do_transfer = false;
  bool check = false;
  int transfer_epochs = 20;
  double command_delay = rd::kLabCommandDelay;
  std::string lab_dir = std::string(ROACHLAB_SHARED_DIR_DEFAULT) + "/data/velociroach-lab";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--cells" && i + 1 < argc) {
      cells = argv[++i];
      if (cells != "old" && cells != "new" && cells != "all") {
        std::fprintf(stderr, "--cells must be old, new or all\n");
        return 2;
      }
    } else if (a == "--lab" && i + 1 < argc) {
      lab_dir = argv[++i];
    } else if (a == "--transfer") {
      do_transfer = true;
    } else if (a == "--check") {
      check = true;
    } else if (a == "--transfer-epochs" && i + 1 < argc) {
      transfer_epochs = std::atoi(argv[++i]);
    } else if (a == "--command-delay" && i + 1 < argc) {
      command_delay = std::atof(argv[++i]);
      if (!(command_delay >= 0.0 && command_delay < 0.1)) {
        std::fprintf(stderr, "--command-delay must be in [0, 0.1) s\n");
        return 2;
      }
    } else if (a == "--rollouts" && i + 1 < argc) {
      rollouts = std::atoi(argv[++i]);
    } else if (a == "--seed" && i + 1 < argc) {
      seed = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--sweep") {
      do_sweep = true;
    } else if (a == "--terrain" && i + 1 < argc) {
      which = argv[++i];
    } else if (a == "--set" && i + 1 < argc) {
      if (!apply_setting(&cfg, argv[++i])) {
        std::fprintf(stderr, "unknown setting %s\n", argv[i]);
        return 2;
      }
    } else if (a == "--help" || a == "-h") {
      std::printf(
          "usage: sim_calibrate [--rollouts N] [--seed S] [--terrain NAME|all] [--sweep]"
          " [--cells old|new|all] [--lab DIR] [--transfer [--transfer-epochs E]] [--check]"
          " [--command-delay S] [--set key=value ...]\n"
          "Old cells: runs the paper's random policy in roachlab_sim and prints the simulated\n"
          "figures beside the real ones of STATS.md (ratio sim/real).\n"
          "New cells (issue 16): replays N of the real rollouts' command sequences per terrain\n"
          "and computes roll/pitch sd per command bin, the yaw-rate spectrum peak, crank lag b2,\n"
          "straight-command yaw drift and speed per Hz with the same code on the simulated\n"
          "rollouts and on the real logs in DIR (default %s).\n"
          "--transfer adds new cell f (part of the new cells): one plain 500x500 model per\n"
          "terrain trained E epochs (default 20) on 80%% of the recording sessions, k = 5 "
          "position\n"
          "error ratios for every ordered terrain pair, on the real logs and on the twin "
          "replaying\n"
          "every real command sequence once (minutes: 2 x 4 models are trained).\n"
          "--check: exit 1 if a scored cell is out of tolerance, except the new cells listed as\n"
          "known gaps (kKnownGaps, docs/simulator.md); the calibration smoke in ctest runs it.\n"
          "--cells picks the old, new or all (default) cells; --sweep prints steady-state speed\n"
          "per held setpoint instead. --set overrides a model parameter (e.g. gravel_mu=0.5,\n"
          "turf_tc=0.08, turf_drift=0.0001). --command-delay: the delay from the state sample\n"
          "to the robot acting on the command, in seconds (default: the calibrated lab delay,\n"
          "roachlab::data::kLabCommandDelay).\n",
          lab_dir.c_str());
      return 0;
    } else {
      std::fprintf(stderr,
                   "usage: sim_calibrate [--rollouts N] [--seed S] [--terrain NAME|all]"
                   " [--sweep] [--cells old|new|all] [--lab DIR] [--transfer]"
                   " [--transfer-epochs E] [--check] [--command-delay S] [--set key=value]\n");
      return 2;
    }
  }
  std::vector<rs::Terrain> terrains;
  if (which == "all") {
    terrains = {rs::Terrain::kCarpet, rs::Terrain::kStyrofoam, rs::Terrain::kGravel,
                rs::Terrain::kTurf};
  } else {
    rs::Terrain t{};
    if (!rs::terrain_from_name(which, &t)) {
      std::fprintf(stderr, "unknown terrain %s\n", which.c_str());
      return 2;
    }
    terrains = {t};
  }
  std::printf("## sim_calibrate: %d rollouts x 50 steps per terrain, seed %llu\n", rollouts,
              static_cast<unsigned long long>(seed));
  if (do_sweep) {
    for (rs::Terrain t : terrains)
      sweep(t, cfg, seed);
    return 0;
  }
  int failed_cells = 0;
  if (cells != "new") {
    Score total;
    for (rs::Terrain t : terrains) {
      report(t, run_terrain(t, cfg, rollouts, seed, command_delay), &total);
    }
    std::printf("\nTOTAL scored cells within 1.5x: %d of %d\n", total.ok, total.ok + total.out);
    failed_cells += total.out;
  }
  if (cells != "old") {
    LabLogs lab;
    try {
      lab.rows = rd::import_lab_logs(lab_dir);
      lab.commands = rd::read_lab_commands(lab_dir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "sim_calibrate: cannot read the real lab logs: %s\n", e.what());
      return 1;
    }
    std::printf(
        "\n## NEW cells (issue 16): the same code on replayed simulated rollouts and on"
        " the real logs (%s)\n",
        lab_dir.c_str());
    Score total;
    for (rs::Terrain t : terrains)
      report_new_cells(t, cfg, lab, rollouts, seed, command_delay, &total);
    if (do_transfer) {
      if (terrains.size() < 2) {
        std::fprintf(stderr, "--transfer needs at least two terrains (--terrain all)\n");
        return 2;
      }
      report_transfer(terrains, cfg, lab, seed, transfer_epochs, command_delay, &total);
    }
    std::printf("\nTOTAL NEW scored cells within 1.5x: %d of %d (%d of them known gaps)\n",
                total.ok, total.ok + total.out + total.gaps, total.gaps);
    failed_cells += total.out;
  }
  if (check && failed_cells > 0) {
    std::printf("\nCHECK FAILED: %d scored cell(s) out of tolerance (not known gaps)\n",
                failed_cells);
    return 1;
  }
  if (check)
    std::printf("\nCHECK PASSED: every scored cell within tolerance or a known gap\n");
  return 0;
}
