#include "roachlab/data/lab_import.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>

#include "roachlab/core/robot_constants.hpp"

namespace roachlab::data {
namespace {

constexpr const char* kHeader =
    "rollout,step,t,t_mocap,mocap_seq,x,y,z,qx,qy,qz,qw,curLeft,curRight,posL,posR,gyroX,gyroY,"
    "gyroZ,bemfL,bemfR,vBat,cmd_mode,mocap_ok,mocap_stale,telem_repeat";
constexpr int kColumns = 26;

struct Row {
  std::string rollout;
  int step = 0;
  double t = 0, t_mocap = 0;
  double x = 0, y = 0, z = 0, qx = 0, qy = 0, qz = 0, qw = 1;
  double cur_left = 0, cur_right = 0;
  double pos_left = 0, pos_right = 0;
  double gyro[3] = {0, 0, 0};
  double bemf_left = 0, bemf_right = 0, vbat = 0;
  bool vel = true;
  bool mocap_ok = false, mocap_stale = false, telem_repeat = false;
};

class CsvError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

double number(std::string_view s, bool allow_empty, const char* column) {
  if (s.empty()) {
    if (allow_empty)
      return std::numeric_limits<double>::quiet_NaN();
    throw CsvError(std::string("empty ") + column);
  }
  double v = 0;
  const auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size())
    throw CsvError(std::string("malformed ") + column + " \"" + std::string(s) + "\"");
  return v;
}

bool flag(std::string_view s, const char* column) {
  if (s == "1")
    return true;
  if (s == "0")
    return false;
  throw CsvError(std::string(column) + " must be 0 or 1, found \"" + std::string(s) + "\"");
}

std::vector<Row> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw std::runtime_error(path.string() + ": cannot open (missing lab log?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::vector<Row> rows;
  rows.reserve(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')));
  std::size_t pos = 0;
  std::size_t line_no = 0;
  std::string_view cells[kColumns];
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos)
      end = text.size();
    std::string_view line(text.data() + pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r')
      line.remove_suffix(1);
    if (line_no == 1) {
      if (line != kHeader)
        throw std::runtime_error(path.string() +
                                 ":1: unexpected header (columns differ from the README's)");
      continue;
    }
    if (line.empty())
      continue;
    int n = 0;
    std::size_t start = 0;
    while (true) {
      const std::size_t comma = line.find(',', start);
      if (n >= kColumns)
        throw std::runtime_error(path.string() + ":" + std::to_string(line_no) +
                                 ": more than 26 columns");
      cells[n++] = line.substr(
          start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
      if (comma == std::string_view::npos)
        break;
      start = comma + 1;
    }
    if (n != kColumns)
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": " +
                               std::to_string(n) + " columns, expected 26");
    try {
      Row r;
      r.rollout = std::string(cells[0]);
      r.step = static_cast<int>(number(cells[1], false, "step"));
      r.t = number(cells[2], false, "t");
      r.t_mocap = number(cells[3], true, "t_mocap");
      r.x = number(cells[5], true, "x");
      r.y = number(cells[6], true, "y");
      r.z = number(cells[7], true, "z");
      r.qx = number(cells[8], true, "qx");
      r.qy = number(cells[9], true, "qy");
      r.qz = number(cells[10], true, "qz");
      r.qw = number(cells[11], true, "qw");
      r.cur_left = number(cells[12], false, "curLeft");
      r.cur_right = number(cells[13], false, "curRight");
      r.pos_left = number(cells[14], false, "posL");
      r.pos_right = number(cells[15], false, "posR");
      r.gyro[0] = number(cells[16], false, "gyroX");
      r.gyro[1] = number(cells[17], false, "gyroY");
      r.gyro[2] = number(cells[18], false, "gyroZ");
      r.bemf_left = number(cells[19], false, "bemfL");
      r.bemf_right = number(cells[20], false, "bemfR");
      r.vbat = number(cells[21], false, "vBat");
      if (cells[22] == "vel")
        r.vel = true;
      else if (cells[22] == "pwm")
        r.vel = false;
      else
        throw CsvError("cmd_mode must be vel or pwm, found \"" + std::string(cells[22]) + "\"");
      r.mocap_ok = flag(cells[23], "mocap_ok");
      r.mocap_stale = flag(cells[24], "mocap_stale");
      r.telem_repeat = flag(cells[25], "telem_repeat");
      rows.push_back(std::move(r));
    } catch (const CsvError& e) {
      throw std::runtime_error(path.string() + ":" + std::to_string(line_no) + ": " + e.what());
    }
  }
  return rows;
}

void add_counts(LabTerrainCounts& a, const LabTerrainCounts& b) {
  a.sessions += b.sessions;
  a.rollouts += b.rollouts;
  a.rows += b.rows;
  a.rows_mocap_ok += b.rows_mocap_ok;
  a.rows_mocap_stale += b.rows_mocap_stale;
  a.rows_telem_repeat += b.rows_telem_repeat;
  a.rows_pwm += b.rows_pwm;
  a.dropped_pwm += b.dropped_pwm;
  a.dropped_bad_measurement += b.dropped_bad_measurement;
  a.dropped_early_step += b.dropped_early_step;
  a.dropped_dt += b.dropped_dt;
  a.kept_rows += b.kept_rows;
  a.kept_rollouts += b.kept_rollouts;
  a.transitions += b.transitions;
}

}  // namespace

