// Importer of the real lab logs: counts against README.md's table, units of one row computed by
// hand, and two physical checks of the time alignment (crank tracking, gyro vs mocap yaw rate).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/data/lab_import.hpp"
#include "shared_data.hpp"

using namespace roachlab;

namespace {

const data::Dataset& imported(data::LabImportReport* report = nullptr, double* seconds = nullptr) {
  static data::LabImportReport rep;
  static double secs = 0;
  static const data::Dataset ds = [] {
    const auto folder = test::shared_path("data/velociroach-lab/carpet.csv").parent_path();
    const auto t0 = std::chrono::steady_clock::now();
    data::Dataset d = data::import_lab_logs(folder, {}, &rep);
    secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return d;
  }();
  if (report)
    *report = rep;
  if (seconds)
    *seconds = secs;
  return ds;
}

double median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

}  // namespace

TEST(DataLabImport, CountsMatchTheReadme) {
  data::LabImportReport rep;
  double seconds = 0;
  const data::Dataset& ds = imported(&rep, &seconds);
  ASSERT_EQ(rep.terrains.size(), 4u);
  struct Want {
    const char* terrain;
    std::size_t sessions, rollouts, rows, ok;
  };
  // README.md "Counts".
  const Want want[] = {{"carpet", 40, 317, 15850, 15329},
                       {"gravel", 17, 138, 6900, 6900},
                       {"styrofoam", 26, 201, 10050, 10043},
                       {"turf", 20, 174, 8700, 8700}};
  // STATS.md filtered transitions (section 7): carpet A + B, gravel, styrofoam, turf. Our filter
  // also requires the interval before t to be clean (it defines s(t)'s rates), so we keep a bit
  // fewer.
  const std::size_t stats_transitions[] = {6100 + 7618, 6338, 9209, 8110};
  for (int i = 0; i < 4; ++i) {
    const data::LabTerrainCounts& c = rep.terrains[static_cast<std::size_t>(i)];
    SCOPED_TRACE(c.terrain);
    EXPECT_EQ(c.terrain, want[i].terrain);
    EXPECT_EQ(c.sessions, want[i].sessions);
    EXPECT_EQ(c.rollouts, want[i].rollouts);
    EXPECT_EQ(c.rows, want[i].rows);
    EXPECT_EQ(c.rows_mocap_ok, want[i].ok);
    EXPECT_EQ(c.rows, c.dropped_pwm + c.dropped_bad_measurement + c.dropped_early_step +
                          c.dropped_dt + c.kept_rows);
    EXPECT_LE(c.transitions, stats_transitions[i]);
    EXPECT_GE(c.transitions, 0.93 * stats_transitions[i]);
    EXPECT_EQ(data::default_terrain_names()[static_cast<std::size_t>(c.label)], c.terrain);
  }
  const data::LabTerrainCounts all = rep.total();
  EXPECT_EQ(all.rollouts, 830u);
  EXPECT_EQ(all.rows, 41500u);
  EXPECT_EQ(all.rows_telem_repeat, 397u);  // README "Known caveats"
  EXPECT_EQ(all.rows_mocap_stale, 108u);
  EXPECT_EQ(all.rows_pwm, 500u);  // the 10 PWM rollouts of carpet 2018-01-18 12:08
  EXPECT_EQ(rep.terrains[0].dropped_pwm, 500u);
  // Rows kept, and transitions are exactly the consecutive kept rows.
  EXPECT_EQ(ds.size(), all.kept_rows);
  EXPECT_EQ(data::transition_rows(ds).size(), all.transitions);
  EXPECT_EQ(data::rollout_ids(ds).size(), all.kept_rollouts);
  EXPECT_GE(all.kept_rollouts, 810u);  // 830 - 10 PWM - the fully bad-mocap ones
  EXPECT_EQ(ds.info.rollout_names.size(), all.kept_rollouts);
  EXPECT_LT(ds.info.rollout_names.rbegin()->first, 830);
  // Each kept rollout has one terrain, matching its lab folder name.
  for (const auto& r : data::rollout_ranges(ds)) {
    const std::string& name = ds.info.rollout_names.at(r.id);
    const std::string terrain = name.substr(0, name.find('_'));
    for (std::size_t i = r.begin; i < r.end; ++i)
      ASSERT_EQ(data::default_terrain_names()[static_cast<std::size_t>(ds.terrain[i])], terrain);
  }
  EXPECT_LT(seconds, 5.0) << "the whole import should take a few seconds";
  std::printf("import of %zu CSV rows: %.2f s, kept %zu rows, %zu transitions\n", all.rows, seconds,
              all.kept_rows, all.transitions);
}

