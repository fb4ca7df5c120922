#include "roachlab/data/dataset.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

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

#include "json.hpp"

static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
              "the data set writer stores host floats as little-endian NPY fields");

namespace roachlab::data {
namespace fs = std::filesystem;
namespace {

using Reason = DatasetError::Reason;

// ---- field layout ---------------------------------------------------------------------------

struct Field {
  std::string name;
  std::string descr;  // numpy type string
  std::size_t size;
};

std::vector<Field> fields_for(int feature_dim) {
  std::vector<Field> f;
  f.push_back({"t", "<f8", 8});
  f.push_back({"rollout", "<i4", 4});
  f.push_back({"step", "<i4", 4});
  f.push_back({"terrain", "<i4", 4});
  for (int i = 0; i < state::kStateDim; ++i)
    f.push_back({std::string("s_") + state::state_name(i), "<f8", 8});
  f.push_back({"a_left", "<f8", 8});
  f.push_back({"a_right", "<f8", 8});
  for (int i = 0; i < feature_dim; ++i)
    f.push_back({"f_" + std::to_string(i), "<f4", 4});
  return f;
}

std::size_t row_size(int feature_dim) {
  return 8 + 3 * 4 + state::kStateDim * 8 + state::kActionDim * 8 +
         static_cast<std::size_t>(feature_dim) * 4;
}

void encode_row(std::uint8_t* out, double t, std::int32_t rollout, std::int32_t step,
                std::int32_t terrain, const state::State& s, const state::Action& a,
                const float* features, int feature_dim) {
  std::memcpy(out, &t, 8);
  std::memcpy(out + 8, &rollout, 4);
  std::memcpy(out + 12, &step, 4);
  std::memcpy(out + 16, &terrain, 4);
  std::memcpy(out + 20, s.data(), 8 * state::kStateDim);
  std::memcpy(out + 20 + 8 * state::kStateDim, a.data(), 8 * state::kActionDim);
  if (feature_dim > 0)
    std::memcpy(out + 20 + 8 * (state::kStateDim + state::kActionDim), features,
                4 * static_cast<std::size_t>(feature_dim));
}

// ---- NPY header -----------------------------------------------------------------------------

constexpr char kNpyMagic[] = "\x93NUMPY";
constexpr std::size_t kShapeDigits = 20;

std::string descr_text(const std::vector<Field>& fields) {
  std::string d = "[";
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (i)
      d += ", ";
    d += "('" + fields[i].name + "', '" + fields[i].descr + "')";
  }
  return d + "]";
}

std::string header_dict(const std::vector<Field>& fields, std::uint64_t rows) {
  return "{'descr': " + descr_text(fields) + ", 'fortran_order': False, 'shape': (" +
         std::to_string(rows) + ",), }";
}

// Total header size (magic + version + length + dict + padding + '\n'), a multiple of 64, with
// room for a 20-digit row count.
std::size_t header_total(const std::vector<Field>& fields) {
  const std::size_t dict = header_dict(fields, 0).size() - 1 + kShapeDigits;
  return (10 + dict + 1 + 63) / 64 * 64;
}

std::vector<std::uint8_t> make_header(const std::vector<Field>& fields, std::uint64_t rows) {
  const std::size_t total = header_total(fields);
  std::string dict = header_dict(fields, rows);
  const std::size_t hlen = total - 10;
  dict.append(hlen - 1 - dict.size(), ' ');
  dict += '\n';
  std::vector<std::uint8_t> h(total);
  std::memcpy(h.data(), kNpyMagic, 6);
  h[6] = 1;
  h[7] = 0;
  h[8] = static_cast<std::uint8_t>(hlen & 0xFF);
  h[9] = static_cast<std::uint8_t>(hlen >> 8);
  std::memcpy(h.data() + 10, dict.data(), dict.size());
  return h;
}

// A tiny parser for the Python literal of an NPY header: dicts, lists, tuples, strings,
// integers, True/False.
struct PyValue {
  enum class Kind { kString, kInt, kBool, kList, kDict } kind = Kind::kInt;
  std::string str;
  std::uint64_t integer = 0;
  bool boolean = false;
  std::vector<PyValue> items;                         // list / tuple
  std::vector<std::pair<std::string, PyValue>> dict;  // dict
};

class PyParser {
 public:
  PyParser(const std::string& s, const fs::path& file) : s_(s), file_(file) {}
  PyValue parse() {
    PyValue v = value(0);
    ws();
    if (p_ != s_.size())
      fail("unexpected text after the header dictionary");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& m) const {
    throw DatasetError(Reason::kBadHeader, file_, "NPY header: " + m);
  }
  void ws() {
    while (p_ < s_.size() && (s_[p_] == ' ' || s_[p_] == '\n' || s_[p_] == '\t'))
      ++p_;
  }
  PyValue value(int depth) {
    if (depth > 8)
      fail("nested too deeply");
    ws();
    if (p_ >= s_.size())
      fail("ends early");
    const char c = s_[p_];
    PyValue v;
    if (c == '\'' || c == '"') {
      ++p_;
      const std::size_t end = s_.find(c, p_);
      if (end == std::string::npos)
        fail("unterminated string");
      v.kind = PyValue::Kind::kString;
      v.str = s_.substr(p_, end - p_);
      p_ = end + 1;
    } else if (c >= '0' && c <= '9') {
      v.kind = PyValue::Kind::kInt;
      std::size_t digits = 0;
      while (p_ < s_.size() && s_[p_] >= '0' && s_[p_] <= '9') {
        if (++digits > 19)
          fail("integer too large");
        v.integer = v.integer * 10 + static_cast<std::uint64_t>(s_[p_++] - '0');
      }
      if (p_ < s_.size() && s_[p_] == 'L')
        ++p_;
    } else if (s_.compare(p_, 4, "True") == 0 || s_.compare(p_, 5, "False") == 0) {
      v.kind = PyValue::Kind::kBool;
      v.boolean = s_[p_] == 'T';
      p_ += v.boolean ? 4 : 5;
    } else if (c == '[' || c == '(') {
      const char close = c == '[' ? ']' : ')';
      ++p_;
      v.kind = PyValue::Kind::kList;
      while (true) {
        ws();
        if (p_ < s_.size() && s_[p_] == close) {
          ++p_;
          break;
        }
        v.items.push_back(value(depth + 1));
        ws();
        if (p_ < s_.size() && s_[p_] == ',')
          ++p_;
        else if (p_ >= s_.size() || s_[p_] != close)
          fail("expected ',' or a closing bracket");
      }
    } else if (c == '{') {
      ++p_;
      v.kind = PyValue::Kind::kDict;
      while (true) {
        ws();
        if (p_ < s_.size() && s_[p_] == '}') {
          ++p_;
          break;
        }
        PyValue key = value(depth + 1);
        if (key.kind != PyValue::Kind::kString)
          fail("dictionary key is not a string");
        ws();
        if (p_ >= s_.size() || s_[p_] != ':')
          fail("expected ':'");
        ++p_;
        v.dict.emplace_back(key.str, value(depth + 1));
        ws();
        if (p_ < s_.size() && s_[p_] == ',')
          ++p_;
        else if (p_ >= s_.size() || s_[p_] != '}')
          fail("expected ',' or '}'");
      }
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    return v;
  }
  const std::string& s_;
  const fs::path& file_;
  std::size_t p_ = 0;
};

struct NpyHeader {
  std::size_t total = 0;  // bytes before the data
  std::uint64_t rows = 0;
  std::vector<std::pair<std::string, std::string>> fields;
};

// Parses the header at the start of `bytes` (at least the first 12 bytes must be present).
NpyHeader parse_header(const std::vector<std::uint8_t>& bytes, const fs::path& file) {
  if (bytes.size() < 10 || std::memcmp(bytes.data(), kNpyMagic, 6) != 0)
    throw DatasetError(Reason::kBadHeader, file, "not an NPY file (bad magic)");
  const int major = bytes[6];
  std::size_t hlen = 0, pre = 0;
  if (major == 1) {
    hlen = bytes[8] | (static_cast<std::size_t>(bytes[9]) << 8);
    pre = 10;
  } else if (major == 2 || major == 3) {
    if (bytes.size() < 12)
      throw DatasetError(Reason::kTruncated, file, "file ends inside the NPY header");
    hlen = bytes[8] | (static_cast<std::size_t>(bytes[9]) << 8) |
           (static_cast<std::size_t>(bytes[10]) << 16) |
           (static_cast<std::size_t>(bytes[11]) << 24);
    pre = 12;
  } else {
    throw DatasetError(
        Reason::kBadHeader, file,
        "unsupported NPY version " + std::to_string(major) + "." + std::to_string(bytes[7]));
  }
  if (bytes.size() < pre + hlen)
    throw DatasetError(Reason::kTruncated, file,
                       "file ends inside the NPY header (" + std::to_string(bytes.size()) +
                           " bytes, header needs " + std::to_string(pre + hlen) + ")");
  const std::string text(reinterpret_cast<const char*>(bytes.data() + pre), hlen);
  const PyValue v = PyParser(text, file).parse();
  if (v.kind != PyValue::Kind::kDict)
    throw DatasetError(Reason::kBadHeader, file, "NPY header is not a dictionary");
  NpyHeader h;
  h.total = pre + hlen;
  bool have_descr = false, have_order = false, have_shape = false;
  for (const auto& [key, val] : v.dict) {
    if (key == "descr") {
      if (val.kind != PyValue::Kind::kList)
        throw DatasetError(Reason::kLayoutMismatch, file,
                           "NPY descr is not a structured (record) type");
      for (const PyValue& item : val.items) {
        if (item.kind != PyValue::Kind::kList || item.items.size() != 2 ||
            item.items[0].kind != PyValue::Kind::kString ||
            item.items[1].kind != PyValue::Kind::kString)
          throw DatasetError(Reason::kLayoutMismatch, file,
                             "NPY descr has a field that is not a (name, scalar type) pair");
        h.fields.emplace_back(item.items[0].str, item.items[1].str);
      }
      have_descr = true;
    } else if (key == "fortran_order") {
      if (val.kind != PyValue::Kind::kBool || val.boolean)
        throw DatasetError(Reason::kBadHeader, file, "NPY fortran_order must be False");
      have_order = true;
    } else if (key == "shape") {
      if (val.kind != PyValue::Kind::kList || val.items.size() != 1 ||
          val.items[0].kind != PyValue::Kind::kInt)
        throw DatasetError(Reason::kBadHeader, file, "NPY shape must be a 1-D shape (N,)");
      h.rows = val.items[0].integer;
      have_shape = true;
    }
  }
  if (!have_descr || !have_order || !have_shape)
    throw DatasetError(Reason::kBadHeader, file,
                       "NPY header misses 'descr', 'fortran_order' or 'shape'");
  return h;
}

void check_fields(const NpyHeader& h, const std::vector<Field>& expected, const fs::path& file) {
  if (h.fields.size() != expected.size())
    throw DatasetError(Reason::kLayoutMismatch, file,
                       "steps.npy has " + std::to_string(h.fields.size()) +
                           " fields, meta.json's layout has " + std::to_string(expected.size()));
  for (std::size_t i = 0; i < expected.size(); ++i) {
    if (h.fields[i].first != expected[i].name || h.fields[i].second != expected[i].descr)
      throw DatasetError(Reason::kLayoutMismatch, file,
                         "field " + std::to_string(i) + " is ('" + h.fields[i].first + "', '" +
                             h.fields[i].second + "'), expected ('" + expected[i].name + "', '" +
                             expected[i].descr + "')");
  }
}

// ---- files ----------------------------------------------------------------------------------

std::string errno_text() {
  return std::strerror(errno);
}

std::vector<std::uint8_t> read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw DatasetError(Reason::kIo, path, "cannot open (" + errno_text() + ")");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
    throw DatasetError(Reason::kIo, path, "read failed");
  return bytes;
}

void write_all(int fd, const void* data, std::size_t n, std::uint64_t offset,
               const fs::path& path) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (n > 0) {
    const ssize_t w = ::pwrite(fd, p, n, static_cast<off_t>(offset));
    if (w < 0) {
      if (errno == EINTR)
        continue;
      throw DatasetError(Reason::kIo, path, "write failed (" + errno_text() + ")");
    }
    p += w;
    n -= static_cast<std::size_t>(w);
    offset += static_cast<std::uint64_t>(w);
  }
}