LabTerrainCounts LabImportReport::total() const {
  LabTerrainCounts t;
  t.terrain = "all";
  for (const auto& c : terrains)
    add_counts(t, c);
  return t;
}

Dataset import_lab_logs(const std::filesystem::path& folder, const LabImportSettings& o,
                        LabImportReport* report) {
  Dataset ds;
  ds.info.source = "velociroach-lab real logs (" + folder.string() + ")";
  ds.info.control_period = 0.1;
  const std::vector<std::string> names = default_terrain_names();
  const double gyro_scale = roachlab::kPi / 180.0 / o.gyro_lsb_per_deg_s;
  LabImportReport rep;
  std::int32_t next_id = 0;
  ds.reserve(45000);

  for (const std::string& terrain : o.terrains) {
    const auto it = std::find(names.begin(), names.end(), terrain);
    if (it == names.end())
      throw std::invalid_argument("import_lab_logs: unknown terrain \"" + terrain + "\"");
    const auto label = static_cast<std::int32_t>(it - names.begin());
    const std::filesystem::path path = folder / (terrain + ".csv");
    const std::vector<Row> rows = read_csv(path);

    LabTerrainCounts c;
    c.terrain = terrain;
    c.label = label;
    c.rows = rows.size();
    std::set<std::string> sessions;
    std::set<std::string> seen;
    state::StateAssembler assembler;
    std::int32_t id = -1;
    bool prev_good = false;
    bool rollout_kept = false;
    std::size_t prev_kept_row = 0;
    bool have_prev_kept = false;
    const Row* prev = nullptr;

    for (std::size_t i = 0; i < rows.size(); ++i) {
      const Row& r = rows[i];
      const bool new_rollout = !prev || prev->rollout != r.rollout;
      if (new_rollout) {
        if (!seen.insert(r.rollout).second)
          throw std::runtime_error(path.string() + ": rows of rollout " + r.rollout +
                                   " are not contiguous");
        id = next_id++;
        ++c.rollouts;
        sessions.insert(r.rollout.substr(0, r.rollout.find('/')));
        assembler.reset();
        prev_good = false;
        rollout_kept = false;
        have_prev_kept = false;
      } else if (r.step != prev->step + 1) {
        throw std::runtime_error(path.string() + ": rollout " + r.rollout + " step " +
                                 std::to_string(r.step) + " does not follow " +
                                 std::to_string(prev->step));
      }
      c.rows_mocap_ok += r.mocap_ok;
      c.rows_mocap_stale += r.mocap_stale;
      c.rows_telem_repeat += r.telem_repeat;
      c.rows_pwm += r.vel ? 0 : 1;

      const bool pose_finite = std::isfinite(r.x) && std::isfinite(r.y) && std::isfinite(r.z) &&
                               std::isfinite(r.qx) && std::isfinite(r.qy) && std::isfinite(r.qz) &&
                               std::isfinite(r.qw) && std::isfinite(r.t_mocap);
      const bool good = r.vel && r.mocap_ok && !r.mocap_stale && !r.telem_repeat && pose_finite;

      std::optional<state::State> s;
      if (good) {
        state::PoseSample pose;
        pose.t = r.t_mocap;
        pose.x = r.x;
        pose.y = r.y;
        pose.z = r.z;
        pose.qx = r.qx;
        pose.qy = r.qy;
        pose.qz = r.qz;
        pose.qw = r.qw;
        state::TelemetrySample tel;
        tel.t = r.t;
        tel.crank_left_rad = r.pos_left * (2.0 * roachlab::kPi / kCountsPerRev);
        tel.crank_right_rad = r.pos_right * (2.0 * roachlab::kPi / kCountsPerRev);
        tel.gyro_x = r.gyro[0] * gyro_scale;
        tel.gyro_y = r.gyro[1] * gyro_scale;
        tel.gyro_z = r.gyro[2] * gyro_scale;
        tel.bemf_left_v = r.bemf_left * o.bemf_v_per_count;
        tel.bemf_right_v = r.bemf_right * o.bemf_v_per_count;
        tel.battery_v = r.vbat * o.battery_v_per_count;
        s = assembler.update(pose, tel);
      } else {
        assembler.reset();  // the next row's finite differences would use this bad sample
      }

      // Keep decision (first failing reason is counted).
      bool keep = false;
      if (!r.vel) {
        ++c.dropped_pwm;
      } else if (!good || !prev_good || !s) {
        ++c.dropped_bad_measurement;
      } else if (r.step < o.first_step) {
        ++c.dropped_early_step;
      } else {
        const double dt = r.t - prev->t;
        const double dtm = r.t_mocap - prev->t_mocap;
        if (!(dt > o.min_dt && dt < o.max_dt && dtm > o.min_dt && dtm < o.max_dt))
          ++c.dropped_dt;
        else
          keep = true;
      }
      if (keep) {
        state::Action a{std::trunc(r.cur_left) / kCountsPerMsPerRevPerS,
                        std::trunc(r.cur_right) / kCountsPerMsPerRevPerS};
        if (have_prev_kept && ds.step[prev_kept_row] + 1 == r.step)
          ++c.transitions;
        ds.add_row(r.t, id, r.step, label, *s, a);
        prev_kept_row = ds.size() - 1;
        have_prev_kept = true;
        ++c.kept_rows;
        if (!rollout_kept) {
          ++c.kept_rollouts;
          rollout_kept = true;
          ds.info.rollout_names[id] = r.rollout;
        }
      }
      prev_good = good;
      prev = &r;
    }
    c.sessions = sessions.size();
    rep.terrains.push_back(c);
  }
  if (report)
    *report = rep;
  return ds;
}