TEST(DataLabImport, OneRowByHand) {
  // gravel.csv lines 11-12: gravel_2018_02_01_16_45_04/0 steps 9 and 10 (first rollout of
  // gravel, id = 317 after carpet's rollouts).
  const data::Dataset& ds = imported();
  std::size_t row = ds.size();
  for (std::size_t i = 0; i < ds.size(); ++i)
    if (ds.rollout[i] == 317 && ds.step[i] == 10)
      row = i;
  ASSERT_LT(row, ds.size());
  EXPECT_EQ(ds.info.rollout_names.at(317), "gravel_2018_02_01_16_45_04/0");
  EXPECT_EQ(ds.terrain[row], 2);  // gravel in the simulator's order
  const state::State& s = ds.states[row];
  EXPECT_DOUBLE_EQ(ds.t[row], 0.942876);
  EXPECT_DOUBLE_EQ(s[state::kX], 1.083946);
  EXPECT_DOUBLE_EQ(s[state::kZ], 0.092946);
  EXPECT_NEAR(s[state::kVx], (1.083946 - 1.073784) / (0.937423 - 0.827163), 1e-9);
  EXPECT_NEAR(s[state::kVy], (0.070349 - 0.084581) / (0.937423 - 0.827163), 1e-9);
  const state::Euler e = state::euler_zyx(0.0916799, 0.0929167, 0.1995656, -0.9711514);
  EXPECT_NEAR(s[state::kCosYaw], std::cos(e.yaw), 1e-12);
  EXPECT_NEAR(s[state::kSinRoll], std::sin(e.roll), 1e-12);
  const double rad_per_count = 2 * roachlab::kPi / 65536;
  EXPECT_NEAR(s[state::kCosCrankL], std::cos(395380 * rad_per_count), 1e-12);
  EXPECT_NEAR(s[state::kSinCrankR], std::sin(356544 * rad_per_count), 1e-12);
  EXPECT_NEAR(s[state::kCrankRateL], (395380 - 354432) * rad_per_count / (0.942876 - 0.831259),
              1e-9);
  EXPECT_NEAR(s[state::kWx], 8496 / 16.4 * roachlab::kPi / 180, 1e-12);
  EXPECT_NEAR(s[state::kWz], -731 / 16.4 * roachlab::kPi / 180, 1e-12);
  EXPECT_NEAR(s[state::kBemfR], -79 * 3.3 / 1024, 1e-12);
  EXPECT_NEAR(s[state::kVbat], 905 * 4.2 / 930, 1e-12);
  EXPECT_DOUBLE_EQ(ds.actions[row][0], 290.0 / 65.536);  // trunc(290.8169)
  EXPECT_DOUBLE_EQ(ds.actions[row][1], 417.0 / 65.536);
}

TEST(DataLabImport, DroppedRowsBreakTransitions) {
  const data::Dataset& ds = imported();
  // No kept row before step 2, no kept row of the PWM session, and every kept interval is
  // within (0.07, 0.13) s on the host clock when the previous step was kept too.
  for (std::size_t i = 0; i < ds.size(); ++i)
    ASSERT_GE(ds.step[i], 2);
  for (const std::size_t i : data::transition_rows(ds)) {
    const double dt = ds.t[i + 1] - ds.t[i];
    ASSERT_GT(dt, 0.07);
    ASSERT_LT(dt, 0.13);
  }
  for (const auto& [id, name] : ds.info.rollout_names) {
    ASSERT_EQ(name.find("carpet_2018_01_18_12_08_08"), std::string::npos) << "PWM session kept";
    ASSERT_EQ(name.find("carpet_2018_01_19_14_30_10"), std::string::npos)
        << "held-in-the-air session kept";
  }
}

