// meta.json: written from a DatasetInfo, read back and checked.

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_set>

#include "dataset_format.hpp"
#include "roachlab/core/json_value.hpp"

namespace roachlab::data::detail {

// ---- meta.json ------------------------------------------------------------------------------

std::string meta_text(const DatasetInfo& info, std::uint64_t rows, std::uint64_t rollouts) {
  using json::Value;
  Value m = Value::object();
  m.set("format", Value::string(kDatasetFormatName));
  m.set("version", Value::number(kDatasetFormatVersion));
  m.set("steps_file", Value::string(kStepsFileName));
  m.set("control_period_s", Value::number(info.control_period));
  Value names = Value::array();
  for (int i = 0; i < state::kStateDim; ++i)
    names.push(Value::string(state::state_name(i)));
  m.set("state_names", names);
  m.set("action_names", Value::array({Value::string("left"), Value::string("right")}));
  m.set("action_unit", Value::string("rev/s"));
  Value fields = Value::array();
  for (const Field& f : fields_for(info.feature_dim))
    fields.push(Value::array({Value::string(f.name), Value::string(f.descr)}));
  m.set("fields", fields);
  m.set("feature_dim", Value::number(info.feature_dim));
  m.set("feature_extractor", Value::string(info.feature_extractor));
  Value terrains = Value::array();
  for (const auto& t : info.terrain_names)
    terrains.push(Value::string(t));
  m.set("terrain_names", terrains);
  m.set("rows", Value::number(static_cast<double>(rows)));
  m.set("rollouts", Value::number(static_cast<double>(rollouts)));
  Value rn = Value::object();
  for (const auto& [id, name] : info.rollout_names)
    rn.set(std::to_string(id), Value::string(name));
  m.set("rollout_names", rn);
  m.set("source", Value::string(info.source));
  return m.dump();
}

Meta read_meta(const fs::path& dir) {
  const fs::path path = dir / kMetaFileName;
  if (!fs::exists(path))
    throw DatasetError(Reason::kIo, path, "missing (not a roachlab data set directory?)");
  const std::vector<std::uint8_t> bytes = read_file(path);
  const std::string text(bytes.begin(), bytes.end());
  json::Value m;
  try {
    m = json::parse(text, "JSON");
  } catch (const std::runtime_error& e) {
    throw DatasetError(Reason::kBadMeta, path, e.what());
  }
  Meta out;
  try {
    const std::string& format = m.at("format").as_string("format");
    if (format != kDatasetFormatName)
      throw DatasetError(Reason::kUnsupportedVersion, path,
                         "format is \"" + format + "\", expected \"" + kDatasetFormatName + "\"");
    const std::int64_t version = m.at("version").as_int("version", 0, 1 << 30);
    if (version != kDatasetFormatVersion)
      throw DatasetError(Reason::kUnsupportedVersion, path,
                         "unsupported format version " + std::to_string(version) +
                             " (this build reads version " + std::to_string(kDatasetFormatVersion) +
                             ")");
    const auto& names = m.at("state_names").as_array("state_names");
    bool same = names.size() == static_cast<std::size_t>(state::kStateDim);
    for (std::size_t i = 0; same && i < names.size(); ++i)
      same = names[i].as_string("state_names[]") == state::state_name(static_cast<int>(i));
    if (!same)
      throw DatasetError(Reason::kLayoutMismatch, path,
                         "state_names differ from this build's 24-value state layout");
    const std::string& steps = m.at("steps_file").as_string("steps_file");
    if (steps != kStepsFileName)
      throw DatasetError(Reason::kLayoutMismatch, path,
                         "steps_file is \"" + steps + "\", expected \"" + kStepsFileName + "\"");
    out.info.feature_dim =
        static_cast<int>(m.at("feature_dim").as_int("feature_dim", 0, kMaxFeatureDim));
    out.info.feature_extractor = m.at("feature_extractor").as_string("feature_extractor");
    out.info.control_period = m.at("control_period_s").as_number("control_period_s");
    out.info.terrain_names.clear();
    for (const auto& t : m.at("terrain_names").as_array("terrain_names"))
      out.info.terrain_names.push_back(t.as_string("terrain_names[]"));
    out.info.source = m.at("source").as_string("source");
    out.rows = static_cast<std::uint64_t>(m.at("rows").as_int("rows", 0, INT64_MAX / 2));
    out.rollouts =
        static_cast<std::uint64_t>(m.at("rollouts").as_int("rollouts", 0, INT64_MAX / 2));
    const auto& fields = m.at("fields").as_array("fields");
    const std::vector<Field> expected = fields_for(out.info.feature_dim);
    bool fields_ok = fields.size() == expected.size();
    for (std::size_t i = 0; fields_ok && i < fields.size(); ++i) {
      const auto& pair = fields[i].as_array("fields[]");
      fields_ok = pair.size() == 2 && pair[0].as_string("fields[][0]") == expected[i].name &&
                  pair[1].as_string("fields[][1]") == expected[i].descr;
    }
    if (!fields_ok)
      throw DatasetError(Reason::kLayoutMismatch, path,
                         "fields do not match this build's layout for feature_dim " +
                             std::to_string(out.info.feature_dim));
    for (const auto& [key, name] : m.at("rollout_names").as_object("rollout_names")) {
      char* end = nullptr;
      errno = 0;
      const long id = std::strtol(key.c_str(), &end, 10);
      if (key.empty() || *end != '\0' || errno != 0 || id < INT32_MIN || id > INT32_MAX)
        throw std::runtime_error("rollout_names key \"" + key + "\" is not a rollout id");
      out.info.rollout_names[static_cast<std::int32_t>(id)] = name.as_string("rollout_names{}");
    }
  } catch (const DatasetError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw DatasetError(Reason::kBadMeta, path, e.what());
  }
  return out;
}

}  // namespace roachlab::data::detail