std::vector<LabRolloutCommands> read_lab_commands(const std::filesystem::path& folder,
                                                  const LabImportSettings& o) {
  const std::vector<std::string> names = default_terrain_names();
  std::vector<LabRolloutCommands> out;
  std::int32_t next_id = 0;
  for (const std::string& terrain : o.terrains) {
    const auto it = std::find(names.begin(), names.end(), terrain);
    if (it == names.end())
      throw std::invalid_argument("read_lab_commands: unknown terrain \"" + terrain + "\"");
    const auto label = static_cast<std::int32_t>(it - names.begin());
    const std::filesystem::path path = folder / (terrain + ".csv");
    const std::vector<Row> rows = read_csv(path);
    const Row* prev = nullptr;
    bool keep = false;
    for (const Row& r : rows) {
      if (!prev || prev->rollout != r.rollout) {
        keep = r.vel;
        if (keep) {
          LabRolloutCommands c;
          c.id = next_id;
          c.name = r.rollout;
          c.terrain = terrain;
          c.label = label;
          out.push_back(std::move(c));
        }
        ++next_id;
      } else if (r.step != prev->step + 1) {
        throw std::runtime_error(path.string() + ": rollout " + r.rollout + " step " +
                                 std::to_string(r.step) + " does not follow " +
                                 std::to_string(prev->step));
      }
      if (keep)
        out.back().actions.push_back({std::trunc(r.cur_left) / kCountsPerMsPerRevPerS,
                                      std::trunc(r.cur_right) / kCountsPerMsPerRevPerS});
      prev = &r;
    }
  }
  return out;
}

LabGroup lab_group(const std::string& rollout_name) {
  // Carpet sessions before 2018-02-13 11:52 drew 4-12 Hz (the folder names sort by time).
  if (rollout_name.rfind("carpet_", 0) == 0)
    return rollout_name < "carpet_2018_02_13_11_52" ? LabGroup::kA : LabGroup::kB;
  if (rollout_name.rfind("gravel_", 0) == 0)
    return LabGroup::kA;
  return LabGroup::kB;
}

const char* lab_group_name(LabGroup g) {
  return g == LabGroup::kA ? "A" : "B";
}

}  // namespace roachlab::data
