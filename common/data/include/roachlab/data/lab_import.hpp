// Importer of the real VelociRoACH lab logs (../shared/data/velociroach-lab/{carpet,gravel,
// styrofoam,turf}.csv, README.md there defines every column) into a Dataset.
//
// Units (README "Columns"):
//   action     curLeft/curRight are the setpoints SENT at this row, acting during (t, t+1], in
//              encoder counts per ms; the wire carried them truncated to int16, so
//              a = trunc(cur) / 65.536 rev/s.
//   cranks     posL/posR counts, 65536 per revolution -> rad (unwrapped: they count up)
//   gyro       raw int16 -> rad/s with 16.4 LSB per deg/s. ASSUMPTION: the repository gives no
//              scale; 16.4 (the +/-2000 deg/s range) is consistent with the 14.6-16.4 LSB per
//              deg/s that STATS.md section 7 fits against mocap yaw rate.
//   bemf, vBat raw ADC -> V with the radio gateway's default scales (3.3/1024 and 4.2/930 V per
//              count, roachlab/radio/telemetry_converter.hpp); both are unknown for the real robot
//   pose       x, y, z [m] and quaternion (ROS order x, y, z, w) of the mocap row
// The state of each row is built with roachlab::state::StateAssembler (the live system's code):
// velocities are finite differences of mocap positions over the mocap stamps t_mocap, crank rates
// of the crank angles over the host stamps t.
//
// What is kept (a row is kept only if its state is a valid measurement WITH valid finite
// differences, so every pair of consecutive kept rows is a clean transition):
//   * cmd_mode = vel (the PWM session's actions are thrust values, not setpoints: dropped);
//   * the row and the previous row of its rollout are both good measurements: mocap_ok = 1,
//     mocap_stale = 0, telem_repeat = 0 (a bad row also breaks the finite differences of the
//     next one);
//   * step >= first_step (2: steps 0-2 are the irregular start-up of the loop, step 0's command
//     is always 0);
//   * min_dt < dt < max_dt (0.07, 0.13 s) for the interval (t-1, t] on both the host and the
//     mocap stamps (late replies and their catch-up steps are dropped).
// This is STATS.md's transition filter, applied also to the interval that defines s(t)'s rates.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "roachlab/core/robot_constants.hpp"
#include "roachlab/data/dataset.hpp"

namespace roachlab::data {

struct LabImportSettings {
  double gyro_lsb_per_deg_s = roachlab::kGyroLsbPerDegS;  // assumption, see above
  double bemf_v_per_count = roachlab::kBemfVoltsPerCount;
  double battery_v_per_count = roachlab::kBatteryVoltsPerCount;
  double min_dt = 0.07;  // [s], exclusive
  double max_dt = 0.13;  // [s], exclusive
  int first_step = 2;
  // Files read from the folder, in this order (rollout ids are assigned in this order).
  std::vector<std::string> terrains{"carpet", "gravel", "styrofoam", "turf"};
};

// Counts per terrain file: the raw CSV (to compare with README's table) and what was kept.
struct LabTerrainCounts {
  std::string terrain;
  std::int32_t label = kUnknownTerrain;  // index into default_terrain_names()
  std::size_t sessions = 0;              // distinct folders
  std::size_t rollouts = 0;
  std::size_t rows = 0;
  std::size_t rows_mocap_ok = 0;
  std::size_t rows_mocap_stale = 0;
  std::size_t rows_telem_repeat = 0;
  std::size_t rows_pwm = 0;
  // Why rows were not kept (each row counts once, for the first reason that applies, in this
  // order).
  std::size_t dropped_pwm = 0;
  std::size_t dropped_bad_measurement = 0;  // this row or the previous one not good
  std::size_t dropped_early_step = 0;       // step < first_step
  std::size_t dropped_dt = 0;               // interval outside (min_dt, max_dt)
  std::size_t kept_rows = 0;
  std::size_t kept_rollouts = 0;  // rollouts with at least one kept row
  std::size_t transitions = 0;    // consecutive kept rows
};

struct LabImportReport {
  std::vector<LabTerrainCounts> terrains;
  LabTerrainCounts total() const;  // sums (terrain "all", label -1)
};

// Reads folder/<terrain>.csv for every terrain of the options. Rollout ids are 0, 1, ... over all
// CSV rollouts in file order (dropped rollouts keep their id, so ids are stable);
// info.rollout_names holds the lab's "<folder>/<index>" for every kept rollout. Throws
// std::runtime_error naming the file and line for a missing file, an unexpected header or a
// malformed value.
Dataset import_lab_logs(const std::filesystem::path& folder, const LabImportSettings& options = {},
                        LabImportReport* report = nullptr);

// The full command sequence of one velocity-mode lab rollout: every CSV row, whatever its
// measurement flags (a rollout's commands are valid even where its mocap is not), for replaying
// the real commands in the simulator. Ids and names are those of import_lab_logs with the same
// options (PWM rollouts are left out but keep their id).
struct LabRolloutCommands {
  std::int32_t id = 0;
  std::string name;  // "<folder>/<index>"
  std::string terrain;
  std::int32_t label = kUnknownTerrain;
  std::vector<state::Action> actions;  // per step 0..: trunc(cur) / 65.536 [rev/s], as imported
};
// Reads the same files with the same parser as import_lab_logs (throws the same errors).
std::vector<LabRolloutCommands> read_lab_commands(const std::filesystem::path& folder,
                                                  const LabImportSettings& options = {});

// STATS.md's command groups: A = PID velocity mode with setpoints uniform in 4-12 Hz (carpet
// 2018-01-18/19 and 2018-02-13 before 11:52, all gravel), B = 2-9 Hz (carpet from 2018-02-13
// 11:52 on, all styrofoam and turf). From the rollout name "<terrain>_<date-time>/<index>".
enum class LabGroup { kA, kB };
LabGroup lab_group(const std::string& rollout_name);
const char* lab_group_name(LabGroup g);  // "A", "B"

}  // namespace roachlab::data