TEST(DataLabImport, ActionActsDuringTheNextInterval) {
  // STATS.md section 4: the measured crank rate over (t, t+1] is a median 0.92-0.95 x a(t).
  const data::Dataset& ds = imported();
  std::vector<double> ratio_next, ratio_same;
  for (const std::size_t i : data::transition_rows(ds)) {
    for (int side = 0; side < 2; ++side) {
      const double a = ds.actions[i][static_cast<std::size_t>(side)];
      if (a < 1.0)
        continue;
      const double f_next = ds.states[i + 1][static_cast<std::size_t>(state::kCrankRateL + side)] /
                            (2 * roachlab::kPi);
      ratio_next.push_back(f_next / a);
    }
  }
  ASSERT_GT(ratio_next.size(), 50000u);
  const double m = median(ratio_next);
  EXPECT_GT(m, 0.88);
  EXPECT_LT(m, 1.0);
  // Gyro scale (STATS.md section 7: 834-940 LSB per rad/s; 16.4 LSB/deg/s = 939.7): the slope of
  // wz(t+1) on the mocap yaw rate over (t, t+1] is about 0.89-1.0 with the assumed scale.
  double sxy = 0, sxx = 0;
  for (const std::size_t i : data::transition_rows(ds)) {
    const double dyaw =
        state::wrap_angle(state::yaw_of(ds.states[i + 1]) - state::yaw_of(ds.states[i]));
    const double x = dyaw / (ds.t[i + 1] - ds.t[i]);
    sxy += x * ds.states[i + 1][state::kWz];
    sxx += x * x;
  }
  const double slope = sxy / sxx;
  EXPECT_GT(slope, 0.8);
  EXPECT_LT(slope, 1.05);
  std::printf("median crank rate / setpoint %.3f, gyro z slope vs mocap yaw rate %.3f\n", m, slope);
}

TEST(DataLabImport, MissingFolderNamesTheFile) {
  try {
    data::import_lab_logs("/nonexistent-lab-folder");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-lab-folder/carpet.csv"), std::string::npos)
        << e.what();
  }
}

TEST(DataLabImport, CommandSequencesForReplay) {
  const auto folder = test::shared_path("data/velociroach-lab/carpet.csv").parent_path();
  const std::vector<data::LabRolloutCommands> cmds = data::read_lab_commands(folder);
  // Every velocity-mode rollout (830 minus the 10 PWM ones), 50 steps each, step 0 stopped.
  ASSERT_EQ(cmds.size(), 820u);
  const data::Dataset& ds = imported();
  std::map<std::int32_t, const data::LabRolloutCommands*> by_id;
  for (const auto& c : cmds) {
    ASSERT_EQ(c.actions.size(), 50u) << c.name;
    EXPECT_EQ(c.actions[0][0], 0.0);
    EXPECT_EQ(c.actions[0][1], 0.0);
    by_id[c.id] = &c;
  }
  // Same ids, names and actions as the imported rows.
  for (std::size_t i = 0; i < ds.size(); i += 97) {
    const auto it = by_id.find(ds.rollout[i]);
    ASSERT_NE(it, by_id.end());
    EXPECT_EQ(it->second->name, ds.info.rollout_names.at(ds.rollout[i]));
    EXPECT_EQ(it->second->actions[static_cast<std::size_t>(ds.step[i])], ds.actions[i]);
  }
  // STATS.md groups: rollouts per group (section 5 counts carpet A 131 valid of 141).
  std::map<std::string, int> groups;
  for (const auto& c : cmds)
    groups[c.terrain + " " + data::lab_group_name(data::lab_group(c.name))]++;
  EXPECT_EQ(groups["carpet B"], 164);
  EXPECT_EQ(groups["carpet A"], 143);
  EXPECT_EQ(groups["gravel A"], 138);
  EXPECT_EQ(groups["styrofoam B"], 201);
  EXPECT_EQ(groups["turf B"], 174);
}
