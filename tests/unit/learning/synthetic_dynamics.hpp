// A known, learnable toy version of the VelociRoACH dynamics for tests and benchmarks: random
// leg-speed setpoints every step, crank rates tracking them, cranks turning, yaw rate from the
// speed difference, speed modulated by the crank phase, roll/pitch oscillating with the cranks,
// back-EMF proportional to crank rate and a sagging battery. 24-value state laid out as the
// method describes (x y z, v, cos/sin roll pitch yaw, gyro, cos/sin cranks, crank rates, bemf,
// Vbat). `terrain` scales traction, so conditioned models have something to condition on.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>

#include "roachlab/learning/training.hpp"

namespace roachlab::learning::test {

struct SyntheticSettings {
  int rollouts = 200;
  int steps = 50;      // samples per rollout
  int terrains = 1;    // > 1: rollout r runs on terrain r % terrains
  double noise = 0.0;  // std of additive noise on the next state (process noise: it is carried on)
  // std of additive noise on the RECORDED states only (measurement noise: the dynamics run on
  // the true state); recorded deltas are differences of recorded states, so chains stay exact.
  double observation_noise = 0.0;
  std::uint64_t seed = 7;
};

// Traction of each terrain (conditioning makes the difference learnable).
inline double terrain_traction(int terrain) {
  static const double k[4] = {1.0, 0.55, 1.4, 0.8};
  return k[terrain % 4];
}

// One step of the toy dynamics.
inline Eigen::VectorXf synthetic_step(const Eigen::VectorXf& s, double a_left, double a_right,
                                      double traction) {
  const double dt = 0.1;
  const double yaw = std::atan2(s[11], s[10]);
  const double th_l = std::atan2(s[19], s[18]);
  const double th_r = std::atan2(s[21], s[20]);
  double r_l = s[22], r_r = s[23];
  r_l += 0.6 * (a_left - r_l);
  r_r += 0.6 * (a_right - r_r);
  const double nth_l = th_l + r_l * dt;
  const double nth_r = th_r + r_r * dt;
  const double wz = traction * 0.08 * (r_r - r_l) + 0.3 * std::sin(nth_l - nth_r);
  const double nyaw = yaw + wz * dt;
  const double speed = traction * 0.02 * 0.5 * (r_l + r_r) * (1.0 + 0.2 * std::cos(nth_l));
  const double vx = speed * std::cos(nyaw), vy = speed * std::sin(nyaw);
  const double roll = 0.15 * std::sin(nth_l) * (1.0 + 0.02 * r_l);
  const double pitch = 0.1 * std::sin(nth_r + 0.5);
  const double roll0 = std::atan2(s[7], s[6]);
  const double pitch0 = std::atan2(s[9], s[8]);
  Eigen::VectorXf n(24);
  n[0] = static_cast<float>(s[0] + vx * dt);
  n[1] = static_cast<float>(s[1] + vy * dt);
  n[2] = static_cast<float>(0.03 + 0.005 * std::sin(nth_l + nth_r));
  n[3] = static_cast<float>(vx);
  n[4] = static_cast<float>(vy);
  n[5] = static_cast<float>((n[2] - s[2]) / dt);
  n[6] = static_cast<float>(std::cos(roll));
  n[7] = static_cast<float>(std::sin(roll));
  n[8] = static_cast<float>(std::cos(pitch));
  n[9] = static_cast<float>(std::sin(pitch));
  n[10] = static_cast<float>(std::cos(nyaw));
  n[11] = static_cast<float>(std::sin(nyaw));
  n[12] = static_cast<float>((roll - roll0) / dt);
  n[13] = static_cast<float>((pitch - pitch0) / dt);
  n[14] = static_cast<float>(wz);
  n[18] = static_cast<float>(std::cos(nth_l));
  n[19] = static_cast<float>(std::sin(nth_l));
  n[20] = static_cast<float>(std::cos(nth_r));
  n[21] = static_cast<float>(std::sin(nth_r));
  n[22] = static_cast<float>(r_l);
  n[23] = static_cast<float>(r_r);
  n[15] = static_cast<float>(0.05 * r_l);
  n[16] = static_cast<float>(0.05 * r_r);
  n[17] = static_cast<float>(s[17] - 0.0005 * (std::abs(r_l) + std::abs(r_r)) * dt);
  return n;
}

// Random-action rollouts; conditioning = one-hot of the terrain (4 rows) when terrains > 1.
inline TrainingData make_synthetic_data(const SyntheticSettings& o) {
  std::mt19937_64 rng(o.seed);
  std::uniform_real_distribution<double> act(0.0, 20.0);  // leg-speed setpoints (rad/s)
  std::uniform_real_distribution<double> ang(-3.14159, 3.14159);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Eigen::Index n = static_cast<Eigen::Index>(o.rollouts) * o.steps;
  TrainingData d;
  d.states.resize(24, n);
  d.actions.resize(2, n);
  d.deltas.resize(24, n);
  d.conditioning = Matrix::Zero(o.terrains > 1 ? 4 : 0, o.terrains > 1 ? n : 0);
  d.rollout_ids.resize(static_cast<std::size_t>(n));
  d.steps.resize(static_cast<std::size_t>(n));
  Eigen::Index k = 0;
  for (int r = 0; r < o.rollouts; ++r) {
    const int terrain = o.terrains > 1 ? r % o.terrains : 0;
    const double traction = terrain_traction(terrain);
    Eigen::VectorXf s = Eigen::VectorXf::Zero(24);
    const double yaw = ang(rng), tl = ang(rng), tr = ang(rng);
    s[6] = 1;
    s[8] = 1;
    s[10] = static_cast<float>(std::cos(yaw));
    s[11] = static_cast<float>(std::sin(yaw));
    s[18] = static_cast<float>(std::cos(tl));
    s[19] = static_cast<float>(std::sin(tl));
    s[20] = static_cast<float>(std::cos(tr));
    s[21] = static_cast<float>(std::sin(tr));
    s[17] = 4.0f;
    Eigen::VectorXf obs = s;
    for (int t = 0; t < o.steps; ++t, ++k) {
      const float a_left = static_cast<float>(act(rng));
      const float a_right = static_cast<float>(act(rng));
      Eigen::VectorXf next = synthetic_step(s, a_left, a_right, traction);
      if (o.noise > 0) {
        for (int i = 0; i < 24; ++i)
          next[i] += static_cast<float>(o.noise * gauss(rng));
      }
      Eigen::VectorXf next_obs = next;
      if (o.observation_noise > 0) {
        for (int i = 0; i < 24; ++i)
          next_obs[i] += static_cast<float>(o.observation_noise * gauss(rng));
      }
      d.states.col(k) = t == 0 ? s : obs;
      d.actions(0, k) = a_left;
      d.actions(1, k) = a_right;
      d.deltas.col(k) = next_obs - d.states.col(k);
      obs = next_obs;
      if (o.terrains > 1)
        d.conditioning(terrain % 4, k) = 1.0f;
      d.rollout_ids[static_cast<std::size_t>(k)] = r;
      d.steps[static_cast<std::size_t>(k)] = t;
      s = next;
    }
  }
  return d;
}

}  // namespace roachlab::learning::test