void sync_fd(int fd, const fs::path& path) {
  if (::fsync(fd) != 0)
    throw DatasetError(Reason::kIo, path, "fsync failed (" + errno_text() + ")");
}

void sync_dir(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
}

// Writes `text` to dir/name through a temporary file and rename (atomic replacement).
void write_atomic(const fs::path& dir, const std::string& name, const std::string& text,
                  bool sync) {
  const fs::path tmp = dir / (name + ".tmp");
  const fs::path dst = dir / name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw DatasetError(Reason::kIo, tmp, "cannot create (" + errno_text() + ")");
  try {
    write_all(fd, text.data(), text.size(), 0, tmp);
    if (sync)
      sync_fd(fd, tmp);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());  // a partial file would only hold on to the space that ran out
    throw;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), dst.c_str()) != 0)
    throw DatasetError(Reason::kIo, dst, "cannot replace (" + errno_text() + ")");
  if (sync)
    sync_dir(dir);
}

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

struct Meta {
  DatasetInfo info;
  std::uint64_t rows = 0;
  std::uint64_t rollouts = 0;
};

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

void check_rows_grouped(const Dataset& ds, const fs::path& file) {
  std::unordered_set<std::int32_t> seen;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    const bool new_block = i == 0 || ds.rollout[i] != ds.rollout[i - 1];
    if (new_block) {
      if (!seen.insert(ds.rollout[i]).second)
        throw DatasetError(Reason::kBadValue, file,
                           "row " + std::to_string(i) + ": rollout " +
                               std::to_string(ds.rollout[i]) +
                               " appears in two separate blocks (rows must be grouped by rollout)");
    } else if (ds.step[i] <= ds.step[i - 1]) {
      throw DatasetError(Reason::kBadValue, file,
                         "row " + std::to_string(i) + ": step " + std::to_string(ds.step[i]) +
                             " does not follow step " + std::to_string(ds.step[i - 1]) +
                             " of rollout " + std::to_string(ds.rollout[i]));
    }
    const auto n_terrains = static_cast<std::int32_t>(ds.info.terrain_names.size());
    if (ds.terrain[i] < kUnknownTerrain || ds.terrain[i] >= n_terrains)
      throw DatasetError(Reason::kBadValue, file,
                         "row " + std::to_string(i) + ": terrain label " +
                             std::to_string(ds.terrain[i]) + " outside [-1, " +
                             std::to_string(n_terrains) + ")");
  }
}

