// Firmware pieces of roachlab_sim without MuJoCo: PID, battery, arena grid.
#include "roachlab/sim/firmware.hpp"

#include <gtest/gtest.h>

#include <cstdint>

#include "roachlab/sim/terrain.hpp"

namespace rs = roachlab::sim;

TEST(CrankPid, ReferenceIntegratesTheSetpoint) {
  rs::FirmwareSettings cfg;
  rs::CrankPid pid;
  pid.start(1000);
  std::int32_t pos = 1000;
  for (int i = 0; i < 50; ++i) {
    pos += 300;  // the crank follows exactly
    pid.tick(300, pos, cfg);
  }
  EXPECT_EQ(pid.reference(), 1000 + 50 * 300);
}

TEST(CrankPid, DutyFollowsTheErrorSignAndSaturates) {
  rs::FirmwareSettings cfg;
  rs::CrankPid pid;
  pid.start(0);
  EXPECT_EQ(pid.tick(0, 0, cfg), 0);
  // Crank behind the reference: positive duty, growing with the lag, clipped at +3800.
  rs::CrankPid a;
  a.start(0);
  const std::int16_t small = a.tick(50, 0, cfg);
  EXPECT_GT(small, 0);
  std::int16_t last = small;
  for (int i = 0; i < 400; ++i) {
    last = a.tick(50, 0, cfg);
  }
  EXPECT_GT(last, small);
  rs::CrankPid b;
  b.start(0);
  std::int16_t d = 0;
  for (int i = 0; i < 2000; ++i) {
    d = b.tick(600, 0, cfg);
  }
  EXPECT_EQ(d, 3800);
  rs::CrankPid c;
  c.start(0);
  for (int i = 0; i < 2000; ++i) {
    d = c.tick(-600, 0, cfg);
  }
  EXPECT_EQ(d, -3800);
}

TEST(CrankPid, ReferenceIsDraggedBeyondTheMaximumError) {
  rs::FirmwareSettings cfg;
  cfg.max_position_error = 5000;
  rs::CrankPid pid;
  pid.start(0);
  for (int i = 0; i < 100; ++i) {
    pid.tick(500, 0, cfg);  // stalled crank
  }
  EXPECT_EQ(pid.reference(), 5000);
  cfg.max_position_error = 0;  // no limit
  rs::CrankPid free;
  free.start(0);
  for (int i = 0; i < 100; ++i) {
    free.tick(500, 0, cfg);
  }
  EXPECT_EQ(free.reference(), 50000);
}

TEST(CrankPid, GainsScaleTheOutput) {
  rs::FirmwareSettings cfg;
  cfg.max_position_error = 0;
  rs::CrankPid p1, p2;
  rs::PidGains g;
  g.ki = 0;
  g.kd = 0;
  p1.set_gains(g);
  g.kp = 3600;
  p2.set_gains(g);
  p1.start(0);
  p2.start(0);
  const int d1 = p1.tick(20000, 0, cfg);
  const int d2 = p2.tick(20000, 0, cfg);
  EXPECT_GT(d1, 0);
  EXPECT_NEAR(d2, 2 * d1, 1);
  EXPECT_NEAR(d1, 1800.0 * 20000 / cfg.p_div, 1.0);
}

TEST(Battery, SagsUnderLoadAndDrains) {
  rs::BatterySettings p;
  rs::Battery b;
  b.reset(p, 0.8);
  const double k[2] = {0.025, 0.025};
  const double r[2] = {5.0, 5.0};
  const double w0[2] = {0.0, 0.0};
  const double d0[2] = {0.0, 0.0};
  const double d1[2] = {0.9, 0.9};
  const double v_idle = b.terminal_voltage(d0, w0, k, r);
  const double v_stall = b.terminal_voltage(d1, w0, k, r);
  EXPECT_LT(v_idle, b.open_circuit());
  EXPECT_LT(v_stall, v_idle - 0.1);
  // Turning motors draw less (back-EMF): less sag.
  const double w1[2] = {60.0, 60.0};
  EXPECT_GT(b.terminal_voltage(d1, w1, k, r), v_stall);
  const double oc = b.open_circuit();
  b.drain(1.0, 60.0);
  EXPECT_LT(b.open_circuit(), oc);
  EXPECT_NEAR(b.charge(), 0.8 - 60.0 / (p.capacity_mah * 3.6), 1e-9);
}

TEST(Arena, TerrainAtFollowsTheGrid) {
  using rs::Terrain;
  const auto a = rs::ArenaSettings::patches(
      2, 2, 1.0, {Terrain::kCarpet, Terrain::kStyrofoam, Terrain::kGravel, Terrain::kTurf});
  EXPECT_EQ(a.terrain_at(-0.5, -0.5), Terrain::kCarpet);
  EXPECT_EQ(a.terrain_at(0.5, -0.5), Terrain::kStyrofoam);
  EXPECT_EQ(a.terrain_at(-0.5, 0.5), Terrain::kGravel);
  EXPECT_EQ(a.terrain_at(0.5, 0.5), Terrain::kTurf);
  EXPECT_EQ(a.terrain_at(5.0, 5.0), Terrain::kTurf);  // outside: nearest cell
  EXPECT_THROW(rs::ArenaSettings::patches(2, 2, 1.0, {Terrain::kCarpet}), std::invalid_argument);
  rs::Terrain t{};
  EXPECT_TRUE(rs::terrain_from_name("gravel", &t));
  EXPECT_EQ(t, Terrain::kGravel);
  EXPECT_FALSE(rs::terrain_from_name("ice", &t));
}

TEST(Terrain, DefaultsDifferWhereItMatters) {
  const auto carpet = rs::default_terrain_params(rs::Terrain::kCarpet);
  const auto styro = rs::default_terrain_params(rs::Terrain::kStyrofoam);
  const auto gravel = rs::default_terrain_params(rs::Terrain::kGravel);
  const auto turf = rs::default_terrain_params(rs::Terrain::kTurf);
  EXPECT_LT(styro.friction, 0.6 * carpet.friction);                 // slippery
  EXPECT_GT(gravel.roughness, 0.002);                               // bumpy
  EXPECT_GT(turf.solref_timeconst, 3.0 * carpet.solref_timeconst);  // soft
}