std::uint64_t distinct_rollouts(const Dataset& ds) {
  std::uint64_t n = 0;
  for (std::size_t i = 0; i < ds.size(); ++i)
    n += (i == 0 || ds.rollout[i] != ds.rollout[i - 1]) ? 1 : 0;
  return n;
}

// Opens steps.npy, parses and checks its header against `info`; returns the header.
NpyHeader read_steps_header(const fs::path& file, const DatasetInfo& info,
                            std::uint64_t* file_size) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec)
    throw DatasetError(Reason::kIo, file, "cannot open (" + ec.message() + ")");
  *file_size = size;
  std::ifstream in(file, std::ios::binary);
  if (!in)
    throw DatasetError(Reason::kIo, file, "cannot open");
  std::vector<std::uint8_t> head(
      static_cast<std::size_t>(std::min<std::uintmax_t>(size, 65536 + 12)));
  if (!head.empty())
    in.read(reinterpret_cast<char*>(head.data()), static_cast<std::streamsize>(head.size()));
  if (head.size() < 10)
    throw DatasetError(Reason::kTruncated, file,
                       "only " + std::to_string(size) + " bytes: shorter than an NPY header");
  NpyHeader h = parse_header(head, file);
  check_fields(h, fields_for(info.feature_dim), file);
  return h;
}

}  // namespace

// ---- public ---------------------------------------------------------------------------------

DatasetError::DatasetError(Reason reason, const std::filesystem::path& file,
                           const std::string& problem)
    : std::runtime_error(file.string() + ": " + problem),
      reason_(reason),
      file_(file),
      problem_(problem) {}

std::vector<std::string> default_terrain_names() {
  return {"carpet", "styrofoam", "gravel", "turf"};
}

void Dataset::reserve(std::size_t rows) {
  t.reserve(rows);
  rollout.reserve(rows);
  step.reserve(rows);
  terrain.reserve(rows);
  states.reserve(rows);
  actions.reserve(rows);
  features.reserve(rows * static_cast<std::size_t>(info.feature_dim));
}

void Dataset::add_row(double time, std::int32_t rollout_id, std::int32_t step_index,
                      std::int32_t terrain_label, const state::State& s, const state::Action& a,
                      const float* row_features) {
  if (terrain_label < kUnknownTerrain ||
      terrain_label >= static_cast<std::int32_t>(info.terrain_names.size()))
    throw std::invalid_argument("Dataset::add_row: terrain label " + std::to_string(terrain_label) +
                                " outside [-1, " + std::to_string(info.terrain_names.size()) + ")");
  if (info.feature_dim > 0 && !row_features)
    throw std::invalid_argument("Dataset::add_row: features missing");
  t.push_back(time);
  rollout.push_back(rollout_id);
  step.push_back(step_index);
  terrain.push_back(terrain_label);
  states.push_back(s);
  actions.push_back(a);
  if (info.feature_dim > 0)
    features.insert(features.end(), row_features, row_features + info.feature_dim);
}

std::vector<RolloutRange> rollout_ranges(const Dataset& ds) {
  std::vector<RolloutRange> r;
  for (std::size_t i = 0; i < ds.size(); ++i) {
    if (i == 0 || ds.rollout[i] != ds.rollout[i - 1])
      r.push_back({ds.rollout[i], i, i});
    r.back().end = i + 1;
  }
  return r;
}

std::vector<std::size_t> transition_rows(const Dataset& ds) {
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i + 1 < ds.size(); ++i)
    if (ds.rollout[i + 1] == ds.rollout[i] && ds.step[i + 1] == ds.step[i] + 1)
      rows.push_back(i);
  return rows;
}

std::vector<std::int32_t> rollout_ids(const Dataset& ds) {
  std::set<std::int32_t> s(ds.rollout.begin(), ds.rollout.end());
  return {s.begin(), s.end()};
}

Dataset select_rollouts(const Dataset& ds, const std::vector<std::int32_t>& ids) {
  const std::unordered_set<std::int32_t> keep(ids.begin(), ids.end());
  Dataset out;
  out.info = ds.info;
  out.info.rollout_names.clear();
  for (const auto& [id, name] : ds.info.rollout_names)
    if (keep.count(id))
      out.info.rollout_names[id] = name;
  for (std::size_t i = 0; i < ds.size(); ++i)
    if (keep.count(ds.rollout[i]))
      out.add_row(ds.t[i], ds.rollout[i], ds.step[i], ds.terrain[i], ds.states[i], ds.actions[i],
                  ds.features_of(i));
  return out;
}

namespace {

// concat_datasets / join_datasets: with `renumber`, part k's rollout ids are shifted past every
// id used so far instead of having to be distinct.
Dataset concat_parts(const std::vector<const Dataset*>& parts, bool renumber) {
  Dataset out;
  if (parts.empty())
    return out;
  for (const Dataset* p : parts)
    if (p == nullptr)
      throw std::invalid_argument("concat_datasets: null data set");
  out.info = parts.front()->info;
  out.info.rollout_names.clear();
  out.info.source.clear();
  std::unordered_set<std::int32_t> seen;
  std::size_t rows = 0;
  for (const Dataset* p : parts)
    rows += p->size();
  out.reserve(rows);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const Dataset& d = *parts[k];
    const DatasetInfo& a = parts.front()->info;
    const char* what = renumber ? "join_datasets" : "concat_datasets";
    if (d.info.feature_dim != a.feature_dim || d.info.feature_extractor != a.feature_extractor ||
        d.info.terrain_names != a.terrain_names || d.info.control_period != a.control_period)
      throw std::invalid_argument(std::string(what) + ": part " + std::to_string(k) +
                                  " differs from part 0 in features, terrain names or period");
    const std::vector<std::int32_t> ids = rollout_ids(d);
    std::int64_t shift = 0;
    if (renumber && !seen.empty() && !ids.empty()) {
      const std::int32_t used = *std::max_element(seen.begin(), seen.end());
      shift = static_cast<std::int64_t>(used) + 1 - ids.front();
      if (static_cast<std::int64_t>(ids.back()) + shift > std::numeric_limits<std::int32_t>::max())
        throw std::invalid_argument(std::string(what) + ": too many rollout ids to renumber");
    }
    auto id_of = [shift](std::int32_t id) { return static_cast<std::int32_t>(id + shift); };
    for (const std::int32_t id : ids)
      if (!seen.insert(id_of(id)).second)
        throw std::invalid_argument(std::string(what) + ": rollout " + std::to_string(id) +
                                    " appears in two parts");
    for (const auto& [id, name] : d.info.rollout_names)
      out.info.rollout_names[id_of(id)] = name;
    if (!d.info.source.empty())
      out.info.source += (out.info.source.empty() ? "" : "; ") + d.info.source;
    for (std::size_t i = 0; i < d.size(); ++i)
      out.add_row(d.t[i], id_of(d.rollout[i]), d.step[i], d.terrain[i], d.states[i], d.actions[i],
                  d.features_of(i));
  }
  return out;
}

}  // namespace

Dataset concat_datasets(const std::vector<const Dataset*>& parts) {
  return concat_parts(parts, false);
}

Dataset join_datasets(const std::vector<const Dataset*>& parts) {
  return concat_parts(parts, true);
}

std::vector<std::string> field_names(int feature_dim) {
  std::vector<std::string> n;
  for (const Field& f : fields_for(feature_dim))
    n.push_back(f.name);
  return n;
}

void write_dataset(const fs::path& dir, const Dataset& ds) {
  const DatasetInfo& info = ds.info;
  if (info.feature_dim < 0 || info.feature_dim > kMaxFeatureDim)
    throw std::invalid_argument("write_dataset: feature_dim outside [0, kMaxFeatureDim]");
  if (ds.features.size() != ds.size() * static_cast<std::size_t>(info.feature_dim))
    throw std::invalid_argument("write_dataset: features.size() != rows * feature_dim");
  check_rows_grouped(ds, dir / kStepsFileName);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw DatasetError(Reason::kIo, dir, "cannot create directory (" + ec.message() + ")");
  const std::vector<Field> fields = fields_for(info.feature_dim);
  const std::size_t rs = row_size(info.feature_dim);
  std::vector<std::uint8_t> bytes = make_header(fields, ds.size());
  const std::size_t header = bytes.size();
  bytes.resize(header + rs * ds.size());
  for (std::size_t i = 0; i < ds.size(); ++i)
    encode_row(bytes.data() + header + i * rs, ds.t[i], ds.rollout[i], ds.step[i], ds.terrain[i],
               ds.states[i], ds.actions[i], ds.features_of(i), info.feature_dim);
  write_atomic(dir, kStepsFileName, std::string(bytes.begin(), bytes.end()), true);
  write_atomic(dir, kMetaFileName, meta_text(info, ds.size(), distinct_rollouts(ds)), true);
}

namespace {
// steps.npy's header and sizes; throws kTruncated (with `consequence` appended) when the file is
// shorter than the rows its header announces.
struct StepsLayout {
  NpyHeader h;
  std::uint64_t size = 0;      // bytes on disk
  std::size_t rs = 0;          // bytes per row
  std::uint64_t expected = 0;  // header + announced rows
};
StepsLayout steps_layout(const fs::path& file, const DatasetInfo& info,
                         const std::string& consequence) {
  StepsLayout l;
  l.h = read_steps_header(file, info, &l.size);
  l.rs = row_size(info.feature_dim);
  l.expected = l.h.total + l.h.rows * l.rs;
  if (l.size < l.expected)
    throw DatasetError(Reason::kTruncated, file,
                       "truncated: the header announces " + std::to_string(l.h.rows) + " rows (" +
                           std::to_string(l.expected) + " bytes) but the file has " +
                           std::to_string(l.size) + " bytes" + consequence);
  return l;
}
}  // namespace

Dataset load_dataset(const fs::path& dir) {
  Meta meta = read_meta(dir);
  const fs::path file = dir / kStepsFileName;
  const StepsLayout layout = steps_layout(file, meta.info, "");
  const NpyHeader& h = layout.h;
  const std::uint64_t size = layout.size;
  const std::size_t rs = layout.rs;
  const std::uint64_t expected = layout.expected;
  if (size > expected)
    throw DatasetError(Reason::kTrailingBytes, file,
                       std::to_string(size - expected) + " bytes after the " +
                           std::to_string(h.rows) +
                           " rows the header announces (an interrupted write?); "
                           "recover_dataset() drops them");
  if (meta.rows != h.rows)
    throw DatasetError(Reason::kCountMismatch, dir / kMetaFileName,
                       "announces " + std::to_string(meta.rows) + " rows but steps.npy holds " +
                           std::to_string(h.rows) +
                           " (the recorder stopped between two commits?); recover_dataset() "
                           "rewrites the counts");
  const std::vector<std::uint8_t> bytes = read_file(file);
  if (bytes.size() != expected)
    throw DatasetError(Reason::kIo, file, "changed while being read");
  Dataset ds;
  ds.info = meta.info;
  ds.reserve(h.rows);
  const int fd = meta.info.feature_dim;
  std::vector<float> f(static_cast<std::size_t>(fd));
  for (std::uint64_t r = 0; r < h.rows; ++r) {
    const std::uint8_t* p = bytes.data() + h.total + r * rs;
    double t;
    std::int32_t rollout, step, terrain;
    state::State s;
    state::Action a;
    std::memcpy(&t, p, 8);
    std::memcpy(&rollout, p + 8, 4);
    std::memcpy(&step, p + 12, 4);
    std::memcpy(&terrain, p + 16, 4);
    std::memcpy(s.data(), p + 20, 8 * state::kStateDim);
    std::memcpy(a.data(), p + 20 + 8 * state::kStateDim, 8 * state::kActionDim);
    if (fd > 0)
      std::memcpy(f.data(), p + 20 + 8 * (state::kStateDim + state::kActionDim),
                  4 * static_cast<std::size_t>(fd));
    ds.t.push_back(t);
    ds.rollout.push_back(rollout);
    ds.step.push_back(step);
    ds.terrain.push_back(terrain);
    ds.states.push_back(s);
    ds.actions.push_back(a);
    ds.features.insert(ds.features.end(), f.begin(), f.end());
  }
  check_rows_grouped(ds, file);
  const std::uint64_t n_rollouts = distinct_rollouts(ds);
  if (n_rollouts != meta.rollouts)
    throw DatasetError(Reason::kCountMismatch, dir / kMetaFileName,
                       "announces " + std::to_string(meta.rollouts) +
                           " rollouts but steps.npy holds " + std::to_string(n_rollouts));
  return ds;
}

RecoveryReport recover_dataset(const fs::path& dir) {
  const Meta meta = read_meta(dir);
  const fs::path file = dir / kStepsFileName;
  const StepsLayout layout = steps_layout(file, meta.info, "; committed rows are lost");
  const NpyHeader& h = layout.h;
  const std::uint64_t size = layout.size;
  const std::size_t rs = layout.rs;
  const std::uint64_t expected = layout.expected;
  RecoveryReport report;
  report.rows = h.rows;
  if (size > expected) {
    if (::truncate(file.c_str(), static_cast<off_t>(expected)) != 0)
      throw DatasetError(Reason::kIo, file, "cannot truncate (" + errno_text() + ")");
    report.dropped_bytes = size - expected;
  }
  // Count the committed rollouts from the rollout column.
  const std::vector<std::uint8_t> bytes = read_file(file);
  std::uint64_t rollouts = 0;
  std::int32_t previous = 0;
  for (std::uint64_t r = 0; r < h.rows; ++r) {
    std::int32_t id;
    std::memcpy(&id, bytes.data() + h.total + r * rs + 8, 4);
    rollouts += (r == 0 || id != previous) ? 1 : 0;
    previous = id;
  }
  if (meta.rows != h.rows || meta.rollouts != rollouts) {
    write_atomic(dir, kMetaFileName, meta_text(meta.info, h.rows, rollouts), true);
    report.meta_rewritten = true;
  }
  return report;
}

// ---- DatasetWriter --------------------------------------------------------------------------

struct DatasetWriter::Impl {
  fs::path dir;
  fs::path file;
  DatasetInfo info;
  WriterOptions options;
  int fd = -1;
  std::vector<Field> fields;
  std::size_t row_bytes = 0;
  std::uint64_t rows = 0;
  std::uint64_t rollouts = 0;
  std::unordered_set<std::int32_t> ids;
  // The open rollout.
  bool open = false;
  std::int32_t id = 0;
  std::string name;
  std::int32_t last_step = 0;
  std::vector<std::uint8_t> pending;

  ~Impl() {
    if (fd >= 0)
      ::close(fd);
  }
  std::uint64_t header_bytes() const { return header_total(fields); }
};

DatasetWriter::DatasetWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
DatasetWriter::DatasetWriter(DatasetWriter&&) noexcept = default;
DatasetWriter& DatasetWriter::operator=(DatasetWriter&&) noexcept = default;
DatasetWriter::~DatasetWriter() = default;

DatasetWriter DatasetWriter::create(const fs::path& dir, const DatasetInfo& info,
                                    WriterOptions options) {
  if (info.feature_dim < 0 || info.feature_dim > kMaxFeatureDim)
    throw std::invalid_argument("DatasetWriter: feature_dim outside [0, kMaxFeatureDim]");
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec)
    throw DatasetError(Reason::kIo, dir, "cannot create directory (" + ec.message() + ")");
  if (fs::exists(dir / kMetaFileName) || fs::exists(dir / kStepsFileName))
    throw DatasetError(Reason::kIo, dir,
                       "already holds a data set (use DatasetWriter::append to continue it)");
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->file = dir / kStepsFileName;
  impl->info = info;
  impl->info.rollout_names.clear();  // names arrive with their rollouts (begin_rollout)
  impl->options = options;
  impl->fields = fields_for(info.feature_dim);
  impl->row_bytes = row_size(info.feature_dim);
  impl->fd = ::open(impl->file.c_str(), O_RDWR | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (impl->fd < 0)
    throw DatasetError(Reason::kIo, impl->file, "cannot create (" + errno_text() + ")");
  const std::vector<std::uint8_t> header = make_header(impl->fields, 0);
  write_all(impl->fd, header.data(), header.size(), 0, impl->file);
  if (options.sync)
    sync_fd(impl->fd, impl->file);
  write_atomic(dir, kMetaFileName, meta_text(impl->info, 0, 0), options.sync);
  return DatasetWriter(std::move(impl));
}

DatasetWriter DatasetWriter::append(const fs::path& dir, WriterOptions options) {
  recover_dataset(dir);
  const Dataset ds = load_dataset(dir);
  auto impl = std::make_unique<Impl>();
  impl->dir = dir;
  impl->file = dir / kStepsFileName;
  impl->info = ds.info;
  impl->options = options;
  impl->fields = fields_for(ds.info.feature_dim);
  impl->row_bytes = row_size(ds.info.feature_dim);
  impl->rows = ds.size();
  impl->rollouts = distinct_rollouts(ds);
  impl->ids.insert(ds.rollout.begin(), ds.rollout.end());
  // A header written by another tool may have another size: only ours can be grown in place.
  std::uint64_t size = 0;
  const NpyHeader h = read_steps_header(impl->file, ds.info, &size);
  if (h.total != impl->header_bytes())
    throw DatasetError(Reason::kBadHeader, impl->file,
                       "NPY header is " + std::to_string(h.total) +
                           " bytes, not this writer's fixed size " +
                           std::to_string(impl->header_bytes()) + ": cannot append in place");
  impl->fd = ::open(impl->file.c_str(), O_RDWR | O_CLOEXEC);
  if (impl->fd < 0)
    throw DatasetError(Reason::kIo, impl->file, "cannot open (" + errno_text() + ")");
  return DatasetWriter(std::move(impl));
}

const DatasetInfo& DatasetWriter::info() const {
  return impl_->info;
}

void DatasetWriter::begin_rollout(std::int32_t id, const std::string& name) {
  Impl& w = *impl_;
  if (w.open)
    throw std::logic_error("DatasetWriter::begin_rollout: rollout " + std::to_string(w.id) +
                           " is still open");
  if (w.ids.count(id))
    throw std::invalid_argument("DatasetWriter::begin_rollout: rollout " + std::to_string(id) +
                                " was already written");
  w.open = true;
  w.id = id;
  w.name = name;
  w.pending.clear();
}

void DatasetWriter::add_step(double time, std::int32_t step_index, std::int32_t terrain_label,
                             const state::State& s, const state::Action& a,
                             const float* row_features) {
  Impl& w = *impl_;
  if (!w.open)
    throw std::logic_error("DatasetWriter::add_step: no open rollout");
  if (!w.pending.empty() && step_index <= w.last_step)
    throw std::invalid_argument("DatasetWriter::add_step: step " + std::to_string(step_index) +
                                " does not follow step " + std::to_string(w.last_step));
  if (terrain_label < kUnknownTerrain ||
      terrain_label >= static_cast<std::int32_t>(w.info.terrain_names.size()))
    throw std::invalid_argument("DatasetWriter::add_step: terrain label " +
                                std::to_string(terrain_label) + " out of range");
  if (w.info.feature_dim > 0 && !row_features)
    throw std::invalid_argument("DatasetWriter::add_step: features missing");
  const std::size_t at = w.pending.size();
  w.pending.resize(at + w.row_bytes);
  encode_row(w.pending.data() + at, time, w.id, step_index, terrain_label, s, a, row_features,
             w.info.feature_dim);
  w.last_step = step_index;
}

void DatasetWriter::end_rollout() {
  Impl& w = *impl_;
  if (!w.open)
    throw std::logic_error("DatasetWriter::end_rollout: no open rollout");
  w.open = false;
  if (w.pending.empty())
    return;
  const std::uint64_t n = w.pending.size() / w.row_bytes;
  const bool named = !w.name.empty() && w.info.rollout_names.count(w.id) == 0;
  try {
    // 1. rows after the committed ones
    write_all(w.fd, w.pending.data(), w.pending.size(), w.header_bytes() + w.rows * w.row_bytes,
              w.file);
    if (w.options.sync)
      sync_fd(w.fd, w.file);
    // 2. the commit point: the header's row count
    const std::vector<std::uint8_t> header = make_header(w.fields, w.rows + n);
    write_all(w.fd, header.data(), header.size(), 0, w.file);
    if (w.options.sync)
      sync_fd(w.fd, w.file);
    // 3. meta.json (atomic replacement)
    if (named)
      w.info.rollout_names[w.id] = w.name;
    write_atomic(w.dir, kMetaFileName, meta_text(w.info, w.rows + n, w.rollouts + 1),
                 w.options.sync);
  } catch (const std::exception& e) {
    // Back to the last committed rollout (a full disk, an I/O error): the old header (same size,
    // needs no new space), the file cut to the committed rows, meta.json as it was; the files
    // load as before this rollout.
    if (named)
      w.info.rollout_names.erase(w.id);
    w.pending.clear();
    bool restored = true;
    try {
      const std::vector<std::uint8_t> header = make_header(w.fields, w.rows);
      write_all(w.fd, header.data(), header.size(), 0, w.file);
      restored =
          ::ftruncate(w.fd, static_cast<off_t>(w.header_bytes() + w.rows * w.row_bytes)) == 0;
      sync_fd(w.fd, w.file);
    } catch (const std::exception&) {
      restored = false;
    }
    throw DatasetError(
        Reason::kIo, w.dir,
        std::string(e.what()) + "; rollout " + std::to_string(w.id) + " was not recorded, " +
            (restored ? "the data set keeps its " + std::to_string(w.rollouts) +
                            " committed rollouts (" + std::to_string(w.rows) + " rows)"
                      : "and the files could not be restored: run `roachlab "
                        "dataset recover` on the folder"));
  }
  w.rows += n;
  ++w.rollouts;
  w.ids.insert(w.id);
  w.pending.clear();
}

void DatasetWriter::abort_rollout() {
  impl_->open = false;
  impl_->pending.clear();
}

void DatasetWriter::write_rollout(const Dataset& ds, std::size_t begin, std::size_t end) {
  if (begin >= end || end > ds.size())
    throw std::invalid_argument("DatasetWriter::write_rollout: bad row range");
  if (ds.info.feature_dim != impl_->info.feature_dim)
    throw std::invalid_argument("DatasetWriter::write_rollout: feature_dim differs");
  const std::int32_t id = ds.rollout[begin];
  for (std::size_t i = begin; i < end; ++i)
    if (ds.rollout[i] != id)
      throw std::invalid_argument("DatasetWriter::write_rollout: rows of several rollouts");
  const auto name = ds.info.rollout_names.find(id);
  begin_rollout(id, name == ds.info.rollout_names.end() ? std::string() : name->second);
  for (std::size_t i = begin; i < end; ++i)
    add_step(ds.t[i], ds.step[i], ds.terrain[i], ds.states[i], ds.actions[i], ds.features_of(i));
  end_rollout();
}

std::uint64_t DatasetWriter::committed_rows() const {
  return impl_->rows;
}
std::uint64_t DatasetWriter::committed_rollouts() const {
  return impl_->rollouts;
}

}  // namespace roachlab::data
